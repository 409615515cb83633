"""Quality histograms of the benchmark meshes, like the paper's Fig. 9.

Reads the per-tet qualities voxeltet-benchmark writes (qualities.csv: case, mesher, q1..q4)
and writes one PNG per case with four panels (Q1 min dihedral, Q2 max dihedral, Q3 radius
ratio, Q4 mean ratio), one outline histogram per mesher, as percentages of its tets.
Run with Debian's matplotlib: /usr/bin/python3.11 plot_quality.py qualities.csv OUTDIR
"""
import csv
import os
import sys
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

PANELS = [
    ("q1", "Q1: minimal dihedral angle (deg)", (0.0, 90.0)),
    ("q2", "Q2: maximal dihedral angle (deg)", (60.0, 180.0)),
    ("q3", "Q3: radius ratio", (0.0, 1.0)),
    ("q4", "Q4: mean ratio", (0.0, 1.0)),
]


def read(path):
    data = defaultdict(lambda: defaultdict(lambda: defaultdict(list)))
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            for key, _, _ in PANELS:
                data[row["case"]][row["mesher"]][key].append(float(row[key]))
    return data


def plot_case(name, meshers, out):
    fig, axes = plt.subplots(2, 2, figsize=(11, 7.5))
    for ax, (key, title, limits) in zip(axes.flat, PANELS):
        for mesher, values in meshers.items():
            v = values[key]
            weights = [100.0 / len(v)] * len(v)
            ax.hist(v, bins=60, range=limits, weights=weights, histtype="step",
                    linewidth=1.4, label=f"{mesher} ({len(v)} tets)")
        ax.set_title(title)
        ax.set_xlim(*limits)
        ax.set_ylabel("% of tets")
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=8)
    fig.suptitle(f"Tet quality, {name}")
    fig.tight_layout()
    path = os.path.join(out, f"benchmark-quality-{name}.png")
    fig.savefig(path, dpi=90)
    plt.close(fig)
    print("wrote", path)


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_quality.py qualities.csv OUTDIR")
    os.makedirs(sys.argv[2], exist_ok=True)
    for name, meshers in read(sys.argv[1]).items():
        plot_case(name, meshers, sys.argv[2])


if __name__ == "__main__":
    main()
