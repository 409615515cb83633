#!/usr/bin/python3
"""Fuzz harness of the VoxelTet CLI (issue 11): random label volumes, one CLI run each, every
run classified. Run with /usr/bin/python3 (numpy, scipy, vtkmodules).

    /usr/bin/python3 Testing/Fuzz/voxeltet_fuzz.py --count 2000 --seed 1 --keep /tmp/fuzz-fails
    /usr/bin/python3 Testing/Fuzz/voxeltet_fuzz.py --replay /tmp/fuzz-fails/fuzz-1-00042.json

Volume i of seed s is drawn from numpy's Generator(PCG64([s, i])): the same (seed, index,
--min-size, --max-size) gives the same volume and N on every machine. A volume has 1 to 8
labels painted by 1 to 4 features among: balls, boxes, thin sheets (1-2 voxels), tubes (radius
0.6-2 voxels), tiny components (1-27 voxels) beside a big one, objects crossing the image
border, junctions of 3-4 labels (a ball cut into sectors), salt-and-pepper noise, cavities (a
hollow ball, sometimes with another label inside), tunnels (a torus, a box with a hole), two
boxes touching at a corner or an edge, a label filling the image; label values are 1..8, or
(one volume in six) large values such as 65535 and negative ones; the spacing is isotropic or
anisotropic up to 1:5; N is log-uniform from 4 to 20 % of the foreground voxels.

Each volume is meshed by `voxeltet IN.vti -n N -o OUT.vtu --number-of-threads 1 -q` with a
timeout (--timeout at 64^3 voxels or N = 10000, scaled down with the voxel count and N, at
least 30 s), and classified:
  crash     killed by a signal (or exit code >= 128)
  hang      not finished within the timeout
  refused   exit 2 or 3 (bad input / option), or exit 1 with "more 6-connected components
            than NumberOfClusters" (the clustering refuses the budget), or exit 1 with "the
            sites do not span 3D" / "at least 4 sites are needed" / "no tetrahedron is left" on a
            volume no part of which
            is three voxels thick in every direction (the documented limit of 1- and 2-voxel sheets and
            tubes) or with no resolvable component (see missing) at this N, with the message
  invalid   exit 1 and the validity line is INVALID (the defects are counted)
  failed    exit 1 otherwise (meshing failed), with the message
  missing   exit 0, but a label with a 6-connected component of >= 8 * foreground / N voxels
            in its part three voxels thick in every direction (voxeltet_measures.thick_voxels)
            has no tet (MaterialId) in the mesh
  overgrown exit 0, but such a label's mesh volume is more than 2x its voxel volume, or the
            mesh volume is more than 1.3x the foreground volume
  valid     exit 0 and none of the above
(missing and overgrown are flags: a run can have both; its class is the first of the list.)
The summary (markdown) counts the classes, by N band and by anisotropy, with the invalid
meshes' defects and the messages of refusals and failures. --keep DIR copies the volume of
every run that is not valid (and not a refusal, unless --keep-refused) as DIR/fuzz-S-I.vti with
a .json of its N, class and message; --replay FILE... reruns such files. --assert makes the
exit code 1 when a crash, hang, invalid, failed, missing or overgrown run occurred (ctest).
"""

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
import threading
from concurrent.futures import ThreadPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import voxeltet_measures as vm  # noqa: E402

FEATURES = ["ball", "box", "sheet", "tube", "tiny", "border", "junction", "noise", "cavity",
            "tunnel", "corner", "fill"]
CLASSES = ["valid", "invalid", "crash", "hang", "refused", "failed", "missing", "overgrown"]
PROGRESS_LOCK = threading.Lock()
FAILING = {"invalid", "crash", "hang", "failed", "missing", "overgrown"}


# ---------------------------------------------------------------- volumes
def _grid(shape):
    return np.meshgrid(*[np.arange(n, dtype=np.float64) for n in shape], indexing="ij")


def _random_point(rng, shape, margin=0.0):
    return np.array([rng.uniform(margin, max(margin, n - 1 - margin)) for n in shape])


def _segment_distance(z, y, x, a, b):
    d = b - a
    length2 = max(float(d @ d), 1e-12)
    t = ((z - a[0]) * d[0] + (y - a[1]) * d[1] + (x - a[2]) * d[2]) / length2
    t = np.clip(t, 0.0, 1.0)
    return np.sqrt((z - a[0] - t * d[0]) ** 2 + (y - a[1] - t * d[1]) ** 2 +
                   (x - a[2] - t * d[2]) ** 2)


