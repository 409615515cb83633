"""Runs inside the ParaView GUI (paraview --script=gui_script.py, started by test_gui.py): the
chain applied in the GUI session, shown in the render view, a screenshot saved; then a .nii.gz
opened with File > Open's reader lookup (OpenDataFile) and meshed with VoxelTet Mesher. The GUI does not
exit by itself and its print output is lost, so the results go to a JSON file and the script
ends the process with os._exit."""
import json
import os
import sys
import traceback

out = os.environ["VOXELTET_GUI_OUT"]
result = {"ok": False}
try:
    sys.path.insert(0, os.environ["VOXELTET_TEST_DIR"])
    from paraview import simple
    from voxeltet_chain import function_name, proxies_in, run_chain

    # PV_PLUGIN_PATH made the GUI load the plugin at startup: its functions are in simple.
    ns = dict(vars(simple))
    result["stages"] = proxies_in(ns)
    clusters = int(os.environ["VOXELTET_GUI_CLUSTERS"])
    last, clustering, made = run_chain(ns, simple, os.environ["VOXELTET_GUI_VOLUME"], clusters)
    view = simple.GetActiveViewOrCreate("RenderView")
    if last is clustering:
        display = simple.Show(last, view)
        display.SetRepresentationType("Slice")  # a slice through the clusters
        simple.ColorBy(display, ("POINTS", "ClusterId"))
    else:
        # Half of the mesh, whole tets (crinkle clip), so that both materials show.
        clip = simple.Clip(Input=last)
        clip.ClipType = "Plane"
        clip.ClipType.Normal = [0.0, 1.0, 0.0]
        clip.Crinkleclip = 1
        clip.Invert = 0  # keep y > 0: the camera (at y < 0) looks at the cut
        display = simple.Show(clip, view)
        simple.Hide3DWidgets(proxy=clip.ClipType)
        display.SetRepresentationType("Surface With Edges")
        simple.ColorBy(display, ("CELLS", "MaterialId"))
    display.RescaleTransferFunctionToDataRange(True, False)
    view.CameraPosition = [250, -450, 200]
    view.CameraViewUp = [0, 0, 1]
    view.ResetCamera()
    simple.Render(view)
    simple.SaveScreenshot(os.path.join(out, "screenshot.png"), view, ImageResolution=[800, 600])
    # What the Pipeline Browser lists: the registered sources.
    sources = simple.GetSources()
    result["pipeline"] = sorted(name for name, _ in sources.keys())
    result["made"] = [p.GetXMLName() for p in made]
    # The name under which each filter of the chain is registered (shown in the browser).
    result["registered"] = [next((n for (n, _), q in sources.items() if q == p), None)
                            for p in made]
    info = last.GetDataInformation()
    result["cells"] = info.GetNumberOfCells()
    result["points"] = info.GetNumberOfPoints()
    result["last"] = last.GetXMLName()
    result["sites"] = clustering.GetDataInformation(1).GetNumberOfPoints()
    # File > Open of a .nii.gz (issue 15): the plugin's reader, then VoxelTet Mesher.
    nifti = os.environ.get("VOXELTET_GUI_NIFTI")
    if nifti:
        image = simple.OpenDataFile(nifti)
        result["nifti_reader"] = image.GetXMLName() if image else None
        mesher = ns[function_name("VoxelTetMesher")](Input=image)
        mesher.NumberOfVertices = int(os.environ["VOXELTET_GUI_NIFTI_VERTICES"])
        simple.Show(mesher, view)
        simple.Render(view)
        mesh_info = mesher.GetDataInformation()
        result["nifti_cells"] = mesh_info.GetNumberOfCells()
        result["nifti_bounds"] = list(mesh_info.GetBounds())
        result["nifti_image_bounds"] = list(image.GetDataInformation().GetBounds())
    result["ok"] = True
except BaseException:
    result["error"] = traceback.format_exc()
finally:
    with open(os.path.join(out, "result.json"), "w") as f:
        json.dump(result, f, indent=1)
    os._exit(0)
