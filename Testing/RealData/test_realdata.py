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
# Misclassification (foreground voxel centres in a tet of another label or in no tet), at most
# CGAL Mesh_3's (perturb + exude) on the same image at the same N, as issue 11 targets: the
# figures of voxeltet-peer-cgal measured by Tools/Fuzz/realdata_benchmark.py (BENCHMARKS.md,
# "Real data and fuzzing"), rounded up to the next 0.5 %. The skull is a grey image, which
# the peer does not mesh: its bound is the one of the atlases' worst CGAL figure.
MISCLASSIFICATION_MAX = {
    ("aal-2mm", 3000): 0.225,
    ("aal-2mm", 8000): 0.155,
    ("harvardoxford-2mm", 3000): 0.19,
    ("harvardoxford-2mm", 8000): 0.13,
    ("jhu-2mm", 1500): 0.155,
    ("jhu-2mm", 5000): 0.08,
    ("skull", 1000): 0.225,
    ("skull", 4000): 0.155,
    ("liver-half", 2000): 0.03,
    ("liver-half", 9078): 0.02,
}
MEDIAN_VOLUME_ERROR_MAX = 1.5  # %, median over the labels of |V_mesh - V_voxels| / V_voxels
LARGE_LABEL_VOXELS = 1000  # labels of more voxels than this ...
LARGE_LABEL_ERROR_MAX = 10.0  # ... are off by at most this (%)
MIN_DIHEDRAL_FLOOR = 3.0  # degrees: the smallest dihedral angle of the mesh is above this
RESOLVABLE_CLUSTERS = 8.0  # a component of >= 8 * foreground / N voxels must be present ...
COMPONENT_PRESENCE = 0.5  # ... with at least half of its voxel centres in a tet of its label
MESH_OVER_FOREGROUND_MAX = 1.3  # the whole mesh's volume over the foreground's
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
    bound = MISCLASSIFICATION_MAX[(args.case, args.n)]
    if m["misclassification"] > bound:
        failures.append("misclassification %.2f %% > %.2f %%" % (100 * m["misclassification"],
                                                                 100 * bound))
    if m["median_volume_error"] > MEDIAN_VOLUME_ERROR_MAX:
        failures.append("median per-label volume error %.2f %% > %.2f %%" % (
            m["median_volume_error"], MEDIAN_VOLUME_ERROR_MAX))
    if m["labels_1000_off_10"]:
        failures.append("%d labels of > %d voxels off by > %.0f %%: %s" % (
            len(m["labels_1000_off_10"]), LARGE_LABEL_VOXELS, LARGE_LABEL_ERROR_MAX,
            m["labels_1000_off_10"][:20]))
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
