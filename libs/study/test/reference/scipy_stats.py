#!/usr/bin/python3
"""Reference values for the study's statistics, from Debian's SciPy and NumPy.

Input, one case per line: `x1 x2 ... ; y1 y2 ... ; MODE` (MODE: auto or approx).
Output, one line per case: W p mean_x sd_x median_x q1_x q3_x rank_biserial d_z U p_U
(U, p_U: the Mann-Whitney U test of x against y as independent samples, SciPy's default.)
"""
import sys
import warnings

import numpy as np
from scipy import stats

warnings.simplefilter("ignore")
with open(sys.argv[1]) as f, open(sys.argv[2], "w") as out:
    for line in f:
        xs, ys, mode = line.split(";")
        x = np.array([float(v) for v in xs.split()])
        y = np.array([float(v) for v in ys.split()])
        w = stats.wilcoxon(x, y, mode=mode.strip())
        d = x - y
        nz = d[d != 0]
        r = stats.rankdata(np.abs(nz))
        wp, wm = r[nz > 0].sum(), r[nz < 0].sum()
        q1, med, q3 = np.percentile(x, [25, 50, 75])
        u = stats.mannwhitneyu(x, y, alternative="two-sided")
        out.write("%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n" % (
            w.statistic, w.pvalue, x.mean(), x.std(ddof=1), med, q1, q3, (wp - wm) / (wp + wm),
            d.mean() / d.std(ddof=1), u.statistic, u.pvalue))
