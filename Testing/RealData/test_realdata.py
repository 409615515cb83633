#!/usr/bin/python3
"""Real-data regression test (issue 11): one image of realdata_cases.py at one vertex budget N,
meshed by the CLI with its default parameters, measured by Tools/Fuzz/voxeltet_measures.py
against the image (not by VoxelTet's own code), and held to the bounds below.

    /usr/bin/python3 test_realdata.py --cli build/bin/voxeltet --case aal-2mm -n 3000 --work DIR

Exit 0: every bound holds; 1: a bound is broken (all broken bounds are printed); 77: the
image's Debian package (mricron-data, libcgal-demo) is not installed (ctest: skipped).
"""

# ----------------------------------------------------------------------------- bounds
# The coordinator tunes these after merging; every figure is printed, pass or fail.
#
# Per case (image, N): (misclassification max, median per-label volume error max in %, number
# of labels of more than LARGE_LABEL_VOXELS voxels allowed off by more than LARGE_LABEL_ERROR_MAX).
# Issue 11's targets: misclassification at most CGAL Mesh_3's, median per-label volume error at
# most 1.5 %, no label of more than 1000 voxels off by more than 10 %. Where CGAL itself (at these
# small N / coarse images) does not reach 1.5 % or 0 labels, the bound is CGAL's figure. CGAL's
# figures: voxeltet-peer-cgal (perturb + exude, the vertex count within 5 % of N) measured by
# Tools/Fuzz/realdata_benchmark.py --meshers cgal on 2026-12-17 (BENCHMARKS.md, "Real data and
# fuzzing"); misclassification rounded up to the next 0.5 %, volume errors up to the next 0.5 %.
# The skull's CGAL mesh is of its thresholded label image (the peer takes labels).
#   case, N                   CGAL: misclassified, median error, labels off
BOUNDS = {
    ("aal-2mm", 3000): (0.185, 6.0, 13),  # 18.28 %, 5.67 %, 13
    ("aal-2mm", 8000): (0.10, 3.0, 0),  # 9.75 %, 2.69 %, 0
    ("harvardoxford-2mm", 3000): (0.13, 4.0, 5),  # 12.91 %, 3.56 %, 5
    ("harvardoxford-2mm", 8000): (0.08, 2.5, 0),  # 7.69 %, 2.17 %, 0
    ("jhu-2mm", 1500): (0.23, 17.0, 1),  # 22.62 %, 16.59 %, 1
    ("jhu-2mm", 5000): (0.08, 6.5, 0),  # 7.68 %, 6.29 %, 0
    ("skull", 1000): (0.085, 4.0, 0),  # 8.33 %, 3.52 %, 0
    ("skull", 4000): (0.02, 1.5, 0),  # 1.93 %, 0.83 %, 0
    # the peer's size search ended at 1374 and 8377 vertices here (10 trials), not within 5 %
    ("liver-coarse", 2000): (0.03, 12.5, 0),  # 2.95 %, 12.02 %, 0 (at 1374 vertices)
    ("liver-coarse", 9078): (0.015, 4.0, 0),  # 1.19 %, 3.52 %, 0 (at 8377 vertices)
}
LARGE_LABEL_VOXELS = 1000  # labels of more voxels than this ...
LARGE_LABEL_ERROR_MAX = 10.0  # ... are off by at most this (%)
MIN_DIHEDRAL_FLOOR = 3.0  # degrees: the smallest dihedral angle of the mesh is above this
RESOLVABLE_CLUSTERS = 8.0  # a component of >= 8 * foreground / N voxels must be present ...
COMPONENT_PRESENCE = 0.5  # ... with at least half of its voxel centres in a tet of its label
MESH_OVER_FOREGROUND_MAX = 1.3  # the whole mesh's volume over the foreground's, and no such
# resolvable label with more than twice its voxel volume in tets
# ----------------------------------------------------------------------------------------