def paint(rng, volume, feature, labels):
    """Paints one feature into volume (indexed [k, j, i]) with labels drawn from labels."""
    shape = volume.shape
    z, y, x = _grid(shape)
    small = min(shape)

    def pick():
        return labels[rng.integers(len(labels))]

    def ball_mask(centre, radius):
        return (z - centre[0]) ** 2 + (y - centre[1]) ** 2 + (x - centre[2]) ** 2 <= radius ** 2

    if feature == "ball":
        r = rng.uniform(0.15, 0.4) * small
        volume[ball_mask(_random_point(rng, shape, r * 0.5), r)] = pick()
    elif feature == "box":
        lo = [rng.integers(0, n // 2) for n in shape]
        hi = [rng.integers(l + 2, n + 1) for l, n in zip(lo, shape)]
        volume[lo[0]:hi[0], lo[1]:hi[1], lo[2]:hi[2]] = pick()
    elif feature == "sheet":
        axis = rng.integers(3)
        thick = int(rng.integers(1, 3))
        pos = int(rng.integers(1, shape[axis] - thick))
        sl = [slice(int(rng.integers(0, n // 3)), int(rng.integers(2 * n // 3, n + 1)))
              for n in shape]
        sl[axis] = slice(pos, pos + thick)
        volume[tuple(sl)] = pick()
    elif feature == "tube":
        a, b = _random_point(rng, shape), _random_point(rng, shape)
        r = rng.uniform(0.6, 2.0)
        volume[_segment_distance(z, y, x, a, b) <= r] = pick()
    elif feature == "tiny":
        r = rng.uniform(0.2, 0.35) * small
        c = _random_point(rng, shape, r)
        big = pick()
        volume[ball_mask(c, r)] = big
        for _ in range(int(rng.integers(1, 9))):
            size = int(rng.integers(1, 4))
            p = [int(rng.integers(0, n - size + 1)) for n in shape]
            block = volume[p[0]:p[0] + size, p[1]:p[1] + size, p[2]:p[2] + size]
            block[...] = pick()
    elif feature == "border":
        r = rng.uniform(0.25, 0.5) * small
        c = _random_point(rng, shape)
        axis = rng.integers(3)
        c[axis] = rng.choice([0.0, shape[axis] - 1.0]) + rng.uniform(-0.3, 0.3) * r
        volume[ball_mask(c, r)] = pick()
    elif feature == "junction":
        r = rng.uniform(0.25, 0.45) * small
        c = _random_point(rng, shape, r * 0.7)
        inside = ball_mask(c, r)
        parts = int(rng.integers(3, 5))
        angle = np.arctan2(y - c[1], x - c[2]) + math.pi
        sector = np.minimum((angle / (2 * math.pi) * parts).astype(int), parts - 1)
        if parts == 4 and rng.random() < 0.5:  # 4 labels meeting at a point: split by z too
            sector = (sector % 2) + 2 * (z > c[0])
        chosen = [labels[(k + int(rng.integers(len(labels)))) % len(labels)] for k in range(parts)]
        for k in range(parts):
            volume[inside & (sector == k)] = chosen[k]
    elif feature == "noise":
        p = rng.uniform(0.001, 0.03)
        flip = rng.random(shape) < p
        values = np.array(labels + [0])[rng.integers(0, len(labels) + 1, size=shape)]
        volume[flip] = values[flip]
    elif feature == "cavity":
        r = rng.uniform(0.25, 0.45) * small
        c = _random_point(rng, shape, r)
        volume[ball_mask(c, r)] = pick()
        inner = r * rng.uniform(0.3, 0.7)
        volume[ball_mask(c, inner)] = 0 if rng.random() < 0.6 else pick()
    elif feature == "tunnel":
        c = _random_point(rng, shape, 0.3 * small)
        if rng.random() < 0.5:  # torus in the xy plane
            big_r = rng.uniform(0.15, 0.3) * small
            small_r = rng.uniform(0.3, 0.6) * big_r
            ring = np.sqrt((y - c[1]) ** 2 + (x - c[2]) ** 2) - big_r
            volume[ring ** 2 + (z - c[0]) ** 2 <= small_r ** 2] = pick()
        else:  # a box with a cylindrical hole along one axis
            half = rng.uniform(0.15, 0.3) * small
            box = (np.abs(z - c[0]) <= half) & (np.abs(y - c[1]) <= half) & \
                (np.abs(x - c[2]) <= half)
            hole = (y - c[1]) ** 2 + (x - c[2]) ** 2 <= (half * rng.uniform(0.3, 0.6)) ** 2
            volume[box & ~hole] = pick()
    elif feature == "corner":
        half = max(2, int(rng.uniform(0.12, 0.25) * small))
        c = [int(rng.integers(half, n - half)) for n in shape]
        a, b = pick(), pick()
        if rng.random() < 0.3 and len(labels) > 1:
            while b == a:
                b = pick()
        volume[c[0] - half:c[0], c[1] - half:c[1], c[2] - half:c[2]] = a
        if rng.random() < 0.5:  # at a corner
            volume[c[0]:c[0] + half, c[1]:c[1] + half, c[2]:c[2] + half] = b
        else:  # along an edge
            volume[c[0] - half:c[0], c[1]:c[1] + half, c[2]:c[2] + half] = b
    elif feature == "fill":
        volume[...] = pick()
    else:
        raise ValueError(feature)


def generate(seed, index, min_size=16, max_size=64):
    """(labels [k, j, i], spacing, N, description) of volume index of seed."""
    rng = np.random.Generator(np.random.PCG64([seed, index]))
    shape = tuple(int(rng.integers(min_size, max_size + 1)) for _ in range(3))
    base = float(rng.choice([0.5, 1.0, 1.0, 2.0, 0.3]))
    if rng.random() < 0.5:
        spacing = [base] * 3
    else:
        ratio = float(rng.uniform(1.0, 5.0))
        spacing = [base, base, base * ratio]
        if rng.random() < 0.5:
            spacing[1] = base * float(rng.uniform(1.0, ratio))
        rng.shuffle(spacing)
    nlabels = int(rng.integers(1, 9))
    if rng.random() < 1.0 / 6.0:
        pool = [65535, 65534, 40000, 1000, 300, 7, -1, -2, -300, -32768]
        labels = [int(v) for v in rng.choice(pool, size=nlabels, replace=False)]
    else:
        labels = list(range(1, nlabels + 1))
    if min(labels) < 0:
        dtype = np.int32
    elif max(labels) > 255:
        dtype = np.uint16
    else:
        dtype = np.uint8
    volume = np.zeros(shape, dtype=np.int64)
    features = list(rng.choice(FEATURES, size=int(rng.integers(1, 5)), replace=True))
    # the order matters: a fill first, noise last
    features.sort(key=lambda f: (f != "fill", f == "noise"))
    for feature in features:
        paint(rng, volume, feature, labels)
    fg = int(np.count_nonzero(volume))
    if fg == 0:
        volume[shape[0] // 2, shape[1] // 2, shape[2] // 2] = labels[0]
        fg = 1
    high = max(4.0, 0.2 * fg)
    n = int(round(math.exp(rng.uniform(math.log(4.0), math.log(high)))))
    description = {"seed": seed, "index": index, "dims": list(shape[::-1]),
                   "spacing": [spacing[2], spacing[1], spacing[0]], "labels": labels,
                   "features": features, "N": n, "foreground": fg}
    return volume.astype(dtype), (spacing[2], spacing[1], spacing[0]), n, description


# ---------------------------------------------------------------- runs
def timeout_for(voxels, n, maximum):
    """maximum at 64^3 voxels or N = 10000 and above, proportionally less for smaller volumes
    and budgets, at least 30 s (one thread on a shared machine)."""
    return max(30.0, min(maximum, maximum * max(voxels / 64.0 ** 3, n / 10000.0)))


DEFECT_RE = re.compile(r"(\d+) (inverted/flat|over-shared faces|misoriented faces|overlapping|"
                       r"unused vertices|non-manifold edges|non-manifold vertices|bad indices)")


def classify(cli, vti, n, image, work, timeout, extra=()):
    """Runs the CLI on vti and classifies the run (a dict: class, message, defects, measures)."""
    out = os.path.join(work, os.path.basename(vti).replace(".vti", ".vtu"))
    cmd = [cli, vti, "-n", str(n), "-o", out, "--number-of-threads", "1", "-q"] + list(extra)
    start = time.time()
    try:
        p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                           errors="replace", timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"class": "hang", "message": "no result in %.0f s" % timeout,
                "seconds": time.time() - start}
    seconds = time.time() - start
    result = {"seconds": round(seconds, 3), "exit": p.returncode}
    errors = [l for l in p.stderr.splitlines() if l.strip() and "WARN|" not in l]
    last = errors[-1].strip() if errors else ""
    if p.returncode < 0 or p.returncode >= 128:
        result.update({"class": "crash", "message": "signal %d: %s" % (
            -p.returncode if p.returncode < 0 else p.returncode - 128, last[:200])})
        return result
    if p.returncode in (2, 3):
        result.update({"class": "refused", "message": last[:300]})
        return result
    validity = re.search(r"validity: (.*)", p.stdout)
    warnings = sorted(set(re.sub(r"\d+(\.\d+)?(e[-+]?\d+)?", "#", l.strip())[:120]
                          for l in p.stdout.splitlines() + p.stderr.splitlines()
                          if "warning" in l.lower() or "fallback" in l.lower()))
    result["warnings"] = warnings
    if p.returncode == 1:
        if validity and "INVALID" in validity.group(1):
            defects = {name: int(count) for count, name in DEFECT_RE.findall(validity.group(1))
                       if int(count) > 0}
            result.update({"class": "invalid", "defects": defects,
                           "message": ", ".join("%d %s" % (c, d) for d, c in defects.items())})
        elif ("do not span 3D" in last or "sites are needed" in last or
              "no tetrahedron is left" in last) and (
                not vm.thick_voxels(image.values != 0).any() or
                not vm.resolvable_components(image, n)):
            # nothing of the foreground is three voxels thick (every site on a mid-surface: the
            # documented limit of parts thinner than the clustering can resolve), or no
            # component is resolvable at this N: the dual's refusal to make no tetrahedron
            result.update({"class": "refused", "message": last[:300]})
        elif "connected components than NumberOfClusters" in last:
            # the clustering refuses a budget below the component count (issue 11's
            # "refusals"): counted apart from the failures
            result.update({"class": "refused", "message": last[:300]})
        else:
            result.update({"class": "failed", "message": last[:300]})
        if os.path.exists(out):
            os.remove(out)
        return result
    if p.returncode != 0 or not os.path.exists(out):
        result.update({"class": "failed", "message": "exit %d, no mesh: %s" % (p.returncode,
                                                                              last[:200])})
        return result
    mesh, grid = vm.read_vtu(out)
    m = vm.measure_mesh(image, mesh, grid, n)
    os.remove(out)
    result["measures"] = {k: m[k] for k in ("vertices", "tets", "misclassification",
                                            "background_in_mesh", "mesh_over_foreground",
                                            "median_volume_error", "labels_absent",
                                            "missing_resolvable", "overgrown_resolvable",
                                            "q1_min", "below6", "vertex_stray")}
    flags = []
    if m["missing_resolvable"]:
        flags.append("missing")
    if m["overgrown_resolvable"] or m["mesh_over_foreground"] > 1.3:
        flags.append("overgrown")
    result["flags"] = flags
    result["class"] = flags[0] if flags else "valid"
    msg = []
    if m["missing_resolvable"]:
        msg.append("missing labels %s (components >= %.0f voxels)" % (
            m["missing_resolvable"], m["resolvable_voxels"]))
    if flags and "overgrown" in flags:
        worst = max((v["mesh_volume"] / v["voxel_volume"], k) for k, v in m["per_label"].items())
        msg.append("mesh/foreground %.2f, label %d at %.1fx its voxel volume" % (
            m["mesh_over_foreground"], worst[1], worst[0]))
    result["message"] = "; ".join(msg)
    return result


def run_one(args, cli, seed, index, work):
    labels, spacing, n, desc = generate(seed, index, args.min_size, args.max_size)
    image = vm.Image(labels, spacing)
    vti = os.path.join(work, "fuzz-%d-%05d.vti" % (seed, index))
    vm.write_vti(vti, image)
    r = classify(cli, vti, n, image, work, timeout_for(labels.size, n, args.timeout), args.extra)
    r.update(desc)
    keep = r["class"] in FAILING or (args.keep_refused and r["class"] == "refused")
    if args.keep and keep:
        os.makedirs(args.keep, exist_ok=True)
        shutil.copy(vti, os.path.join(args.keep, os.path.basename(vti)))
        with open(os.path.join(args.keep, os.path.basename(vti)[:-4] + ".json"), "w") as f:
            json.dump(r, f, indent=1, default=str)
    os.remove(vti)
    with PROGRESS_LOCK:
        if args.results:  # one line per run as it ends (the file is rewritten in order at the end)
            with open(args.results + ".partial", "a") as f:
                f.write(json.dumps(r, default=str) + "\n")
        sys.stderr.write("%d/%d %s N=%d %s %.1f s\n" % (seed, index, "x".join(map(str, r["dims"])),
                                                      r["N"], r["class"], r.get("seconds", 0)))
    return r


def replay(args, cli, path, work):
    if path.endswith(".json"):
        with open(path) as f:
            desc = json.load(f)
        vti = path[:-5] + ".vti"
    else:
        vti = path
        with open(path[:-4] + ".json") as f:
            desc = json.load(f)
    image = vm.read_vti(vti)
    n = int(args.n) if args.n else int(desc["N"])
    # a replay waits the full --timeout, whatever the volume's size
    r = classify(cli, os.path.abspath(vti), n, image, work, args.timeout, args.extra)
    print("%s: N %d, was %s (%s), now %s: %s (%.1f s)" % (
        vti, n, desc.get("class"), desc.get("message", ""), r["class"], r.get("message", ""),
        r.get("seconds", 0)))
    return r


# ---------------------------------------------------------------- summary
def n_band(n):
    return "N < 20" if n < 20 else "20-199" if n < 200 else "200-1999" if n < 2000 else ">= 2000"


def anisotropy_band(spacing):
    ratio = max(spacing) / min(spacing)
    return "1:1" if ratio < 1.0001 else "<= 1:2" if ratio <= 2.0 else "1:2-1:5"


def table(results, key, title):
    groups = {}
    for r in results:
        groups.setdefault(key(r), []).append(r)
    lines = ["| %s | runs | %s |" % (title, " | ".join(CLASSES)),
             "|---|---|%s|" % "|".join("---" for _ in CLASSES)]
    for g in sorted(groups, key=str):
        rs = groups[g]
        cells = []
        for c in CLASSES:
            k = sum(1 for r in rs if r["class"] == c)
            cells.append("%d (%.1f %%)" % (k, 100.0 * k / len(rs)) if k else "0")
        lines.append("| %s | %d | %s |" % (g, len(rs), " | ".join(cells)))
    return lines


def summary(results, header):
    lines = [header, ""]
    total = len(results)
    counts = {c: sum(1 for r in results if r["class"] == c) for c in CLASSES}
    lines.append("| class | runs |")
    lines.append("|---|---|")
    for c in CLASSES:
        lines.append("| %s | %d |" % (c, counts[c]))
    lines.append("| total | %d |" % total)
    flags_both = sum(1 for r in results if len(r.get("flags", [])) == 2)
    lines.append("")
    lines.append("Runs flagged both missing and overgrown: %d." % flags_both)
    defects = {}
    for r in results:
        for d in r.get("defects", {}):
            defects[d] = defects.get(d, 0) + 1
    if defects:
        lines.append("Invalid meshes by defect (a mesh can have several): " + ", ".join(
            "%s %d" % (d, c) for d, c in sorted(defects.items())) + ".")
    lines.append("")
    lines += table(results, lambda r: n_band(r["N"]), "N band")
    lines.append("")
    lines += table(results, lambda r: anisotropy_band(r["spacing"]), "anisotropy")
    lines.append("")
    lines += table(results, lambda r: "%d label%s" % (len(r["labels"]), "s" * (len(r["labels"]) > 1)),
                   "labels")
    valid = [r for r in results if "measures" in r]
    if valid:
        q1 = sorted(r["measures"]["q1_min"] for r in valid)
        mis = sorted(r["measures"]["misclassification"] for r in valid)
        lines.append("")
        lines.append("Over the %d meshes of exit 0: median min dihedral %.2f deg, %d with a tet "
                     "below 6 deg; median misclassification %.2f %%, worst %.2f %%." % (
                         len(valid), q1[len(q1) // 2],
                         sum(1 for r in valid if r["measures"]["below6"] > 0),
                         100 * mis[len(mis) // 2], 100 * mis[-1]))
        stray = sorted(r["measures"]["vertex_stray"] for r in valid)
        lines.append("Vertex stray (a vertex's distance from the foreground voxel centre nearest its "
                     "voxel, voxels): median %.2f, worst %.2f; %d meshes above 2.5." % (
                         stray[len(stray) // 2], stray[-1], sum(1 for x in stray if x > 2.5)))
    messages = {}
    for r in results:
        if r["class"] in ("refused", "failed", "crash", "hang"):
            key = (r["class"], re.sub(r"\d+", "#", r.get("message", ""))[:150])
            messages[key] = messages.get(key, 0) + 1
    if messages:
        lines.append("")
        lines.append("Messages (digits as #):")
        for (c, m), k in sorted(messages.items(), key=lambda kv: -kv[1]):
            lines.append("- %s x%d: %s" % (c, k, m))
    worst = [r for r in results if r["class"] in FAILING]
    if worst:
        lines.append("")
        lines.append("Failing runs (seed/index, dims, spacing, N, labels, features: class, message):")
        for r in worst[:60]:
            lines.append("- %d/%d %s %s N=%d %s %s: %s %s" % (
                r["seed"], r["index"], "x".join(map(str, r["dims"])),
                "x".join("%.2g" % s for s in r["spacing"]), r["N"], r["labels"],
                ",".join(r["features"]), r["class"], r.get("message", "")))
        if len(worst) > 60:
            lines.append("- ... and %d more" % (len(worst) - 60))
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description="Fuzz harness of the VoxelTet CLI (issue 11)")
    ap.add_argument("--cli", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "..", "..", "build", "bin", "voxeltet"))
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--first", type=int, default=0, help="index of the first volume")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--min-size", type=int, default=16)
    ap.add_argument("--max-size", type=int, default=64)
    ap.add_argument("--timeout", type=float, default=120.0,
                    help="hang threshold (s) at 64^3 or N = 10000, scaled down below, >= 30 s")
    ap.add_argument("--jobs", type=int, default=1, help="CLI runs at once (each one thread)")
    ap.add_argument("--keep", help="copy the failing volumes (.vti + .json) here")
    ap.add_argument("--keep-refused", action="store_true")
    ap.add_argument("--replay", nargs="+", help=".json or .vti files kept by --keep")
    ap.add_argument("-n", help="with --replay: another N")
    ap.add_argument("--extra", nargs=argparse.REMAINDER, default=[],
                    help="more CLI options for every run (last on the line)")
    ap.add_argument("--results", help="write every run as one JSON line here")
    ap.add_argument("--summary", help="write the markdown summary here (also printed)")
    ap.add_argument("--assert", dest="check", action="store_true",
                    help="exit 1 on any crash, hang, invalid, failed, missing or overgrown run")
    args = ap.parse_args()
    cli = os.path.abspath(args.cli)
    if not os.access(cli, os.X_OK):
        sys.exit("voxeltet_fuzz: no CLI at %s (--cli)" % cli)
    work = tempfile.mkdtemp(prefix="voxeltet-fuzz-")
    try:
        if args.replay:
            rs = [replay(args, cli, p, work) for p in args.replay]
            return 1 if args.check and any(r["class"] in FAILING for r in rs) else 0
        start = time.time()
        indices = range(args.first, args.first + args.count)
        with ThreadPoolExecutor(max_workers=max(1, args.jobs)) as pool:
            results = list(pool.map(lambda i: run_one(args, cli, args.seed, i, work), indices))
        if args.results:
            with open(args.results, "w") as f:
                for r in results:
                    f.write(json.dumps(r, default=str) + "\n")
            os.remove(args.results + ".partial")
        header = ("Fuzz: seed %d, volumes %d..%d, %d^3..%d^3, %s, %.0f s wall, %d job(s)" % (
            args.seed, args.first, args.first + args.count - 1, args.min_size, args.max_size,
            os.path.basename(cli), time.time() - start, args.jobs))
        text = summary(results, header)
        print(text)
        if args.summary:
            with open(args.summary, "w") as f:
                f.write(text + "\n")
        bad = [r for r in results if r["class"] in FAILING]
        return 1 if args.check and bad else 0
    finally:
        shutil.rmtree(work, ignore_errors=True)


if __name__ == "__main__":
    sys.exit(main())
