#!/usr/bin/python3
"""Real-data regression test (issue 11): one image of realdata_cases.py at one vertex budget N,
meshed by the CLI with its default parameters, measured by Testing/Fuzz/voxeltet_measures.py
against the image (not by VoxelTet's own code), and held to the bounds below.

    /usr/bin/python3 test_realdata.py --cli build/bin/voxeltet --case aal-2mm -n 3000 --work DIR

Exit 0: every bound holds; 1: a bound is broken (all broken bounds are printed); 77: the
image's Debian package (mricron-data, libcgal-demo) is not installed (ctest: skipped).
"""

# ----------------------------------------------------------------------------- bounds
# Regression bounds: what the merged main of 2026-12-17 10:20 UTC measured on each case (CLI,
# default parameters, one thread: deterministic), with a margin of about 10 % (misclassification,
# median volume error, labels off, rounded up) and half the measured minimum dihedral angle (at
# least 0.005 deg). They guard what works; they are NOT issue 11's targets, which the TARGETS
# table below states and the test prints beside the figures: misclassification at most CGAL
# Mesh_3's, median per-label volume error at most 1.5 %, no label of more than 1000 voxels off by
# more than 10 % (where CGAL itself does not reach 1.5 % or 0 labels at these small N / coarse
# images, CGAL's figure). The gap to them is the boundary: vertices on voxel faces, an inscribed
# polyhedron (mesh volume 0.82-0.98 of the foreground), issue 13's sub-voxel surfaces; and the
# near-flat tets where several materials meet, issue 12.
#   case, N: (misclassification max, median per-label volume error max in %, labels of more than
#   LARGE_LABEL_VOXELS voxels allowed off by more than LARGE_LABEL_ERROR_MAX, resolvable
#   components allowed missing, min dihedral floor in degrees)
BOUNDS = {
    # Session 18: the min dihedral floors re-set to half the measure at the session-18 head (CLI,
    # defaults; the late rescue to 18 deg and the graded junction cap merged), where they had
    # fallen far below it (the floors were 0.30-7.73 deg): aal-2mm 3000 / 8000 18.48 / 19.40,
    # harvardoxford-2mm 19.98 / 20.08, jhu-2mm 1500 / 5000 20.31 / 20.40, skull 4000 21.62,
    # aicha 3000 8.86 (0 / 7 / 33 tets below 6 / 12 / 18), jhu189-2mm 4000 18.95, inia19-1mm 6000
    # 18.04 deg; the other bounds and the comments after them unchanged.
    # Session 13: the median volume error of every label-image case re-set with the volume
    # balance (Algorithm.md section 5.2: each label within 0.5 % of its voxels' volume where
    # the guards allow), measured on main at the session's end (CLI, one thread): aal-2mm 3000 /
    # 8000 0.79 / 0.50 %, harvardoxford-2mm 0.60 / 0.50 %, jhu-2mm 1500 / 5000 0.80 / 0.50 %,
    # liver-coarse 2000 / 9078 0.50 / 0.40 %; bound = the measure + 0.3 points (above the band
    # the median moves by tenths with the path: jhu-2mm 1500 was 0.69 % before the boundary
    # flip became the last resort). The comments after the bounds below are earlier measures.
    # Every case re-set from the h3-lowmis measure (session 9: a slid patch vertex keeps its
    # star's volumes; curve and corner vertices take the fit's chord compensation; CLI, one
    # thread, 2026-12-24), same margins; the comment after each bound is that measure (the
    # figures they replaced are in git). Skull 4000's min dihedral: 18.13 deg, main 22.50.
    # aal-2mm 3000, jhu-2mm 1500, liver-coarse 9078: one bound each re-set from the h3-labels
    # measure (the clustering's sides of thin parts, issue 11), same margins: median volume error
    # 12.13 % (was 10.27 %), min dihedral 0.26 deg (was 3.28; misclassification 33.08 % against
    # 37.86 %, volume error 27.54 % against 31.18 %), median volume error 13.35 % (was 11.88 %;
    # the median of three labels). The other seven cases moved within their bounds, mostly down
    # (skull 1000: 23.23 % against 31.36 %).
    # aal-2mm 3000 and jhu-2mm 1500 / 5000 re-set from h3-labels (session 6: the dual's repair
    # priced with the repairs that finish a star, boundary sites pushed out to their faces),
    # same margins; they were 21.87 %, 10.27 %, 32, 0.15 / 33.08 %, 27.54 %, 0.26 / 17.96 %,
    # 21.56 %, 1.73 (measured as below, one thread, 2026-12-23).
    # aal-2mm 3000's large-label count re-set on the merge of the fit's reach (h3-fitreach: 8)
    # with the relocation of junction vertices (h3-slivers8: 15 alone), same margin: 13 labels
    # near the 10 % line cross it (CGAL: 13); it was 9.
    ("aal-2mm", 3000): (0.181, 1.1, 9, 1, 9.24),  # measured 16.38 %, 4.73 %, 8, 0 of 68, 0.86
    # aal-2mm 8000 and liver-coarse 2000: the median volume error re-set on the merge of the
    # voxel test (h12-coarse: the junction vertices' moves keep voxels, not volumes) with the
    # protrusion rule (h12-tips: liver-coarse 2000 alone 1.09 %), same margins; they were 2.6 and
    # 1.2 (measured 2.32 % and 1.05 %). aal-2mm 8000 now 6.59 % misclassified against 7.34 %, min
    # dihedral 11.44 against 1.28 deg; both stay within CGAL's (TARGETS).
    # aal-2mm 8000's median volume error re-set with the boundary 2-2 within the turn (session
    # 13, Algorithm.md section 5), same margin: 3.06 % against 2.66 %, min dihedral 18.29
    # against 11.44 deg, no tet below 18 deg, misclassification 6.62 % against 6.59 %; the
    # median of its 116 labels swings by that much on any change (with the interfaces' judged
    # 4-4 too: 2.58 %, min 9.83 deg); it was 3.0.
    ("aal-2mm", 8000): (0.081, 0.8, 1, 0, 9.70),  # 6.62 %, 3.06 %, 0, 0 of 93, 18.29
    ("harvardoxford-2mm", 3000): (0.142, 0.9, 4, 0, 9.99),  # 12.84 %, 3.50 %, 3, 0, 1.03
    # harvardoxford-2mm 8000's median volume error re-set with the voxel test (session 12,
    # Algorithm.md section 5: the junction vertices' free moves keep the voxels, not the
    # volumes), same margin: 5.99 %, 1.40 %, 0, 0, 5.12 against main's 6.43 %, 1.10 %, 0, 0,
    # 8.57 (tets below 18 deg 1 against 18, mean Q4 0.806 against 0.787); it was 1.3.
    ("harvardoxford-2mm", 8000): (0.071, 0.8, 1, 0, 10.04),  # 6.43 %, 1.16 %, 0, 0, 2.03
    # jhu-2mm 1500's median volume error re-set in session 14 (lowq's merge: vertices that reach
    # a patch after the enhancement slide on it, flat unsupported tets peeled beyond the
    # budgets; the slides' patch bound), same margin: 1.22 % (was 0.80), misclassification
    # 17.61 %, min dihedral 18.77 deg.
    ("jhu-2mm", 1500): (0.228, 1.5, 1, 1, 10.15),  # 20.65 %, 15.58 %, 0, 0 of 14, 10.56
    ("jhu-2mm", 5000): (0.105, 0.8, 1, 0, 10.20),  # 9.51 %, 7.96 %, 0, 0, 15.46
    # skull: re-set when the optimizer took the grey image (issue 13: boundary pass on the
    # thresholded labels, fit onto the grey values' iso-surface), same margins; it was
    # 23.23 %, 13.51 %, 1, 0, 10.46 (N 1000) and 6.43 %, 4.14 %, 0, 0, 6.28 (N 4000). N 4000
    # re-set again on the merge with the dual's stranded-site rule (h3-sheet: a site may lose its
    # last tet to the background, skull 4000 alone 4.70 %): 5.38 %, 4.34 %, Q1 min 27.47.
    # skull 1000 re-set with the fit's floor at 9/16 of the target and compensations up to half
    # a voxel (h3-fitreach; Algorithm.md 5.1), same margins: it was 14.60 %, 4.48 %, 0, 0, 18.49.
    ("skull", 1000): (0.088, 4.6, 1, 0, 11.25),  # 7.99 %, 4.16 %, 0, 0, 22.50
    ("skull", 4000): (0.039, 3.2, 1, 0, 10.81),  # 3.49 %, 2.83 %, 0, 0, 18.13
    ("liver-coarse", 2000): (0.026, 0.8, 1, 0, 10.95),  # 1.93 %, 1.26 %, 0, 0, 22.50
    # liver-coarse 9078's median volume error re-set when the clustering's energy tolerance became
    # 3e-4 (session 11), same margin: 1.75 % (main at 1e-4: 1.56 %); the median of its four labels
    # is the mean of two (label 85 has 998 voxels) and swings by the seed: seeds 1 / 2 give 0.47 /
    # 2.64 % at 3e-4 and 0.30 / 2.25 % at 1e-4; misclassification 0.88 % against 0.87 %.
    ("liver-coarse", 9078): (0.010, 0.7, 1, 0, 11.25),  # 0.88 %, 1.75 %, 0, 0, 22.50
    # mricron-data's other label maps (session 15, main 2b3d0bf, CLI, one thread), the same
    # margins. AICHA at 3000 misses issue 11's CGAL target (median volume error 11.75 % against
    # 9.40 %, 21 labels off against 11): cortical parcels one or two 2 mm voxels thick at a mean
    # cluster of 48 voxels. inia19's absent labels (155 at N 6000) are smaller than a cluster.
    ("aicha", 3000): (0.282, 13.0, 24, 0, 4.43),  # 25.60 %, 11.75 %, 21, 0 of 23, 0.61
    ("jhu189-2mm", 4000): (0.113, 1.3, 1, 0, 9.47),  # 10.25 %, 0.99 %, 0, 0 of 70, 1.56
    ("inia19-1mm", 6000): (0.278, 49.5, 3, 0, 9.02),  # 25.25 %, 44.99 %, 2, 0 of 45, 2.44
}
# Issue 11's targets per case, from CGAL Mesh_3 (voxeltet-peer-cgal, perturb + exude, the vertex
# count within 5 % of N) measured by Benchmarks/realdata_benchmark.py --meshers cgal on
# 2026-12-17 (BENCHMARKS.md, "Real data and fuzzing"): misclassification, median volume error,
# labels off; 1.5 % and 0 where CGAL is better. The skull's CGAL mesh is of its thresholded label
# image; on the coarse liver the peer's size search ended at 1374 and 8377 vertices.
TARGETS = {
    ("aal-2mm", 3000): (0.1828, 5.67, 13),
    ("aal-2mm", 8000): (0.0975, 2.69, 0),
    ("harvardoxford-2mm", 3000): (0.1291, 3.56, 5),
    ("harvardoxford-2mm", 8000): (0.0769, 2.17, 0),
    ("jhu-2mm", 1500): (0.2262, 16.59, 1),
    ("jhu-2mm", 5000): (0.0768, 6.29, 0),
    ("skull", 1000): (0.0833, 3.52, 0),
    ("skull", 4000): (0.0193, 1.5, 0),
    ("liver-coarse", 2000): (0.0295, 12.02, 0),
    ("liver-coarse", 9078): (0.0119, 3.52, 0),
    # the other label maps: CGAL measured by realdata_benchmark.py --meshers cgal, session 15
    ("aicha", 3000): (0.3122, 9.40, 11),
    ("jhu189-2mm", 4000): (0.1349, 7.92, 3),
    ("inia19-1mm", 6000): (0.6479, 100.0, 15),
}
LARGE_LABEL_VOXELS = 1000  # labels of more voxels than this ...
LARGE_LABEL_ERROR_MAX = 10.0  # ... are off by at most this (%)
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
sys.path.insert(0, os.path.join(HERE, "..", "Fuzz"))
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
    mis_max, median_max, off_max, components_max, floor = BOUNDS[(args.case, args.n)]
    if len(m["components_missing"]) > components_max:
        failures.append("%d of the %d components of >= %.0f voxels are missing (at most %d; "
                        "label, voxels, share covered): %s" % (
                            len(m["components_missing"]), m["components_checked"],
                            m["resolvable_voxels"], components_max, m["components_missing"][:10]))
    if m["missing_resolvable"]:
        failures.append("labels with a component of >= %.0f voxels have no tet: %s" % (
            m["resolvable_voxels"], m["missing_resolvable"]))
    print("bounds: misclassification <= %.1f %%, median volume error <= %.1f %%, <= %d labels of "
          "> %d voxels off by > %.0f %%, <= %d components missing, min dihedral > %.3f deg, a "
          "component of >= %.0f voxels present with >= %.0f %% of it in its label" % (
              100 * mis_max, median_max, off_max, LARGE_LABEL_VOXELS, LARGE_LABEL_ERROR_MAX,
              components_max, floor, m["resolvable_voxels"], 100 * COMPONENT_PRESENCE))
    target = TARGETS[(args.case, args.n)]
    print("issue 11 target (CGAL Mesh_3): misclassification <= %.2f %%, median volume error <= "
          "%.2f %%, <= %d labels off: %s" % (
              100 * target[0], target[1], target[2],
              "met" if (m["misclassification"] <= target[0] and
                        m["median_volume_error"] <= target[1] and
                        len(m["labels_1000_off_10"]) <= target[2]) else "not met"))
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
    if m["q1_min"] <= floor:
        failures.append("min dihedral %.3f deg <= %.3f deg (%d tets below 6 deg)" % (
            m["q1_min"], floor, m["below6"]))
    for name in (".vti", ".vtu"):
        os.remove(base + name)
    if failures:
        print("FAILED:\n  " + "\n  ".join(failures))
        return 1
    print("passed")
    return 0


if __name__ == "__main__":
    sys.exit(main())
