"""Renders the slices written by density_slices.cxx (see there) into one PNG: per volume the
labels with the medial axis on top, the distance, the size h and log10 of the density."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    with open(path, "rb") as f:
        nx, ny = np.fromfile(f, dtype=np.int32, count=2)
        data = np.fromfile(f, dtype=np.float32).reshape(5, ny, nx)
    return data


def main(inputs, output):
    fig, axes = plt.subplots(len(inputs), 4, figsize=(16, 4 * len(inputs)))
    for row, path in zip(np.atleast_2d(axes), inputs):
        label, distance, medial, size, density = read(path)
        name = path.rsplit("/", 1)[-1].rsplit(".", 1)[0]
        row[0].imshow(label, cmap="Pastel1", origin="lower", interpolation="nearest")
        ys, xs = np.nonzero(medial)
        row[0].scatter(xs, ys, s=2, c="k")
        row[0].set_title(f"{name}: labels + MedialAxis")
        for ax, field, title in ((row[1], distance, "Distance (mm)"), (row[2], np.where(label > 0, size, np.nan), "Size h (mm)")):
            im = ax.imshow(field, cmap="viridis", origin="lower", interpolation="nearest")
            fig.colorbar(im, ax=ax, shrink=0.8)
            ax.set_title(title)
        logd = np.where(density > 0, np.log10(np.maximum(density, 1e-30)), np.nan)
        im = row[3].imshow(logd, cmap="magma", origin="lower", interpolation="nearest")
        fig.colorbar(im, ax=row[3], shrink=0.8)
        row[3].set_title("log10 Density")
        for ax in row:
            ax.set_xticks([])
            ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(output, dpi=80)


if __name__ == "__main__":
    main(sys.argv[1:-1], sys.argv[-1])
