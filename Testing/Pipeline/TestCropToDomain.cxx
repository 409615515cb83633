// CropToDomain (Documentation/Algorithm.md section 0): the density, clustering and dual filters
// work on the domain's bounding box only. A small two-label object in a large anisotropic
// background is meshed with and without the crop: the density of the domain is the same to the
// bit, the clustering's image keeps the input's extent, the dual of one clustering gives the
// same mesh either way, and the whole chain gives a valid mesh of the same size.
#include "vtkCVDDualTetrahedralizer.h"
#include "vtkDiscreteCVDClustering.h"
#include "vtkVoxelMedialAxisDensity.h"

#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "TestHelpers.h"

#include <vtkDataArray.h>
#include <vtkIdList.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <vector>

using namespace voxeltet;

namespace
{
// 90 x 70 x 50 voxels of 0.8 x 0.8 x 1.3 mm; a ball of label 3 (radius 6 mm) with a box of
// label 7 through it, off centre: the domain's box is about 6 % of the image.
LabelGrid SmallObject()
{
  LabelGrid grid;
  grid.Geometry.Dims = { 90, 70, 50 };
  grid.Geometry.Spacing = { 0.8, 0.8, 1.3 };
  grid.Geometry.Origin = { -10, 5, 2 };
  std::vector<int> raw(grid.Geometry.NumberOfVoxels(), 0);
  for (int k = 0; k < 50; ++k)
    for (int j = 0; j < 70; ++j)
      for (int i = 0; i < 90; ++i)
      {
        const double x = (i - 60) * 0.8, y = (j - 22) * 0.8, z = (k - 31) * 1.3;
        int label = x * x + y * y + z * z <= 36.0 ? 3 : 0;
        if (std::abs(x - 3) <= 3 && std::abs(y) <= 1.7 && std::abs(z) <= 3)
        {
          label = 7;
        }
        raw[grid.Geometry.Index(i, j, k)] = label;
      }
  grid.SetFromLabels(raw.data(), 0);
  return grid;
}

struct Chain
{
  vtkNew<vtkVoxelMedialAxisDensity> Density;
  vtkNew<vtkDiscreteCVDClustering> Clustering;
  vtkNew<vtkCVDDualTetrahedralizer> Dual;
  vtkNew<voxeltet::testing::MessageCatcher> Messages;

  Chain(vtkImageData* image, bool crop)
  {
    this->Density->SetInputData(image);
    this->Density->SetNumberOfVertices(300);
    this->Density->OutputFeatureArraysOn(); // the test compares them cropped and not
    this->Clustering->SetInputConnection(this->Density->GetOutputPort());
    this->Clustering->SetNumberOfClusters(300);
    this->Dual->SetInputConnection(this->Clustering->GetOutputPort(0));
    for (vtkAlgorithm* a :
      std::initializer_list<vtkAlgorithm*>{ this->Density, this->Clustering, this->Dual })
    {
      this->Messages->Watch(a);
    }
    this->Density->SetCropToDomain(crop);
    this->Clustering->SetCropToDomain(crop);
    this->Dual->SetCropToDomain(crop);
  }
  vtkDataArray* DensityArray(const char* name)
  {
    return this->Density->GetOutput()->GetPointData()->GetArray(name);
  }
};

bool SameMesh(vtkUnstructuredGrid* a, vtkUnstructuredGrid* b)
{
  if (a->GetNumberOfPoints() != b->GetNumberOfPoints() ||
      a->GetNumberOfCells() != b->GetNumberOfCells())
  {
    return false;
  }
  for (vtkIdType p = 0; p < a->GetNumberOfPoints(); ++p)
  {
    double x[3], y[3];
    a->GetPoint(p, x);
    b->GetPoint(p, y);
    if (x[0] != y[0] || x[1] != y[1] || x[2] != y[2])
    {
      return false;
    }
  }
  vtkNew<vtkIdList> ca, cb;
  for (vtkIdType c = 0; c < a->GetNumberOfCells(); ++c)
  {
    a->GetCellPoints(c, ca);
    b->GetCellPoints(c, cb);
    for (vtkIdType v = 0; v < ca->GetNumberOfIds(); ++v)
    {
      if (ca->GetId(v) != cb->GetId(v))
      {
        return false;
      }
    }
  }
  return true;
}
} // namespace

