#!/usr/bin/python3
"""A Gaussian mixture over (t, x) fitted by scikit-learn, and Gaussian mixture regression of x on
t computed from it with numpy: the reference for Hubot's GMR.

Reads {data: [[t, x1, x2], ...], components, queries: [t...]}; writes {weights, means,
covariances, mean: [[...]...], covariance: [[[...]]...]}.
"""
import json
import sys

import numpy
from scipy.stats import norm
from sklearn.mixture import GaussianMixture


def main(inp, out):
    with open(inp) as f:
        p = json.load(f)
    data = numpy.array(p["data"])
    gmm = GaussianMixture(n_components=p["components"], covariance_type="full", random_state=0,
                          reg_covar=1e-6).fit(data)
    means, covs, weights = gmm.means_, gmm.covariances_, gmm.weights_
    out_mean, out_cov = [], []
    for t in p["queries"]:
        h = numpy.array([w * norm.pdf(t, m[0], numpy.sqrt(c[0, 0])) for w, m, c in zip(weights, means, covs)])
        h /= h.sum()
        mus = [m[1:] + c[1:, 0] / c[0, 0] * (t - m[0]) for m, c in zip(means, covs)]
        conds = [c[1:, 1:] - numpy.outer(c[1:, 0], c[0, 1:]) / c[0, 0] for c in covs]
        mean = sum(hk * mk for hk, mk in zip(h, mus))
        cov = sum(hk * (ck + numpy.outer(mk - mean, mk - mean)) for hk, mk, ck in zip(h, mus, conds))
        out_mean.append(mean.tolist())
        out_cov.append(cov.tolist())
    with open(out, "w") as f:
        json.dump({"weights": weights.tolist(), "means": means.tolist(), "covariances": covs.tolist(),
                   "mean": out_mean, "covariance": out_cov}, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
