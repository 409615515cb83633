// Uses the installed VoxelTet module as another application would: a labeled image through
// vtkDiscreteCVDClustering (and the tetrahedralizer when the installed module has it).
// Prints VOXELTET-OK when the outputs are right, exits 1 otherwise.
#include <vtkDiscreteCVDClustering.h>
#if __has_include(<vtkCVDDualTetrahedralizer.h>)
#include <vtkCVDDualTetrahedralizer.h>
#include <vtkUnstructuredGrid.h>
#define CONSUMER_HAS_DUAL 1
#endif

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
#ifdef CONSUMER_HAS_DUAL
  vtkNew<vtkCVDDualTetrahedralizer> dual;
  dual->SetInputConnection(clustering->GetOutputPort(0));
  dual->Update();
  if (dual->GetOutput()->GetNumberOfCells() == 0)
  {
    return Fail("the tetrahedralizer made no tets");
  }
  std::cout << "mesh: " << dual->GetOutput()->GetNumberOfCells() << " tets\n";
#endif
  std::cout << "VOXELTET-OK\n";
  return 0;
}
