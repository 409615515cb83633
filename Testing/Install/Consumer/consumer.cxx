// Uses the installed VoxelTet module as another application would: a labeled image through
// vtkDiscreteCVDClustering, then through the whole chain (when the installed module has it).
// Prints VOXELTET-OK when the outputs are right, exits 1 otherwise.
#include <vtkDiscreteCVDClustering.h>
#if __has_include(<vtkCVDDualTetrahedralizer.h>) && __has_include(<vtkTetFlipOptimizer.h>) &&   \
  __has_include(<vtkVoxelMedialAxisDensity.h>)
#include <vtkCVDDualTetrahedralizer.h>
#include <vtkTetFlipOptimizer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkVoxelMedialAxisDensity.h>
#define CONSUMER_HAS_CHAIN 1
#endif

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>

#include <iostream>
#include <set>

namespace
{
int Fail(const char* what)
{
  std::cerr << "VOXELTET-FAIL: " << what << "\n";
  return 1;
}
} // namespace

int main()
{
  // A 12^3 image: a 6^3 cube of label 1 (216 voxels) in background 0.
  const int n = 12;
  vtkNew<vtkImageData> image;
  image->SetDimensions(n, n, n);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Labels");
  labels->SetNumberOfValues(n * n * n);
  for (int k = 0; k < n; ++k)
  {
    for (int j = 0; j < n; ++j)
    {
      for (int i = 0; i < n; ++i)
      {
        const bool inside = i >= 3 && i < 9 && j >= 3 && j < 9 && k >= 3 && k < 9;
        labels->SetValue((k * n + j) * n + i, inside ? 1 : 0);
      }
    }
  }
  image->GetPointData()->SetScalars(labels);

  vtkNew<vtkDiscreteCVDClustering> clustering;
  clustering->SetInputData(image);
  clustering->SetNumberOfClusters(20);
  clustering->Update();
  vtkDataArray* ids = clustering->GetOutput()->GetPointData()->GetArray("ClusterId");
  if (!ids)
  {
    return Fail("no ClusterId array");
  }
  std::set<int> clusters;
  for (vtkIdType p = 0; p < ids->GetNumberOfTuples(); ++p)
  {
    if (ids->GetTuple1(p) >= 0)
    {
      clusters.insert(static_cast<int>(ids->GetTuple1(p)));
    }
  }
  if (clusters.size() != 20)
  {
    return Fail("not 20 clusters");
  }
  std::cout << "clustering: " << clusters.size() << " clusters\n";
#ifdef CONSUMER_HAS_CHAIN
  // The whole chain, as the user guide's C++ snippet shows it.
  vtkNew<vtkVoxelMedialAxisDensity> density;
  density->SetInputData(image);
  vtkNew<vtkDiscreteCVDClustering> meshClustering;
  meshClustering->SetInputConnection(density->GetOutputPort());
  meshClustering->SetNumberOfClusters(40);
  vtkNew<vtkCVDDualTetrahedralizer> dual;
  dual->SetInputConnection(meshClustering->GetOutputPort(0));
  vtkNew<vtkTetFlipOptimizer> optimizer;
  optimizer->SetInputConnection(dual->GetOutputPort());
  optimizer->SetImageConnection(meshClustering->GetOutputPort(0));
  optimizer->Update();
  vtkUnstructuredGrid* mesh = optimizer->GetOutput();
  if (mesh->GetNumberOfCells() == 0 || mesh->GetNumberOfPoints() != 40 ||
      !mesh->GetCellData()->GetArray("MaterialId"))
  {
    return Fail("the chain did not make a 40-vertex mesh with MaterialId");
  }
  std::cout << "mesh: " << mesh->GetNumberOfPoints() << " vertices, " << mesh->GetNumberOfCells()
            << " tets\n";
#endif
  std::cout << "VOXELTET-OK\n";
  return 0;
}
