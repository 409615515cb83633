"""voxeltet's help, exit codes and messages: --help lists every filter parameter with the
filter's own default; bad command lines exit 2, unreadable inputs 3, failed meshing 1,
unwritable outputs 2; -n above the voxel count is clamped with a warning."""
import os
import re

import voxeltet
from voxeltet_testing import check, finish, stage_classes, make_volume, run_cli, \
    work_dir

folder = work_dir("cli-errors")
vti = make_volume("two-materials", 16, os.path.join(folder, "volume.vti"))
good_out = os.path.join(folder, "out.vtu")

# --help: every option bound to a filter shows that filter's current default.
code, out, err = run_cli(["--help"])
check(code == 0 and "usage: voxeltet INPUT -n VERTICES -o OUTPUT" in out, "--help exits 0")
groups = re.split(r"\n(?=\S[^\n]*:\n)", out)
checked = 0
for cls in stage_classes():
    group = next((g for g in groups if "(%s)" % cls in g.split("\n")[0]), None)
    check(group is not None, "--help has a section for %s" % cls)
    obj = getattr(voxeltet, cls)()
    for m in re.finditer(r"--([a-z0-9-]+) \S+ .*\[([^\]]*)\]", group):
        camel = "".join(w.capitalize() for w in m.group(1).split("-"))
        getter = getattr(obj, "Get" + camel, None)
        check(getter is not None, "--%s is %s::Set/Get%s" % (m.group(1), cls, camel))
        value = getter()
        shown = m.group(2)
        if isinstance(value, bool) or shown in ("on", "off"):
            ok = shown == ("on" if value else "off")
        elif isinstance(value, str) or value is None:
            ok = shown == (value or "none")
        else:
            ok = abs(float(shown) - float(value)) <= 1e-9 * max(1.0, abs(float(value)))
        check(ok, "--%s default [%s] is the filter's %r" % (m.group(1), shown, value))
        checked += 1
check(checked >= 9, "%d filter options checked against their filters" % checked)
check("-n, --number-of-clusters" in out, "-n is --number-of-clusters")


def expect(args, code, needle, what):
    got, out, err = run_cli(args)
    check(got == code and needle in (out + err),
          "%s: exit %d and '%s'" % (what, code, needle), "exit %d\n%s%s" % (got, out, err))


bad = os.path.join(folder, "bad")
for ext in ("vti", "nii", "mha", "nrrd", "vtu", "xyz"):
    with open(bad + "." + ext, "w") as f:
        f.write("this is not a volume\n")
    expect([bad + "." + ext, "-o", good_out], 3,
           "unknown input format" if ext == "xyz" else "cannot read the input", "garbage ." + ext)
os.makedirs(os.path.join(folder, "empty-dicom"))
expect([os.path.join(folder, "empty-dicom"), "-o", good_out], 3, "cannot read the input",
       "an empty DICOM folder")
expect([os.path.join(folder, "missing.vti"), "-o", good_out], 3, "no such file", "missing file")
expect([vti, "--label-array", "Nope", "-o", good_out], 3, "no array named 'Nope'",
       "missing label array")

expect([], 2, "no INPUT given", "no argument")
expect([vti], 2, "no output given", "no -o")
expect([vti, "-o", good_out, "--bogus", "1"], 2, "unknown option '--bogus'", "unknown option")
expect([vti, "-o", good_out, "-n"], 2, "needs a value", "missing value")
expect([vti, "-o", good_out, "-n", "many"], 2, "not an integer", "non-integer value")
expect([vti, "-o", good_out, "-n", "0"], 2, "out of range", "value below the range")
expect([vti, "-o", good_out, "--constrain-boundary-sites", "maybe"], 2, "expected on/off",
       "bad boolean")
expect([vti, "-o", os.path.join(folder, "out.xyz")], 2, "unknown output format", "bad output")
expect([vti, "-o", good_out, "--stage", "nowhere"], 2, "expected density", "bad stage")
expect([vti, "--stage", "clustering", "-o", os.path.join(folder, "out.vtu")], 2,
       "use .vti", "a mesh format after the clustering stage")
expect([vti, "one.vti", "-o", good_out], 2, "more than one INPUT", "two inputs")

# -n above the number of domain voxels (16^3 = 4096 voxels): clamped, with a warning.
expect([vti, "-n", "100000", "-q", "-o", good_out], 0, "clamped", "-n too large")
# An unwritable output is found before the meshing (exit 2: Testing/Python/test_cli_outputs.py
# has the other cases); an empty domain is a failure (exit 1).
expect([vti, "-n", "50", "-q", "-o", os.path.join(folder, "no", "such", "dir", "o.vtu")]
      , 2, "cannot write", "unwritable output")
expect([vti, "-n", "50", "-q", "--background-label", "7", "--use-iso-value", "on",
        "--iso-value", "1000", "-o", good_out], 1, "stage failed",
       "an empty domain")
finish(folder)
