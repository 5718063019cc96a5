#!/usr/bin/python3
"""The simulated user study's figures, drawn with matplotlib from what `hubot study run` wrote.

  /usr/bin/python3 scripts/study_figures.py STUDY_DIR

STUDY_DIR/figures/tool_paths.png    the tools' paths of the first manual and the fourth Hubot peg
                                    transfer, one colour per subject (the paper's Fig. 5)
STUDY_DIR/figures/peg_transfer.png  box plots of time, master distance and efficiency per hand
                                    over the four peg transfers (Fig. 6)
STUDY_DIR/figures/myomectomy.png    the same for the myomectomy, manual and Hubot (Fig. 8), when run
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

MEASURES = [
    ("time_s", "time [s]"),
    ("master_left_m", "master distance, left [m]"),
    ("master_right_m", "master distance, right [m]"),
    ("efficiency_left", "efficiency, left"),
    ("efficiency_right", "efficiency, right"),
]


def read_trials(folder):
    with open(os.path.join(folder, "trials.csv"), newline="") as f:
        return list(csv.DictReader(f))


def box_plots(rows, task, out):
    trials = sorted({int(r["trial"]) for r in rows if r["task"] == task})
    if not trials:
        return False
    fig, axes = plt.subplots(1, len(MEASURES), figsize=(4 * len(MEASURES), 4))
    for ax, (key, label) in zip(axes, MEASURES):
        data, names = [], []
        for n in trials:
            mine = [r for r in rows if r["task"] == task and int(r["trial"]) == n]
            data.append([float(r[key]) for r in mine if r["completed"] == "1" and r[key] != ""])
            hubot = sorted({r["hubot"] for r in mine})
            names.append(f"{n}\n" + {("0",): "manual", ("1",): "Hubot"}.get(tuple(hubot), "both"))
        ax.boxplot(data, labels=names)
        ax.set_title(label)
        ax.grid(axis="y", alpha=0.3)
    fig.suptitle(task.replace("_", " "))
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return True


def tool_paths(folder, rows, out):
    panels = [(1, "trial 1, fully manual"), (4, "trial 4, with Hubot")]
    fig = plt.figure(figsize=(12, 5.5))
    cmap = plt.get_cmap("tab20")
    subjects = sorted({int(r["subject"]) for r in rows})
    for p, (n, title) in enumerate(panels):
        ax = fig.add_subplot(1, 2, p + 1, projection="3d")
        for k, s in enumerate(subjects):
            path = os.path.join(folder, "paths", f"s{s:02d}_peg_transfer_{n}.csv")
            if not os.path.exists(path):
                continue
            with open(path, newline="") as f:
                pts = list(csv.DictReader(f))
            if not pts:
                continue
            colour = cmap(k % 20)
            for side in ("left", "right"):
                ax.plot([float(q[f"{side}_x_m"]) for q in pts], [float(q[f"{side}_y_m"]) for q in pts],
                        [float(q[f"{side}_z_m"]) for q in pts], color=colour, linewidth=0.7)
        ax.set_title(title)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
    fig.suptitle("Tool paths, one colour per subject")
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main():
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        return 2
    folder = sys.argv[1]
    rows = read_trials(folder)
    figures = os.path.join(folder, "figures")
    os.makedirs(figures, exist_ok=True)
    tool_paths(folder, rows, os.path.join(figures, "tool_paths.png"))
    box_plots(rows, "peg_transfer", os.path.join(figures, "peg_transfer.png"))
    box_plots(rows, "myomectomy", os.path.join(figures, "myomectomy.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
