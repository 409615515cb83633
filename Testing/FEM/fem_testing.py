"""Helpers of the FEM client tests: the nested-sphere mesh they all read, the mesher's own
counts to compare with, and the user guide's FEM snippets (the tests run them as written)."""
import os
import re

from voxeltet_testing import check, run_cli

# Data/two-materials-48.vti: a ball of radius 50 mm (label 1) in a shell of outer radius 100 mm
# (label 2). Meshed with --scale 0.001, the radii are in m.
R1, R2 = 0.05, 0.1
MESH_ARGS = ["-n", "800", "--scale", "0.001"]


def make_meshes(folder, formats):
    """Runs the mesher once on the nested spheres, writing folder/mesh.<ext> for each format;
    returns the report's counts: {"tets": {label: n}, "boundary": n, "interface": n}."""
    data = os.environ.get("VOXELTET_DATA_DIR", "")
    volume = os.path.join(data, "two-materials-48.vti")
    check(os.path.isfile(volume), "the nested spheres volume %s is there" % volume)
    outputs = []
    for ext in formats:
        outputs += ["-o", os.path.join(folder, "mesh." + ext)]
    code, out, err = run_cli([volume, "-q"] + MESH_ARGS + outputs)
    check(code == 0, "voxeltet wrote %s" % ", ".join(formats), out + err)
    tets = {int(m.group(1)): int(m.group(2))
            for m in re.finditer(r"label\s+(\d+):\s+(\d+) tets", out)}
    faces = re.search(r"(\d+) boundary faces, (\d+) interface faces", out)
    check(set(tets) == {1, 2} and faces is not None, "the report has the counts", out)
    return {"tets": tets, "boundary": int(faces.group(1)), "interface": int(faces.group(2))}


def user_guide_snippet(name):
    """The ```python block after the line '<!-- fem-snippet: NAME -->' of the user guide."""
    path = os.environ.get("VOXELTET_USER_GUIDE", "")
    check(os.path.isfile(path), "the user guide is at %s" % path)
    text = open(path).read()
    match = re.search(r"<!-- fem-snippet: %s -->\s*```python\n(.*?)```" % re.escape(name), text,
                      re.S)
    check(match is not None, "the user guide has the snippet '%s'" % name)
    return match.group(1)


def run_snippet(name, namespace, folder):
    """Runs a user guide snippet in folder (its files are named mesh.*) with namespace."""
    code = user_guide_snippet(name)
    here = os.getcwd()
    os.chdir(folder)
    try:
        exec(compile(code, "UserGuide.md:" + name, "exec"), namespace)
    finally:
        os.chdir(here)
    print("ok: ran the user guide snippet '%s'" % name, flush=True)
    return namespace
