// vtkTetFlipOptimizer with a grey-value image (UseIsoValue, Documentation/Algorithm.md section
// 5.1): the surface fit targets the trilinear iso-surface of the grey values, through the chain
// the CLI and ParaView build (the clustering's output on the optimizer's port 1).
#include "vtkCVDDualTetrahedralizer.h"
#include "vtkDiscreteCVDClustering.h"
#include "vtkTetFlipOptimizer.h"

#include "Adapters/MeshAdapter.h"
#include "Common/MeshValidity.h"
#include "TestHelpers.h"

#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>

using namespace voxeltet;
using voxeltet::testing::MessageCatcher;

namespace
{
constexpr double Radius = 8.3;
constexpr double Centre[3] = { 13.6, 13.4, 13.5 };

/// A 28^3 grey image (spacing 1) of Radius - |x - Centre|: its iso-surface at 0 is a sphere that
/// no voxel face follows.
vtkSmartPointer<vtkImageData> GreySphere()
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(28, 28, 28);
  vtkNew<vtkFloatArray> grey;
  grey->SetName("Grey");
  for (int k = 0; k < 28; ++k)
    for (int j = 0; j < 28; ++j)
      for (int i = 0; i < 28; ++i)
        grey->InsertNextValue(
          static_cast<float>(Radius - std::hypot(i - Centre[0], j - Centre[1], k - Centre[2])));
  image->GetPointData()->SetScalars(grey);
  return image;
}

/// Signed distances, in voxels, of the mesh's boundary vertices (on faces of one tet) to the
/// sphere (positive outside).
std::vector<double> BoundaryDistances(const TetMesh& mesh)
{
  std::map<std::array<int, 3>, int> faces;
  for (const auto& t : mesh.Tets)
  {
    for (int f = 0; f < 4; ++f)
    {
      std::array<int, 3> face{ t[(f + 1) % 4], t[(f + 2) % 4], t[(f + 3) % 4] };
      std::sort(face.begin(), face.end());
      ++faces[face];
    }
  }
  std::vector<bool> boundary(mesh.Points.size(), false);
  for (const auto& [face, count] : faces)
  {
    for (int v : face)
    {
      boundary[v] = boundary[v] || count == 1;
    }
  }
  std::vector<double> distances;
  for (std::size_t v = 0; v < boundary.size(); ++v)
  {
    if (boundary[v])
    {
      const Vec3& p = mesh.Points[v];
      distances.push_back(
        std::hypot(p[0] - Centre[0], p[1] - Centre[1], p[2] - Centre[2]) - Radius);
    }
  }
  return distances;
}

struct Summary
{
  double Within = 0; // share within 0.25 voxel
  double Mean = 0;   // signed mean
};

Summary Summarize(const std::vector<double>& d)
{
  Summary s;
  for (double x : d)
  {
    s.Within += std::abs(x) <= 0.25 ? 1.0 / d.size() : 0.0;
    s.Mean += x / d.size();
  }
  return s;
}

/// The chain clustering -> dual -> optimizer on the grey sphere, the optimizer's port 1 the
/// clustering's output; the optimized mesh (empty on an error).
TetMesh MeshGreySphere(bool fit, bool optimizerIso, int& errors, bool nanCorner = false)
{
  auto image = GreySphere();
  if (nanCorner) // outside the domain for the clustering (NaN >= iso is false)
  {
    image->GetPointData()->GetScalars()->SetComponent(0, 0, std::nan(""));
  }
  vtkNew<vtkDiscreteCVDClustering> clustering;
  clustering->SetInputData(image);
  clustering->SetNumberOfClusters(400);
  clustering->UseIsoValueOn();
  clustering->SetIsoValue(0.0);
  vtkNew<vtkCVDDualTetrahedralizer> dual;
  dual->SetInputConnection(clustering->GetOutputPort(0));
  vtkNew<vtkTetFlipOptimizer> optimizer;
  vtkNew<MessageCatcher> messages;
  messages->Watch(optimizer);
  optimizer->SetInputConnection(dual->GetOutputPort(0));
  optimizer->SetImageConnection(clustering->GetOutputPort(0));
  optimizer->SetUseIsoValue(optimizerIso);
  optimizer->SetIsoValue(0.0);
  optimizer->SetFitSurface(fit);
  optimizer->SetNumberOfThreads(1);
  optimizer->Update();
  errors = messages->Errors;
  TetMesh mesh;
  std::vector<long long> labels;
  std::string error;
  if (errors == 0)
  {
    EXPECT_TRUE(FromUnstructuredGrid(optimizer->GetOutput(), mesh, labels, error)) << error;
    EXPECT_EQ(labels, std::vector<long long>{ 1 });
  }
  return mesh;
}
} // namespace

TEST(GreyIsoFit, BoundaryVerticesGoOntoTheGreyIsoSurface)
{
  int errors = 0;
  const TetMesh fitted = MeshGreySphere(true, true, errors);
  ASSERT_EQ(errors, 0);
  const TetMesh staircase = MeshGreySphere(false, true, errors);
  ASSERT_EQ(errors, 0);
  ASSERT_FALSE(fitted.Tets.empty());
  EXPECT_TRUE(CheckTetMesh(fitted).Valid()) << CheckTetMesh(fitted).Summary();
  EXPECT_TRUE(CheckTetMesh(staircase).Valid()) << CheckTetMesh(staircase).Summary();
  const std::vector<double> dOn = BoundaryDistances(fitted), dOff = BoundaryDistances(staircase);
  ASSERT_GT(dOn.size(), 100u);
  ASSERT_GT(dOff.size(), 100u);
  const Summary on = Summarize(dOn), off = Summarize(dOff);
  std::cout << "grey sphere, N 400: " << dOn.size() << " boundary vertices, " << 100 * on.Within
            << " % within 0.25 voxel of the iso-surface fitted (signed mean " << on.Mean
            << " voxel), " << 100 * off.Within << " % unfitted (" << off.Mean << ")\n";
  // Measured 96.2 % (mean +0.029: the fit's outward offset of Algorithm.md section 5.1 keeps
  // the faces straddling the surface) against 90.2 % (-0.158: inscribed in the staircase);
  // with the dual's boundary sites pushed out (section 4) 99.4 % (+0.065) against 95.0 %
  // (-0.042, no longer inscribed: the mean is held to issue 13's 0.1 voxel instead of half
  // the unfitted one's; measured 2026-12-23).
  EXPECT_GE(on.Within, 0.93);
  EXPECT_GT(on.Within, off.Within);
  EXPECT_LE(std::abs(on.Mean), 0.1);
}

TEST(GreyIsoFit, GreyImageWithoutUseIsoValueIsAnError)
{
  // The optimizer reads integer labels unless told the iso-value: a float image is an error.
  int errors = 0;
  MeshGreySphere(true, false, errors);
  EXPECT_GT(errors, 0);
}

TEST(GreyIsoFit, NonFiniteGreyValueIsAnError)
{
  // The iso-surface target is not defined at a NaN: the optimizer refuses the image.
  int errors = 0;
  MeshGreySphere(true, true, errors, true);
  EXPECT_GT(errors, 0);
  MeshGreySphere(false, true, errors, true); // without the fit the values are not read
  EXPECT_EQ(errors, 0);
}
