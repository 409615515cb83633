"""The ParaView GUI under Xvfb with the plugin (auto-loaded through PV_PLUGIN_PATH): the chain
applied in the GUI's Python session (gui_script.py), a screenshot saved, then checked here:
the filters are in the pipeline, they produced their output (tets once the tetrahedralizer
exists), and the PNG is a real picture (size, several colours)."""
import json
import os
import shutil

from voxeltet_testing import (check, check_screenshot, finish, make_volume, plugin_path,
                              run_gui, work_dir)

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
code, log = run_gui(["--script=" + os.path.join(env["VOXELTET_TEST_DIR"], "gui_script.py")], env)
result_path = os.path.join(folder, "result.json")
check(os.path.isfile(result_path), "the GUI script ran and wrote its result", log)
result = json.load(open(result_path))
check(result["ok"], "the chain ran in the GUI\n%s" % result.get("error", ""))
print("GUI pipeline:", result["pipeline"], "| stages:", result["made"])
for stage, name in zip(result["made"], result["registered"]):
    check(name in result["pipeline"], "%s appears in the pipeline browser as %s" % (stage, name))
check(result["sites"] == clusters, "the clustering made %d sites" % result["sites"])
if result["last"] != "DiscreteCVDClustering":
    check(result["cells"] > 0, "the mesh has %d tets" % result["cells"])

png = os.path.join(folder, "screenshot.png")
check_screenshot(png)
keep = os.environ.get("VOXELTET_SCREENSHOT")
if keep:
    shutil.copyfile(png, keep)
    print("screenshot kept as", keep)
finish(folder)
