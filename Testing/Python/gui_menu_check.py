"""Run by test_gui_menu.py's last event, in the GUI's Python console, after the menu click and
Apply: records what the GUI made and saves a screenshot. A missing result file is a failure."""
import json
import os

from paraview import simple

out = os.environ["VOXELTET_GUI_OUT"]
source = simple.GetActiveSource()
info = source.GetDataInformation()
result = {"xml": source.GetXMLName(), "cells": info.GetNumberOfCells(),
          "points": info.GetNumberOfPoints(),
          "pipeline": sorted(name for name, _ in simple.GetSources().keys()),
          "arrays": source.CellData.keys()}
view = simple.GetActiveView()
display = simple.GetDisplayProperties(source, view)
display.SetRepresentationType("Surface With Edges")
simple.ColorBy(display, ("CELLS", "MaterialId"))
view.ResetCamera()
simple.SaveScreenshot(os.path.join(out, "menu-screenshot.png"), view, ImageResolution=[800, 600])
with open(os.path.join(out, "menu-result.json"), "w") as f:
    json.dump(result, f)
