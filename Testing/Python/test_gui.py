"""The ParaView GUI under Xvfb with the plugin (auto-loaded through PV_PLUGIN_PATH): the chain
applied in the GUI's Python session (gui_script.py), a screenshot saved, then checked here:
the filters are in the pipeline, they produced their output (tets once the tetrahedralizer
exists), and the PNG is a real picture (size, several colours). Then a .nii.gz with a rotated,
offset sform is opened in the GUI: the plugin's NIfTI reader must be the one ParaView picks,
the image must lie where the sform puts it, and VoxelTet Mesher must mesh it there."""
import json
import os
import shutil

import numpy as np

from voxeltet_geometry import box_labels, rotation, write_nifti

from voxeltet_testing import (check, check_screenshot, finish, make_volume, plugin_path,
                              run_gui, work_dir)

folder = work_dir("gui")
volume = make_volume("two-materials", 32, os.path.join(folder, "two-materials-32.vti"))
clusters = 600
# The NIfTI: a 16 x 14 x 12 box in a 24 x 22 x 20 image, sform = rotation, anisotropic spacing,
# offset; the expected bounds of the mesh are those of the box's corners mapped by the sform.
nifti = os.path.join(folder, "box.nii.gz")
lo, hi = np.array([4, 4, 4]), np.array([19, 17, 15])
spacing = np.array([1.0, 1.5, 2.0])
sform = np.hstack([rotation(0.0, 0.0, 30.0) * spacing, [[-20.0], [35.0], [10.0]]])
write_nifti(nifti, box_labels((24, 22, 20), lo, hi), spacing, sform=sform)
corners = np.array([[x, y, z, 1.0] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                    for z in (lo[2], hi[2])])  # the boundary voxels' centres
world = corners @ sform.T
expected_bounds = np.ravel(list(zip(world.min(axis=0), world.max(axis=0))))
env = dict(os.environ)
env.update({
    "PV_PLUGIN_PATH": os.path.dirname(plugin_path()),
    "VOXELTET_GUI_OUT": folder,
    "VOXELTET_GUI_VOLUME": volume,
    "VOXELTET_GUI_CLUSTERS": str(clusters),
    "VOXELTET_GUI_NIFTI": nifti,
    "VOXELTET_GUI_NIFTI_VERTICES": "300",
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

check(result["nifti_reader"] == "NIfTILabelReader",
      "File > Open picks the plugin's NIfTI reader for .nii.gz (%s)" % result["nifti_reader"])
image_bounds = np.array(result["nifti_image_bounds"])
lattice = np.array([[x, y, z, 1.0] for x in (0, 23) for y in (0, 21) for z in (0, 19)]) @ sform.T
lattice_bounds = np.ravel(list(zip(lattice.min(axis=0), lattice.max(axis=0))))
check(np.abs(image_bounds - lattice_bounds).max() < 1e-3,
      "the image lies where its sform puts it: bounds %s" % np.round(image_bounds, 3),
      "expected %s" % np.round(lattice_bounds, 3))
check(result["nifti_cells"] > 0, "VoxelTet Mesher meshed the NIfTI: %d tets" % result["nifti_cells"])
bounds = np.array(result["nifti_bounds"])
check(np.abs(bounds - expected_bounds).max() <= 1.0 * spacing.max(),
      "the mesh bounds %s are those of the box in the sform's world %s"
      % (np.round(bounds, 2), np.round(expected_bounds, 2)))

png = os.path.join(folder, "screenshot.png")
check_screenshot(png)
keep = os.environ.get("VOXELTET_SCREENSHOT")
if keep:
    shutil.copyfile(png, keep)
    print("screenshot kept as", keep)
finish(folder)