TEST(CropToDomain, DensityOfTheDomainIsTheSame)
{
  const LabelGrid grid = SmallObject();
  auto image = voxeltet::testing::MakeImage(grid);
  Chain whole(image, false), cropped(image, true);
  whole.Density->Update();
  cropped.Density->Update();
  ASSERT_EQ(whole.Messages->Errors + cropped.Messages->Errors, 0);
  const vtkIdType n = image->GetNumberOfPoints();
  for (const char* name : { ArrayNames::Density, ArrayNames::Size, ArrayNames::LocalFeatureSize })
  {
    vtkDataArray* a = whole.DensityArray(name);
    vtkDataArray* b = cropped.DensityArray(name);
    ASSERT_TRUE(a && b) << name;
    ASSERT_EQ(b->GetNumberOfTuples(), n) << name;
    vtkIdType different = 0;
    for (vtkIdType p = 0; p < n; ++p)
    {
      different += a->GetTuple1(p) != b->GetTuple1(p) ? 1 : 0;
    }
    EXPECT_EQ(different, 0) << name;
  }
  // Distance: the same where the crop computed it, -1 (not computed) outside the box.
  vtkDataArray* a = whole.DensityArray(ArrayNames::Distance);
  vtkDataArray* b = cropped.DensityArray(ArrayNames::Distance);
  vtkIdType outside = 0, different = 0;
  for (vtkIdType p = 0; p < n; ++p)
  {
    if (b->GetTuple1(p) == -1.0)
    {
      ++outside;
      continue;
    }
    different += a->GetTuple1(p) != b->GetTuple1(p) ? 1 : 0;
  }
  EXPECT_EQ(different, 0);
  EXPECT_GT(outside, n / 2); // the crop is much smaller than the image
}

TEST(CropToDomain, ClusteringKeepsTheImageExtent)
{
  const LabelGrid grid = SmallObject();
  auto image = voxeltet::testing::MakeImage(grid);
  Chain whole(image, false), cropped(image, true);
  whole.Clustering->Update();
  cropped.Clustering->Update();
  ASSERT_EQ(whole.Messages->Errors + cropped.Messages->Errors, 0);
  vtkImageData* a = whole.Clustering->GetOutput(0);
  vtkImageData* b = cropped.Clustering->GetOutput(0);
  int da[3], db[3];
  a->GetDimensions(da);
  b->GetDimensions(db);
  EXPECT_EQ(std::vector<int>(da, da + 3), std::vector<int>(db, db + 3));
  vtkDataArray* ids = b->GetPointData()->GetArray(ArrayNames::ClusterId);
  vtkDataArray* classes = b->GetPointData()->GetArray(ArrayNames::VoxelClass);
  ASSERT_TRUE(ids && classes);
  ASSERT_EQ(ids->GetNumberOfTuples(), image->GetNumberOfPoints());
  std::vector<char> seen(300, 0);
  for (vtkIdType p = 0; p < ids->GetNumberOfTuples(); ++p)
  {
    const bool domain = grid.Material[static_cast<std::size_t>(p)] != Outside;
    const int id = static_cast<int>(ids->GetTuple1(p));
    ASSERT_EQ(id >= 0, domain) << p;
    ASSERT_EQ(classes->GetTuple1(p) > 0, domain) << p;
    if (id >= 0)
    {
      ASSERT_LT(id, 300);
      seen[id] = 1;
    }
  }
  for (int c = 0; c < 300; ++c)
  {
    EXPECT_TRUE(seen[c]) << "cluster " << c << " is empty";
  }
  // Not bitwise the same clustering (the passes' slabs follow the grid's extent), the same
  // minimum to within a few percent of its energy.
  const double ea = whole.Clustering->GetLastEnergy(), eb = cropped.Clustering->GetLastEnergy();
  EXPECT_LT(std::abs(ea - eb), 0.03 * ea) << ea << " " << eb;
}

TEST(CropToDomain, DualOfOneClusteringIsTheSameMesh)
{
  const LabelGrid grid = SmallObject();
  auto image = voxeltet::testing::MakeImage(grid);
  Chain chain(image, false);
  chain.Clustering->Update();
  vtkNew<vtkCVDDualTetrahedralizer> whole, cropped;
  whole->SetInputConnection(chain.Clustering->GetOutputPort(0));
  cropped->SetInputConnection(chain.Clustering->GetOutputPort(0));
  whole->SetCropToDomain(false);
  cropped->SetCropToDomain(true);
  whole->Update();
  cropped->Update();
  ASSERT_GT(whole->GetOutput()->GetNumberOfCells(), 0);
  EXPECT_TRUE(SameMesh(whole->GetOutput(), cropped->GetOutput()));
  EXPECT_EQ(whole->GetLastMisplacedVoxelFraction(), cropped->GetLastMisplacedVoxelFraction());
}

TEST(CropToDomain, WholeChainGivesAValidMeshOfTheSameSize)
{
  const LabelGrid grid = SmallObject();
  auto image = voxeltet::testing::MakeImage(grid);
  Chain whole(image, false), cropped(image, true);
  whole.Dual->Update();
  cropped.Dual->Update();
  ASSERT_EQ(whole.Messages->Errors + cropped.Messages->Errors, 0);
  for (Chain* c : { &whole, &cropped })
  {
    TetMesh mesh;
    std::vector<long long> labels;
    std::string error;
    ASSERT_TRUE(FromUnstructuredGrid(c->Dual->GetOutput(), mesh, labels, error)) << error;
    EXPECT_TRUE(CheckTetMesh(mesh).Valid());
  }
  const vtkIdType pa = whole.Dual->GetOutput()->GetNumberOfPoints();
  const vtkIdType pb = cropped.Dual->GetOutput()->GetNumberOfPoints();
  EXPECT_LE(std::abs(static_cast<double>(pa - pb)), 0.02 * pa) << pa << " " << pb;
}
