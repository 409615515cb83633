"""The installed Python package and plugin work from the install prefix alone: `voxeltet` is
imported from the prefix (PYTHONPATH is only the prefix's), and the installed plugin loads in
pvpython and runs the clustering."""
import os
import sys

prefix = os.path.realpath(sys.argv[1])
import voxeltet  # noqa: E402

where = os.path.realpath(voxeltet.__file__)
if not where.startswith(prefix + os.sep):
    print("VOXELTET-FAIL: voxeltet imported from %s, not from %s" % (where, prefix))
    sys.exit(1)
from voxeltet import vtkDiscreteCVDClustering  # noqa: E402,F401

from paraview import simple  # noqa: E402

plugin = os.path.join(prefix, "lib", "paraview-5.11", "plugins", "VoxelTetPlugin",
                      "VoxelTetPlugin.so")
ns = {"__name__": "installed"}
simple.LoadPlugin(plugin, remote=False, ns=ns)
wavelet = simple.Wavelet()  # float values: clustered with UseIsoValue
name = [k for k in ns if k.endswith("DiscreteCVDClustering")]
if not name:
    print("VOXELTET-FAIL: the installed plugin defines no DiscreteCVDClustering")
    sys.exit(1)
clustering = ns[name[0]](Input=wavelet)
clustering.SetPropertyWithName("UseIsoValue", 1)
clustering.SetPropertyWithName("IsoValue", 150.0)
clustering.SetPropertyWithName("NumberOfClusters", 50)
clustering.UpdatePipeline()
sites = clustering.GetDataInformation(1).GetNumberOfPoints()
if sites != 50:
    print("VOXELTET-FAIL: %d sites instead of 50" % sites)
    sys.exit(1)
print("installed module %s and plugin %s: 50 sites" % (where, plugin))
print("VOXELTET-OK")
