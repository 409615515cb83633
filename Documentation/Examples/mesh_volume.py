"""Meshes a labeled volume with the four VoxelTet filters, every parameter spelled out.

    pvpython mesh_volume.py INPUT.vti OUTPUT.vtu [VERTICES]

(or /usr/bin/python3.11; PYTHONPATH must hold the voxeltet package, see the user guide).
The values below are those of a typical run; see the user guide's parameter reference or
`voxeltet --help` for the meaning and the default of each.
"""
import sys

from voxeltet import (vtkCVDDualTetrahedralizer, vtkDiscreteCVDClustering,
                      vtkTetFlipOptimizer, vtkVoxelMedialAxisDensity)
from vtkmodules.vtkCommonDataModel import vtkDataObject
from vtkmodules.vtkIOXML import vtkXMLImageDataReader, vtkXMLUnstructuredGridWriter

source, target = sys.argv[1], sys.argv[2]
vertices = int(sys.argv[3]) if len(sys.argv) > 3 else 2000

reader = vtkXMLImageDataReader()
reader.SetFileName(source)
reader.Update()
labels = reader.GetOutput().GetPointData().GetScalars().GetName()
POINTS = vtkDataObject.FIELD_ASSOCIATION_POINTS

# 1. Density from the medial axis: small where the objects are thin.
density = vtkVoxelMedialAxisDensity()
density.SetInputConnection(reader.GetOutputPort())
density.SetInputArrayToProcess(0, 0, 0, POINTS, labels)
density.SetBackgroundLabel(0)
density.SetUseIsoValue(False)        # True (with SetIsoValue) for a grey-value image
density.SetIsoValue(0.5)
density.SetGradation(0.5)            # K: how fast the size may grow away from the boundary
density.SetMinimumSize(0.0)          # 0: the voxel size
density.SetMaximumSize(0.0)          # 0: no upper clamp
density.SetUniform(False)
density.SetMedialAxisPruning(80.0)   # degrees
density.SetNumberOfVertices(vertices)
density.SetUserDensityArrayName("")  # a painted density that multiplies in, if any
density.SetNumberOfThreads(0)        # 0: all cores
density.SetCropToDomain(True)        # work on the domain's bounding box only
density.SetOutputFeatureArrays(False)  # True: also Distance, MedialAxis, LocalFeatureSize, Size

# 2. Discrete CVD clustering: one cluster per mesh vertex, sites on the label boundaries.
clustering = vtkDiscreteCVDClustering()
clustering.SetInputConnection(density.GetOutputPort())
clustering.SetInputArrayToProcess(0, 0, 0, POINTS, labels)
clustering.SetNumberOfClusters(vertices)
clustering.SetMaximumNumberOfPasses(200)
clustering.SetEnergyTolerance(3e-4)
clustering.SetSiteTolerance(0.02)
clustering.SetJunctionClusterFraction(0.8)
clustering.SetSeed(0)
clustering.SetConstrainBoundarySites(True)
clustering.SetKeepAllComponents(False)  # True: every component gets a site, however small
clustering.SetBackgroundLabel(0)
clustering.SetUseIsoValue(False)
clustering.SetIsoValue(0.5)
clustering.SetDensityArrayName("")   # empty: the "Density" array of step 1
clustering.SetNumberOfThreads(0)
clustering.SetCropToDomain(True)

# 3. The dual tetrahedralisation of the clustering.
dual = vtkCVDDualTetrahedralizer()
dual.SetInputConnection(clustering.GetOutputPort(0))
dual.SetMaximumRepairVisits(16)
dual.SetBoundarySliverAngle(10.0)    # degrees: flat boundary tets below it are dropped
dual.SetComputeDualAgreement(True)
dual.SetNumberOfThreads(0)
dual.SetCropToDomain(True)

# 4. Flips, boundary enhancement (with the labeled image on port 1) and smoothing.
optimizer = vtkTetFlipOptimizer()
optimizer.SetInputConnection(dual.GetOutputPort())
optimizer.SetImageConnection(clustering.GetOutputPort(0))
optimizer.SetInputArrayToProcess(0, 1, 0, POINTS, labels)
optimizer.SetQualityMeasure(vtkTetFlipOptimizer.MIN_DIHEDRAL)
optimizer.SetTargetQuality(40.0)     # degrees for MIN_DIHEDRAL
optimizer.SetMaximumNumberOfIterations(600000)
optimizer.SetWorkPerTet(100.0)       # queue pops of the whole run per input tet
optimizer.SetInteriorFlips(True)
optimizer.SetBoundaryFlips(True)
optimizer.SetCoplanarityTolerance(0.0)
optimizer.SetMaximumRingSize(7)
optimizer.SetRemoveBoundarySlivers(True)
optimizer.SetBoundarySliverAngle(20.0)  # degrees; not the dual's BoundarySliverAngle
optimizer.SetRelabelInterfaceSlivers(True)  # none with CoplanarityTolerance 0 (exact volumes)
optimizer.SetSmoothing(True)
optimizer.SetSmoothBoundaryVertices(True)
optimizer.SetSmoothCurveVertices(True)
optimizer.SetMaximumNormalDeviation(30.0)  # degrees; 180: no bound
optimizer.SetNumberOfSmoothingPasses(4)
optimizer.SetBoundaryEnhancement(True)
optimizer.SetFitSurface(True)
optimizer.SetBalanceVolumes(True)    # every label the volume of its voxels, after the fit
optimizer.SetSurfaceSmoothingScale(1.0)
optimizer.SetUseIsoValue(False)      # as the clustering's: the grey image's iso-surface target
optimizer.SetIsoValue(0.5)
optimizer.SetBackgroundLabel(0)
optimizer.SetLabelArrayName("")      # empty: the array set with SetInputArrayToProcess above
optimizer.SetNumberOfThreads(0)

writer = vtkXMLUnstructuredGridWriter()
writer.SetInputConnection(optimizer.GetOutputPort())
writer.SetFileName(target)
if writer.Write() != 1:
    sys.exit("cannot write " + target)

mesh = optimizer.GetOutput()
fd = mesh.GetFieldData()
names = fd.GetAbstractArray("QualityStatisticNames")
after = fd.GetArray("QualityAfter")
print("%d vertices, %d tets written to %s" % (mesh.GetNumberOfPoints(), mesh.GetNumberOfCells(),
                                              target))
if names is not None and after is not None:
    for i in range(names.GetNumberOfValues()):
        print("  %-28s %g" % (names.GetValue(i), after.GetTuple1(i)))
