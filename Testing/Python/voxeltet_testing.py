"""Helpers shared by the VoxelTet Python tests (pvpython and /usr/bin/python3.11).

The tests pass by printing VOXELTET-OK (see voxeltet_python_test in CMakeLists.txt); check()
prints VOXELTET-FAIL and exits non-zero, so a failed check can never look like a pass.
"""
import glob
import os
import shutil
import socket
import subprocess
import sys
import tempfile

# The four filters, in chain order, with their proxy (XML) names.
STAGES = [
    ("vtkVoxelMedialAxisDensity", "VoxelMedialAxisDensity"),
    ("vtkDiscreteCVDClustering", "DiscreteCVDClustering"),
    ("vtkCVDDualTetrahedralizer", "CVDDualTetrahedralizer"),
    ("vtkTetFlipOptimizer", "TetFlipOptimizer"),
]


def check(condition, message, detail=""):
    """Fails the test (VOXELTET-FAIL + exit 1, with detail) unless condition holds."""
    if not condition:
        print("VOXELTET-FAIL: " + message + ("\n" + detail if detail else ""), flush=True)
        sys.exit(1)
    print("ok: " + message, flush=True)


def finish(folder=None):
    """Prints the pass marker and removes the test's folder (kept when the test fails)."""
    if folder:
        shutil.rmtree(folder, ignore_errors=True)
    print("VOXELTET-OK", flush=True)


def plugin_namespace():
    """A namespace for LoadPlugin(..., ns=...): it must not be empty, or LoadPlugin skips it."""
    return {"__name__": "voxeltet_plugin"}


def bin_dir():
    path = os.environ.get("VOXELTET_BIN_DIR", "")
    check(os.path.isdir(path), "VOXELTET_BIN_DIR is a folder (%s)" % path)
    return path


_tools = {}


def tool(name):
    if name not in _tools:
        path = os.path.join(bin_dir(), name)
        check(os.access(path, os.X_OK), "%s is built" % path)
        _tools[name] = path
    return _tools[name]


def plugin_path():
    """The built plugin: <build>/lib/paraview-5.11/plugins/VoxelTetPlugin/VoxelTetPlugin.so."""
    path = os.environ.get("VOXELTET_PLUGIN", "")
    if not path:
        pattern = os.path.join(bin_dir(), "..", "lib", "paraview-*", "plugins",
                               "VoxelTetPlugin", "VoxelTetPlugin.so")
        found = sorted(glob.glob(pattern))
        path = found[0] if found else ""
    check(os.path.isfile(path), "the plugin exists (%s)" % path)
    return os.path.abspath(path)


def work_dir(name):
    """A fresh folder per test run, so that parallel ctest runs never share files."""
    return tempfile.mkdtemp(prefix="voxeltet-%s-" % name)


def make_volume(name, n, path):
    """Writes a synthetic volume (Core/Common/SyntheticVolumes) as .vti with voxeltet-volumes."""
    result = subprocess.run([tool("voxeltet-volumes"), name, str(n), path],
                            capture_output=True, text=True, timeout=60)
    check(result.returncode == 0 and os.path.isfile(path),
          "voxeltet-volumes %s %d wrote %s %s" % (name, n, path, result.stderr))
    return path


def run_cli(args, timeout=300):
    """Runs voxeltet; returns (exit code, stdout, stderr)."""
    result = subprocess.run([tool("voxeltet")] + [str(a) for a in args],
                            capture_output=True, text=True, timeout=timeout)
    return result.returncode, result.stdout, result.stderr


def stage_classes():
    """The four stage classes; fails the test unless the wrapped module has every one."""
    import voxeltet
    missing = [c for c, _ in STAGES if not hasattr(voxeltet, c)]
    check(not missing, "the voxeltet module has all four stage classes", "missing: %s" % missing)
    return [c for c, _ in STAGES]


def check_mesh_with_cli(vtu_path):
    """Runs the project's one validity checker (voxeltet::CheckTetMesh, through the CLI's mesh
    input mode without optimisation) on a .vtu; returns its stdout."""
    out_path = vtu_path + ".checked.vtu"
    code, out, err = run_cli([vtu_path, "--stage", "dual", "-q", "-o", out_path])
    check(code == 0 and "validity: valid" in out,
          "CheckTetMesh says the mesh %s is valid (exit %d)" % (vtu_path, code), out + err)
    return out


def free_port():
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def cell_array_range(dataset, name):
    array = dataset.GetCellData().GetArray(name)
    return array.GetRange(0) if array else None


def count_tets(grid):
    """Number of VTK_TETRA (10) cells, and whether every cell is one."""
    n = grid.GetNumberOfCells()
    tets = sum(1 for i in range(n) if grid.GetCellType(i) == 10)
    return tets, tets == n


def check_screenshot(png, size=(800, 600)):
    """A real picture: the expected size and many colours (a blank window has one or two)."""
    from vtkmodules.vtkIOImage import vtkPNGReader
    check(os.path.isfile(png), "the screenshot %s exists" % png)
    reader = vtkPNGReader()
    reader.SetFileName(png)
    reader.Update()
    image = reader.GetOutput()
    check(image.GetDimensions()[:2] == size, "the screenshot is %dx%d" % size)
    scalars = image.GetPointData().GetScalars()
    step = 7  # a sample of the pixels is enough to tell a picture from a blank window
    colours = {scalars.GetTuple(i)[:3] for i in range(0, scalars.GetNumberOfTuples(), step)}
    check(len(colours) >= 20, "the screenshot has %d colours" % len(colours))


def run_gui(arguments, env, timeout=240):
    """paraview under xvfb-run in its own session (killed whole on timeout); returns the log."""
    import signal
    xvfb = shutil.which("xvfb-run")
    check(xvfb is not None, "xvfb-run is installed")
    command = [xvfb, "-a", "-s", "-screen 0 1400x900x24", "paraview", "--dr"] + arguments
    gui = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                           text=True, start_new_session=True)
    try:
        log, _ = gui.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        os.killpg(gui.pid, signal.SIGKILL)  # xvfb-run, Xvfb and paraview
        log, _ = gui.communicate()
        check(False, "the GUI finished within %d s" % timeout, log)
    return gui.returncode, log
