"""The ParaView GUI under Xvfb with the plugin (auto-loaded through PV_PLUGIN_PATH): the chain
applied in the GUI's Python session (gui_script.py), a screenshot saved, then checked here:
the filters are in the pipeline, they produced their output (tets once the tetrahedralizer
exists), and the PNG is a real picture (size, several colours)."""
import json
import os
import shutil
import signal
import subprocess
import sys

from voxeltet_testing import check, finish, make_volume, plugin_path, work_dir

folder = work_dir("gui")
volume = make_volume("two-materials", 32, os.path.join(folder, "two-materials-32.vti"))
clusters = 600
env = dict(os.environ)
env.update({
    "PV_PLUGIN_PATH": os.path.dirname(plugin_path()),
    "VOXELTET_GUI_OUT": folder,
    "VOXELTET_GUI_VOLUME": volume,
    "VOXELTET_GUI_CLUSTERS": str(clusters),
    "VOXELTET_TEST_DIR": os.path.dirname(os.path.abspath(__file__)),
})
xvfb = shutil.which("xvfb-run")
check(xvfb is not None, "xvfb-run is installed")
command = [xvfb, "-a", "-s", "-screen 0 1400x900x24", "paraview", "--dr",
           "--script=" + os.path.join(env["VOXELTET_TEST_DIR"], "gui_script.py")]
gui = subprocess.Popen(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       text=True, start_new_session=True)
try:
    log, _ = gui.communicate(timeout=240)
except subprocess.TimeoutExpired:
    os.killpg(gui.pid, signal.SIGKILL)  # xvfb-run, Xvfb and paraview: the whole session
    log, _ = gui.communicate()
    check(False, "the GUI finished within 240 s\n" + log)

result_path = os.path.join(folder, "result.json")
check(os.path.isfile(result_path), "the GUI script ran and wrote its result\n" + log)
result = json.load(open(result_path))
check(result["ok"], "the chain ran in the GUI\n%s" % result.get("error", ""))
print("GUI pipeline:", result["pipeline"], "| stages:", result["made"])
for stage, name in zip(result["made"], result["registered"]):
    check(name in result["pipeline"], "%s appears in the pipeline browser as %s" % (stage, name))
check(result["sites"] == clusters, "the clustering made %d sites" % result["sites"])
if result["last"] != "DiscreteCVDClustering":
    check(result["cells"] > 0, "the mesh has %d tets" % result["cells"])

from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402

png = os.path.join(folder, "screenshot.png")
check(os.path.isfile(png), "the screenshot %s exists" % png)
reader = vtkPNGReader()
reader.SetFileName(png)
reader.Update()
image = reader.GetOutput()
check(image.GetDimensions()[:2] == (800, 600), "the screenshot is 800x600")
scalars = image.GetPointData().GetScalars()
step = 7  # a sample of the pixels is enough to tell a picture from a blank window
colours = {scalars.GetTuple(i)[:3] for i in range(0, scalars.GetNumberOfTuples(), step)}
check(len(colours) >= 20, "the screenshot has %d colours (a blank window has 1-2)" % len(colours))
keep = os.environ.get("VOXELTET_SCREENSHOT")
if keep:
    shutil.copyfile(png, keep)
    print("screenshot kept as", keep)
finish(folder)
