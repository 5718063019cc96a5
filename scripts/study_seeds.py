# The study's effects per population seed and their range, as a markdown table (docs/study.md):
#   /usr/bin/python3 scripts/study_seeds.py STUDY_DIR...   (each the -o of a `hubot study run`)
import json
import sys

keys = [("peg_transfer", 1, 2, "time_s"), ("peg_transfer", 1, 2, "master_left_m"), ("peg_transfer", 1, 2, "master_right_m"),
        ("peg_transfer", 3, 4, "time_s"), ("peg_transfer", 3, 4, "master_left_m"), ("peg_transfer", 3, 4, "master_right_m"),
        ("myomectomy", 1, 2, "time_s"), ("myomectomy", 1, 2, "master_left_m"), ("myomectomy", 1, 2, "master_right_m")]
head = ["seed", "peg T1 manual [s]"] + [f"{'peg' if t=='peg_transfer' else 'myo'} {a}→{b} {m.replace('_m','').replace('_s','').replace('master_','master ')}" for t, a, b, m in keys]
print("| " + " | ".join(head) + " |")
print("|" + "---|" * len(head))
values = {k: [] for k in keys}
t1 = []
for d in sys.argv[1:]:
    j = json.load(open(d + "/summary.json"))
    cells = [str(j["seed"])]
    first = None
    for c in j["tasks"]["peg_transfer"]["comparisons"]:
        if c["a"] == 1 and c["b"] == 2: first = c["time_s"]["mean_a"]
    t1.append(first)
    cells.append(f"{first:.1f}")
    for k in keys:
        t, a, b, m = k
        c = next(c for c in j["tasks"][t]["comparisons"] if c["a"] == a and c["b"] == b)
        ch, p = c[m]["change_percent"], c[m]["wilcoxon"]["p"]
        values[k].append(ch)
        cells.append(f"{ch:+.0f} % (p {p:.1g})")
    print("| " + " | ".join(cells) + " |")
cells = ["range", f"{min(t1):.1f}–{max(t1):.1f}"] + [f"{min(v):+.0f} to {max(v):+.0f} %" for v in values.values()]
print("| " + " | ".join(cells) + " |")
