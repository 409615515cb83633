"""The wrapped module imports and runs in plain Python (pvpython or /usr/bin/python3.11):
`from voxeltet import vtkDiscreteCVDClustering`, every stage class of the module instantiates,
and the clustering runs on an image built here."""
import sys

from voxeltet_testing import check, stage_classes, finish

from voxeltet import vtkDiscreteCVDClustering  # noqa: E402  (the import under test)
from vtkmodules.vtkCommonCore import vtkIntArray
from vtkmodules.vtkCommonDataModel import vtkImageData

print("python:", sys.executable, sys.version.split()[0])
for name in stage_classes():
    import voxeltet
    obj = getattr(voxeltet, name)()
    check(obj.GetClassName() == name, "%s() is a %s" % (name, obj.GetClassName()))

# A 12^3 image with a 6^3 cube of label 1 (216 domain voxels).
image = vtkImageData()
image.SetDimensions(12, 12, 12)
image.SetSpacing(0.5, 0.5, 1.0)
labels = vtkIntArray()
labels.SetName("Labels")
labels.SetNumberOfValues(12 ** 3)
for k in range(12):
    for j in range(12):
        for i in range(12):
            inside = 3 <= i < 9 and 3 <= j < 9 and 3 <= k < 9
            labels.SetValue((k * 12 + j) * 12 + i, 1 if inside else 0)
image.GetPointData().SetScalars(labels)

clustering = vtkDiscreteCVDClustering()
check(clustering.GetNumberOfClusters() >= 1, "default NumberOfClusters %d >= 1"
      % clustering.GetNumberOfClusters())
clustering.SetInputData(image)
clustering.SetNumberOfClusters(10)
clustering.Update()
ids = clustering.GetOutput(0).GetPointData().GetArray("ClusterId")
check(ids is not None, "the output has ClusterId")
values = [int(ids.GetValue(p)) for p in range(ids.GetNumberOfTuples())]
inside = [v for v, l in zip(values, (labels.GetValue(p) for p in range(12 ** 3))) if l == 1]
check(all(v == -1 for v, l in zip(values, (labels.GetValue(p) for p in range(12 ** 3))) if l == 0),
      "background voxels have ClusterId -1")
check(sorted(set(inside)) == list(range(10)), "the 216 domain voxels form exactly 10 clusters")
sites = clustering.GetOutputDataObject(1)
check(sites.GetNumberOfPoints() == 10, "10 sites on output port 1")
finish()
