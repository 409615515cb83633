"""Issue 13: for a grey image with --use-iso-value, the optimizer's surface fit targets the
trilinear iso-surface of the grey values themselves (Documentation/Algorithm.md section 5.1).

CGAL's grey skull (skull_2.9.inr, libcgal-demo; iso-value 2.9) is meshed by the CLI with the fit
on and off, and its thresholded label image (the smoothed labels' target) with the fit; the
boundary vertices' first-order distance |g - iso| / |grad g| to the trilinear
iso-surface is measured in voxels. With the fit, at least MIN_WITHIN of them must lie within 0.25
voxel (the core test SurfaceFitting.SkullVerticesLieOnTheTrilinearIsoSurface's bound) and
MIN_GAIN more than without it and MIN_GAIN_OVER_LABELS more than the labels' fit; every mesh
valid (the CLI's check, and no tet of volume <= 0).

    test_grey_iso.py --cli build/bin/voxeltet --work DIR [-n 3000]     # exit 77: no data
"""
import argparse
import os
import re
import subprocess
import sys

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "Fuzz"))
import realdata_cases  # noqa: E402
import voxeltet_measures as vm  # noqa: E402

ISO = 2.9
# Measured at N 3000 (Algorithm.md section 5.1): 97.2 % within 0.25 voxel with the fit (89.4 %
# with the fit's floor at the whole target and compensations of at most 1/8 voxel), 74.5 %
# without, 85.5 % fitting the thresholded labels. Session 10: 96.7 % at the session-9 head,
# 96.5 % with the tips kept (Algorithm.md section 5; 97.2 % at N 4000), 69.0 % without the fit.
MIN_WITHIN = 0.93  # share of boundary vertices within 0.25 voxel with the fit
MIN_GAIN = 0.09    # over the same run without it
# Over the fit of the thresholded label image (no --use-iso-value: the smoothed labels' surface,
# what a user could fit before the optimizer took grey images): the grey values' own
# iso-surface is the one fitted.
MIN_GAIN_OVER_LABELS = 0.04


def trilinear(image, points):
    """Grey value and world gradient at points (GreyIsoSurface's rule: beyond the image the
    value is min(minimum, 2 iso - maximum))."""
    g = image.values.astype(np.float64)
    beyond = min(g.min(), 2 * ISO - g.max())
    g = np.pad(g, 1, constant_values=beyond)  # [k, j, i], index shifted by 1
    spacing = np.array(image.spacing)
    x = (points - np.array(image.origin)) / spacing + 1.0  # grid coordinates (i, j, k)
    hi = np.array(g.shape[::-1]) - 1
    x = np.clip(x, 0.0, hi - 1e-9)
    base = np.floor(x).astype(int)
    t = x - base
    value = np.zeros(len(points))
    grad = np.zeros((len(points), 3))
    for dz in (0, 1):
        for dy in (0, 1):
            for dx in (0, 1):
                c = g[base[:, 2] + dz, base[:, 1] + dy, base[:, 0] + dx]
                w = [t[:, a] if d else 1 - t[:, a] for a, d in enumerate((dx, dy, dz))]
                dw = [np.full(len(points), 1.0 if d else -1.0) for d in (dx, dy, dz)]
                value += c * w[0] * w[1] * w[2]
                grad[:, 0] += c * dw[0] * w[1] * w[2]
                grad[:, 1] += c * w[0] * dw[1] * w[2]
                grad[:, 2] += c * w[0] * w[1] * dw[2]
    return value, grad / spacing


def boundary_vertices(mesh):
    """Vertices of the faces that belong to one tet only (the domain's boundary)."""
    tets = mesh.tets
    faces = np.concatenate([tets[:, [1, 2, 3]], tets[:, [0, 2, 3]], tets[:, [0, 1, 3]],
                            tets[:, [0, 1, 2]]])
    faces = np.sort(faces, axis=1)
    unique, counts = np.unique(faces, axis=0, return_counts=True)
    return np.unique(unique[counts == 1])


def mesh_and_measure(cli, vti, n, fit, base):
    """fit: "on", "off", or "labels" (the thresholded label image, its smoothed labels' fit)."""
    out = "%s-fit-%s.vtu" % (base, fit)
    cmd = [cli, vti, "-n", str(n), "-o", out, "-q", "--number-of-threads", "1"]
    if fit == "labels":
        cmd[1] = base + "-labels.vti"
    else:
        cmd += ["--use-iso-value", "on", "--iso-value", str(ISO), "--fit-surface", fit]
    print(" ".join(cmd), flush=True)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       errors="replace")
    validity = re.search(r"validity: (.*)", p.stdout)
    if p.returncode != 0 or not validity or not validity.group(1).startswith("valid"):
        return None, "fit %s: the CLI exited %d: %s" % (
            fit, p.returncode, validity.group(1) if validity else p.stdout[-400:])
    mesh, _ = vm.read_vtu(out)
    if (vm.signed_volumes(mesh) <= 0).any():
        return None, "fit %s: a tet of volume <= 0" % fit
    return mesh, None


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("-n", type=int, default=3000)
    args = ap.parse_args()
    if not realdata_cases.source_available("skull"):
        print("skipped: %s (libcgal-demo) is not installed" % realdata_cases.CGAL_DATA)
        return 77
    os.makedirs(args.work, exist_ok=True)
    base = os.path.join(args.work, "grey-iso-skull-%d" % args.n)
    image = realdata_cases.write_case("skull", base + ".vti")
    vm.write_vti(base + "-labels.vti", realdata_cases.reference_labels("skull", image))
    voxel = min(image.spacing)
    within = {}
    failures = []
    for fit in ("off", "on", "labels"):
        mesh, error = mesh_and_measure(args.cli, base + ".vti", args.n, fit, base)
        if error:
            failures.append(error)
            continue
        vertices = boundary_vertices(mesh)
        value, grad = trilinear(image, mesh.points[vertices])
        distance = np.abs(value - ISO) / np.linalg.norm(grad, axis=1) / voxel
        within[fit] = float(np.mean(distance <= 0.25))
        print("fit %s: %d boundary vertices, median distance to the iso-surface %.3f voxel, "
              "%.1f %% within 0.25 voxel" % (fit, len(vertices), np.median(distance),
                                             100 * within[fit]), flush=True)
        if len(vertices) < 500:
            failures.append("fit %s: only %d boundary vertices" % (fit, len(vertices)))
    if "on" in within and within["on"] < MIN_WITHIN:
        failures.append("fit on: %.1f %% within 0.25 voxel, below %.0f %%" % (
            100 * within["on"], 100 * MIN_WITHIN))
    if "labels" in within and within["on"] < within["labels"] + MIN_GAIN_OVER_LABELS:
        failures.append("the grey fit is %.1f points above the labels' fit, below %.0f" % (
            100 * (within["on"] - within["labels"]), 100 * MIN_GAIN_OVER_LABELS))
    if "on" in within and "off" in within and within["on"] < within["off"] + MIN_GAIN:
        failures.append("the fit gains %.1f points, below %.0f" % (
            100 * (within["on"] - within["off"]), 100 * MIN_GAIN))
    if failures:
        print("FAILED: " + "; ".join(failures))
        return 1
    print("passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
