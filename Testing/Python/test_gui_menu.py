"""The ParaView GUI driven like a user: Qt test events (recorded-event playback) open
Filters > VoxelTet > VoxelTet Mesher on the volume loaded at startup and press Apply; the last
event runs gui_menu_check.py in the GUI's Python console, which records the result and saves a
screenshot. Checked here: playback succeeded, the mesher is in the pipeline browser, it made
tets with MaterialId, and the screenshot is a picture. A missing menu entry fails the
playback (exit code 1)."""
import json
import os

from voxeltet_testing import (check, check_screenshot, finish, make_volume, plugin_path,
                              run_gui, work_dir)

folder = work_dir("gui-menu")
here = os.path.dirname(os.path.abspath(__file__))
volume = make_volume("two-materials", 24, os.path.join(folder, "two-materials-24.vti"))
events = os.path.join(folder, "events.xml")
with open(events, "w") as f:
    f.write("""<?xml version="1.0" ?>
<pqevents>
  <pqevent object="pqClientMainWindow/menubar" command="activate" arguments="menuFilters" />
  <pqevent object="pqClientMainWindow/menubar/menuFilters/VoxelTet" command="activate"
           arguments="VoxelTetMesher" />
  <pqevent object="pqClientMainWindow/propertiesDock/propertiesPanel/Accept" command="activate"
           arguments="" />
  <pqevent object="pqClientMainWindow/pythonShellDock/pythonShell/consoleWidget"
           command="executeCommand" arguments="exec(open(r'%s').read())" />
</pqevents>
""" % os.path.join(here, "gui_menu_check.py"))
env = dict(os.environ)
env.update({"PV_PLUGIN_PATH": os.path.dirname(plugin_path()), "VOXELTET_GUI_OUT": folder,
            "VOXELTET_GUI_VOLUME": volume})
code, log = run_gui(["--script=" + os.path.join(here, "gui_menu_setup.py"),
                     "--test-script=" + events, "--exit"], env)
check(code == 0 and "Success =  true" in log, "the recorded events played (exit %d)" % code, log)
result_path = os.path.join(folder, "menu-result.json")
check(os.path.isfile(result_path), "the check ran in the GUI's Python console", log)
result = json.load(open(result_path))
print("GUI:", result)
check(result["xml"] == "VoxelTetMesher", "the active source is the mesher")
check(any(n.startswith("VoxelTetMesher") for n in result["pipeline"]),
      "the mesher is in the pipeline browser (%s)" % result["pipeline"])
check(result["cells"] > 0 and "MaterialId" in result["arrays"],
      "it made %d tets with MaterialId" % result["cells"])
check_screenshot(os.path.join(folder, "menu-screenshot.png"))
finish(folder)