import argparse
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
sys.path.insert(0, os.path.join(HERE, "..", "..", "Tools", "Fuzz"))
import realdata_cases  # noqa: E402
import voxeltet_measures as vm  # noqa: E402


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--cli", required=True)
    ap.add_argument("--case", required=True, choices=sorted(realdata_cases.CASES))
    ap.add_argument("-n", type=int, required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--threads", type=int, default=1)
    args = ap.parse_args()
    if not realdata_cases.source_available(args.case):
        print("skipped: the source of %s (%s) is not installed" % (
            args.case, realdata_cases.CASES[args.case][0]))
        return 77
    os.makedirs(args.work, exist_ok=True)
    base = os.path.join(args.work, "%s-%d" % (args.case, args.n))
    image = realdata_cases.write_case(args.case, base + ".vti")
    reference = realdata_cases.reference_labels(args.case, image)
    cmd = [args.cli, base + ".vti", "-n", str(args.n), "-o", base + ".vtu", "-q",
           "--number-of-threads", str(args.threads)] + realdata_cases.CASES[args.case][3]
    print(" ".join(cmd), flush=True)
    start = time.time()
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                       errors="replace")
    seconds = time.time() - start
    validity = re.search(r"validity: (.*)", p.stdout)
    for line in p.stdout.splitlines():
        if "warning" in line.lower() or "fallback" in line.lower() or "validity" in line:
            print("  cli: " + line.strip())
    print("exit %d after %.1f s" % (p.returncode, seconds))
    failures = []
    if p.returncode != 0:
        failures.append("the CLI exited %d: %s" % (
            p.returncode, validity.group(1) if validity else p.stdout.strip()[-400:]))
    if not os.path.exists(base + ".vtu"):
        print("FAILED: " + "; ".join(failures or ["no mesh written"]))
        return 1
    mesh, grid = vm.read_vtu(base + ".vtu")
    m = vm.measure_mesh(reference, mesh, grid, args.n, presence=COMPONENT_PRESENCE,
                        resolvable_clusters=RESOLVABLE_CLUSTERS)
    print(vm.summary_line(m))
    worst = sorted(((abs(v["error_percent"]), k, v["voxels"]) for k, v in m["per_label"].items()
                    if v["voxels"] > LARGE_LABEL_VOXELS), reverse=True)[:5]
    print("largest |volume error| of labels > %d voxels: %s" % (
        LARGE_LABEL_VOXELS, ", ".join("label %d (%d voxels) %.1f %%" % (k, n, e)
                                      for e, k, n in worst)))
    if m["flat_tets"] or m["over_shared_faces"]:
        failures.append("%d tets of volume <= 0, %d faces in more than two tets" % (
            m["flat_tets"], m["over_shared_faces"]))
    if m["components_missing"]:
        failures.append("%d of the %d components of >= %.0f voxels are missing (label, voxels, "
                        "share covered): %s" % (len(m["components_missing"]),
                                                m["components_checked"], m["resolvable_voxels"],
                                                m["components_missing"][:10]))
    if m["missing_resolvable"]:
        failures.append("labels with a component of >= %.0f voxels have no tet: %s" % (
            m["resolvable_voxels"], m["missing_resolvable"]))
    mis_max, median_max, off_max = BOUNDS[(args.case, args.n)]
    print("bounds: misclassification <= %.1f %%, median volume error <= %.1f %%, <= %d labels of "
          "> %d voxels off by > %.0f %%, min dihedral > %.1f deg, every component of >= %.0f "
          "voxels with >= %.0f %% of it in its label" % (
              100 * mis_max, median_max, off_max, LARGE_LABEL_VOXELS, LARGE_LABEL_ERROR_MAX,
              MIN_DIHEDRAL_FLOOR, m["resolvable_voxels"], 100 * COMPONENT_PRESENCE))
    if m["misclassification"] > mis_max:
        failures.append("misclassification %.2f %% > %.2f %%" % (100 * m["misclassification"],
                                                                 100 * mis_max))
    if m["median_volume_error"] > median_max:
        failures.append("median per-label volume error %.2f %% > %.2f %%" % (
            m["median_volume_error"], median_max))
    off = [k for k, v in m["per_label"].items()
           if v["voxels"] > LARGE_LABEL_VOXELS and abs(v["error_percent"]) > LARGE_LABEL_ERROR_MAX]
    if len(off) > off_max:
        failures.append("%d labels of > %d voxels off by > %.0f %% (at most %d): %s" % (
            len(off), LARGE_LABEL_VOXELS, LARGE_LABEL_ERROR_MAX, off_max, sorted(off)[:20]))
    if m["overgrown_resolvable"]:
        failures.append("labels with a component of >= %.0f voxels have more than twice their "
                        "voxel volume in tets: %s" % (m["resolvable_voxels"],
                                                       m["overgrown_resolvable"]))
    if m["mesh_over_foreground"] > MESH_OVER_FOREGROUND_MAX:
        failures.append("mesh volume %.2fx the foreground's" % m["mesh_over_foreground"])
    if m["q1_min"] <= MIN_DIHEDRAL_FLOOR:
        failures.append("min dihedral %.3f deg <= %.1f deg (%d tets below 6 deg)" % (
            m["q1_min"], MIN_DIHEDRAL_FLOOR, m["below6"]))
    for name in (".vti", ".vtu"):
        os.remove(base + name)
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
