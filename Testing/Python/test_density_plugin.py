"""The density filter through the plugin in pvpython: proxy, defaults, range domains, the five
arrays next to the labels, and an error (Gradation 0) that leaves the output empty."""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from voxeltet_testing import check, finish, plugin_namespace, plugin_path  # noqa: E402

from paraview import servermanager  # noqa: E402
from paraview.simple import Calculator, LoadPlugin, Wavelet  # noqa: E402

ns = plugin_namespace()
LoadPlugin(plugin_path(), remote=False, ns=ns)
check("VoxelTetMedialAxisDensity" in ns, "the plugin defines VoxelTetMedialAxisDensity")

wavelet = Wavelet()
wavelet.WholeExtent = [0, 23, 0, 23, 0, 23]
labels = Calculator(Input=wavelet)
labels.ResultArrayName = "Labels"
labels.ResultArrayType = "Int"
labels.Function = "(RTData > 150) * 1"

density = ns["VoxelTetMedialAxisDensity"](Input=labels)
density.Labels = ["POINTS", "Labels"]
check(abs(density.Gradation - 0.5) < 1e-12, "Gradation defaults to 0.5")
check(abs(density.MedialAxisPruning - 80.0) < 1e-12, "MedialAxisPruning defaults to 80")
check(density.NumberOfVertices == 1000, "NumberOfVertices defaults to 1000")
for name in ("Gradation", "NumberOfVertices", "MinimumSize", "MaximumSize",
             "MedialAxisPruning", "NumberOfThreads"):
    check(density.GetProperty(name).SMProperty.GetDomain("range") is not None,
          "%s has a range domain" % name)

check(density.OutputFeatureArrays == 0, "OutputFeatureArrays defaults to off")
density.NumberOfVertices = 200
density.OutputFeatureArrays = 1
density.UpdatePipeline()
info = density.GetDataInformation()
point_data = info.GetPointDataInformation()
names = {point_data.GetArrayInformation(i).GetName()
         for i in range(point_data.GetNumberOfArrays())}
for name in ("Labels", "Distance", "MedialAxis", "LocalFeatureSize", "Size", "Density"):
    check(name in names, "the output has point array %s" % name, str(sorted(names)))
check(info.GetNumberOfPoints() == 24 ** 3, "the output is the whole image")
rho = point_data.GetArrayInformation("Density").GetComponentRange(0)
check(rho[0] >= 0 and rho[1] > 0, "Density is >= 0 and positive somewhere", str(rho))

density.Gradation = 0.0
density.UpdatePipeline()
check(density.GetDataInformation().GetNumberOfPoints() == 0,
      "Gradation 0 is an error with an empty output")
finish()
