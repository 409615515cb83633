#!/usr/bin/python3
"""VoxelTet's CLI and the CGAL Mesh_3 peer (voxeltet-peer-cgal, perturb + exude) side by side
on the real label images of Testing/RealData, measured the same way by voxeltet_measures.

    /usr/bin/python3 Benchmarks/realdata_benchmark.py --bin build/bin --work /tmp/rd \
        aal-1mm:20000 harvardoxford-1mm:20000 jhu-2mm:5000 liver:9078

Each case is run once per mesher. VoxelTet: `voxeltet IN.vti -n N -o OUT.vtu -q` with the
default parameters (all cores); its time is the wall clock of the process. CGAL: the mesh size
S is searched (`--target-vertices N`, trial runs without perturb/exude, not timed), then
`--mesh-size S --optimize on` meshes once and reports its own meshing time (sequential).
A grey image (the skull) is given to the peer as its thresholded label image (value >= iso,
the CLI's rule), the image the measures use for both meshers. Prints one markdown table; the per-case logs and meshes stay in --work.
"""

import argparse
import os
import re
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "Testing", "Fuzz"))
sys.path.insert(0, os.path.join(HERE, "..", "Testing", "RealData"))
import voxeltet_measures as vm  # noqa: E402
import realdata_cases  # noqa: E402


def run(cmd, log):
    start = time.time()
    with open(log, "w") as f:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        f.write(" ".join(cmd) + "\n" + p.stdout)
    return p.returncode, p.stdout, time.time() - start


def row(case, n, mesher, valid, seconds, m):
    return ("| %s | %d | %s | %s | %d | %.2f %% | %d | %.2f %% | %d | %.2f | %d / %d / %d | %.3f | %.1f |"
            % (case, n, mesher, valid, m["vertices"], 100 * m["misclassification"],
               len(m["labels_absent"]), m["median_volume_error"], len(m["labels_1000_off_10"]),
               m["q1_min"], m["below6"], m["below12"], m["below18"], m["q4_mean"], seconds))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[1])
    ap.add_argument("cases", nargs="+", help="CASE:N")
    ap.add_argument("--bin", default="build/bin")
    ap.add_argument("--work", default="/tmp/voxeltet-realdata-benchmark")
    ap.add_argument("--meshers", default="voxeltet,cgal")
    args = ap.parse_args()
    os.makedirs(args.work, exist_ok=True)
    meshers = args.meshers.split(",")
    print("| image | N | mesher | valid | vertices | misclassified | labels absent | median volume "
          "error | labels >1000 voxels off >10 % | min dihedral | tets < 6 / 12 / 18 deg | "
          "mean Q4 | time s |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    for spec in args.cases:
        case, n = spec.split(":")
        n = int(n)
        vti = os.path.join(args.work, case + ".vti")
        image = realdata_cases.write_case(case, vti)
        ref = realdata_cases.reference_labels(case, image)
        extra = realdata_cases.CASES[case][3]
        if "voxeltet" in meshers:
            out = os.path.join(args.work, "%s-%d-voxeltet.vtu" % (case, n))
            code, text, seconds = run([os.path.join(args.bin, "voxeltet"), vti, "-n", str(n),
                                       "-o", out, "-q"] + extra,
                                      out.replace(".vtu", ".log"))
            valid = "yes" if code == 0 else ("**no** (exit %d)" % code)
            v = re.search(r"validity: (.*)", text)
            if code == 1 and v and "INVALID" in v.group(1):
                defects = re.findall(r"([1-9]\d*) (overlapping|over-shared faces|inverted/flat|"
                                     r"non-manifold edges|non-manifold vertices|misoriented "
                                     r"faces)", v.group(1))
                valid = "**no**: " + ", ".join("%s %s" % d for d in defects)
            if os.path.exists(out):
                mesh, grid = vm.read_vtu(out)
                m = vm.measure_mesh(ref, mesh, grid, n)
                print(row(case, n, "VoxelTet", valid, seconds, m), flush=True)
            else:
                print("| %s | %d | VoxelTet | %s | | | | | | | | | %.1f |" % (case, n, valid,
                                                                           seconds), flush=True)
        if "cgal" in meshers:
            if extra:  # a grey image: the peer meshes the thresholded labels (value >= iso)
                vti = os.path.join(args.work, case + "-labels.vti")
                vm.write_vti(vti, ref)
            peer = os.path.join(args.bin, "voxeltet-peer-cgal")
            base = os.path.join(args.work, "%s-%d-cgal" % (case, n))
            code, text, _ = run([peer, "--volume", vti, "--size", "0", "--target-vertices",
                                 str(n)], base + "-search.log")
            size = re.search(r"RESULT mesh_size (\S+)", text)
            if code != 0 or not size:
                print("| %s | %d | CGAL | search failed (exit %d) |" % (case, n, code))
                continue
            code, text, _ = run([peer, "--volume", vti, "--size", "0", "--mesh-size",
                                 size.group(1), "--optimize", "on", "--output", base + ".vtu"],
                                base + ".log")
            t = re.search(r"RESULT time_mesh (\S+)", text)
            v = re.search(r"RESULT valid (.*)", text)
            mesh, grid = vm.read_vtu(base + ".vtu")
            m = vm.measure_mesh(ref, mesh, grid, n)
            print(row(case, n, "CGAL (S %s)" % size.group(1), v.group(1) if v else "?",
                      float(t.group(1)) if t else float("nan"), m), flush=True)


if __name__ == "__main__":
    main()
