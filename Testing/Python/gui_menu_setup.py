"""--script of test_gui_menu.py: opens the volume in the GUI and makes it the active source,
so that the Filters menu can be used on it by the recorded events."""
import os

from paraview import simple

reader = simple.XMLImageDataReader(FileName=[os.environ["VOXELTET_GUI_VOLUME"]])
simple.Show(reader)
simple.SetActiveSource(reader)
simple.Render()
