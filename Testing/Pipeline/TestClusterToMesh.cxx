// vtkDiscreteCVDClustering -> vtkCVDDualTetrahedralizer on synthetic volumes: every mesh goes
// through CheckTetMesh; arrays, defaults, bad input, progress, abort and determinism of the
// dual filter.
#include "vtkCVDDualTetrahedralizer.h"
#include "vtkDiscreteCVDClustering.h"

#include "../Common/TestHelpers.h"
#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "Common/TetQuality.h"
#include "Dual/DualTetrahedralizer.h"
#include "SphereDistance.h" // Testing/Common: the exact-sphere Hausdorff distance

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

using namespace voxeltet;

namespace
{
struct Chain
{
  vtkNew<vtkDiscreteCVDClustering> Clustering;
  vtkNew<vtkCVDDualTetrahedralizer> Dual;
  vtkNew<voxeltet::testing::MessageCatcher> Messages;
  LabelGrid Grid;

  Chain(const LabelGrid& grid, int vertices)
    : Grid(grid)
  {
    this->Clustering->SetInputData(voxeltet::testing::MakeImage(grid));
    this->Clustering->SetNumberOfClusters(vertices);
    this->Dual->SetInputConnection(this->Clustering->GetOutputPort(0));
    this->Messages->Watch(this->Dual);
  }
  vtkUnstructuredGrid* Mesh()
  {
    this->Dual->Update();
    return this->Dual->GetOutput();
  }
};

TetMesh ToCore(vtkUnstructuredGrid* grid, std::vector<long long>& labels)
{
  TetMesh mesh;
  std::string error;
  EXPECT_TRUE(FromUnstructuredGrid(grid, mesh, labels, error)) << error;
  return mesh;
}

// Every mesh goes through the one checker, no material exempted.
TetMesh ExpectValidMesh(vtkUnstructuredGrid* grid, vtkIdType vertices)
{
  std::vector<long long> labels;
  TetMesh mesh = ToCore(grid, labels);
  EXPECT_EQ(grid->GetNumberOfPoints(), vertices);
  EXPECT_GT(mesh.Tets.size(), 0u);
  const ValidityReport report = CheckTetMesh(mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  return mesh;
}

// Volume of each original label in the mesh over its voxel volume, minus one.
std::map<long long, double> VolumeErrors(vtkUnstructuredGrid* grid, const LabelGrid& voxels)
{
  std::vector<long long> labels;
  const TetMesh mesh = ToCore(grid, labels);
  std::map<long long, double> meshVolume, voxelVolume;
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    const auto& v = mesh.Tets[t];
    meshVolume[labels[mesh.Material[t]]] +=
      SignedVolume(mesh.Points[v[0]], mesh.Points[v[1]], mesh.Points[v[2]], mesh.Points[v[3]]);
  }
  for (std::int32_t m : voxels.Material)
  {
    if (m >= 0)
    {
      voxelVolume[voxels.LabelValues[m]] += voxels.Geometry.VoxelVolume();
    }
  }
  std::map<long long, double> errors;
  for (const auto& [label, volume] : voxelVolume)
  {
    errors[label] = meshVolume[label] / volume - 1.0;
  }
  return errors;
}

// default_values of a property in the plugin XML.
std::string XmlDefault(const std::string& xml, const std::string& property)
{
  const std::regex re("name=\"" + property + "\"[^>]*default_values=\"([^\"]*)\"");
  std::smatch m;
  return std::regex_search(xml, m, re) ? m[1].str() : std::string("<missing>");
}
} // namespace

TEST(ClusterToMesh, SphereAt4000VerticesKeepsVolumeAndSurface)
{
  // The paper's second case: 4000 vertices on 100^3 voxels (issue 4: volume within 2 %,
  // Hausdorff distance to the true sphere under 1 % of the bounding-box diagonal).
  Chain chain(MakeVolume("sphere", 100), 4000);
  vtkUnstructuredGrid* out = chain.Mesh();
  EXPECT_EQ(chain.Messages->Errors, 0) << chain.Messages->LastError;
  const TetMesh mesh = ExpectValidMesh(out, 4000);
  for (const auto& [label, error] : VolumeErrors(out, chain.Grid))
  {
    EXPECT_EQ(label, 1);
    EXPECT_LT(std::abs(error), 0.02);
  }
  EXPECT_LT(
    HausdorffToSphere(mesh, { 0, 0, 0 }, 100.0, 1.0).Hausdorff, 0.01 * 200.0 * std::sqrt(3.0));
  EXPECT_GT(chain.Dual->GetLastDualAgreement(), 0.7);
  EXPECT_EQ(chain.Dual->GetLastFallbackRepairs(), 0);
}

TEST(ClusterToMesh, OutputArraysAreNamedAndTyped)
{
  Chain chain(MakeVolume("two-materials", 40), 600);
  vtkUnstructuredGrid* out = chain.Mesh();
  ExpectValidMesh(out, 600);
  auto* vertexClass =
    vtkUnsignedCharArray::SafeDownCast(out->GetPointData()->GetArray(ArrayNames::VertexClass));
  auto* clusterId = vtkIntArray::SafeDownCast(out->GetPointData()->GetArray(ArrayNames::ClusterId));
  ASSERT_TRUE(vertexClass && clusterId);
  int interface = 0;
  for (vtkIdType i = 0; i < out->GetNumberOfPoints(); ++i)
  {
    EXPECT_EQ(clusterId->GetValue(i), i);
    EXPECT_LE(vertexClass->GetValue(i), 3);
    interface += vertexClass->GetValue(i) > 0;
  }
  EXPECT_GT(interface, 0);
  vtkDataArray* material = out->GetCellData()->GetArray(ArrayNames::MaterialId);
  ASSERT_TRUE(material);
  double range[2];
  material->GetRange(range);
  EXPECT_EQ(range[0], 1.0); // original labels, background dropped
  EXPECT_EQ(range[1], 2.0);
  for (const char* name : { ArrayNames::DualAgreement,
         ArrayNames::DualCoverage,
         ArrayNames::MisplacedVoxelFraction,
         ArrayNames::FallbackRepairs })
  {
    vtkDataArray* a = out->GetFieldData()->GetArray(name);
    ASSERT_TRUE(a) << name;
    EXPECT_EQ(a->GetNumberOfTuples(), 1);
  }
  for (const char* name : { ArrayNames::Misclassification,
         ArrayNames::BackgroundFraction,
         ArrayNames::MedianVolumeError,
         ArrayNames::DroppedSites })
  {
    vtkDataArray* a = out->GetFieldData()->GetArray(name);
    ASSERT_TRUE(a) << name;
    EXPECT_EQ(a->GetNumberOfTuples(), 1);
  }
  const double misclassified =
    out->GetFieldData()->GetArray(ArrayNames::Misclassification)->GetTuple1(0);
  EXPECT_GT(misclassified, 0.0);
  EXPECT_LT(misclassified, 0.1);
  EXPECT_EQ(out->GetFieldData()->GetArray(ArrayNames::DroppedSites)->GetTuple1(0), 0.0);
  // Per label: the two labels in order, their volumes as VolumeErrors measures them here.
  const std::map<long long, double> errors = VolumeErrors(out, chain.Grid);
  vtkDataArray* value = out->GetFieldData()->GetArray(ArrayNames::LabelValue);
  vtkDataArray* labelError = out->GetFieldData()->GetArray(ArrayNames::LabelVolumeError);
  for (const char* name :
    { ArrayNames::LabelVoxelVolume, ArrayNames::LabelMeshVolume, ArrayNames::LabelVoxelsRight })
  {
    ASSERT_TRUE(out->GetFieldData()->GetArray(name)) << name;
    EXPECT_EQ(out->GetFieldData()->GetArray(name)->GetNumberOfTuples(), 2);
  }
  ASSERT_TRUE(value && labelError);
  ASSERT_EQ(value->GetNumberOfTuples(), 2);
  for (vtkIdType m = 0; m < 2; ++m)
  {
    EXPECT_EQ(value->GetTuple1(m), static_cast<double>(m + 1));
    EXPECT_NEAR(labelError->GetTuple1(m), errors.at(m + 1), 1e-9);
    EXPECT_GT(out->GetFieldData()->GetArray(ArrayNames::LabelVoxelsRight)->GetTuple1(m), 0.9);
  }
  // What the CLI prints from the field data (ReadLabelAgreement) is the measure of this mesh
  // against the grid, counts included.
  std::vector<long long> meshLabels;
  const TetMesh mesh = ToCore(out, meshLabels);
  const MeshLabelAgreement measured = MeasureLabelAgreement(chain.Grid, mesh, meshLabels, 1);
  MeshLabelAgreement read;
  std::vector<long long> readLabels;
  ASSERT_TRUE(ReadLabelAgreement(out->GetFieldData(), read, readLabels));
  EXPECT_EQ(readLabels, chain.Grid.LabelValues);
  EXPECT_EQ(read.ForegroundVoxels, measured.ForegroundVoxels);
  EXPECT_EQ(read.UncoveredVoxels, measured.UncoveredVoxels);
  EXPECT_EQ(read.Misclassification, measured.Misclassification);
  EXPECT_EQ(read.BackgroundFraction, measured.BackgroundFraction);
  EXPECT_EQ(read.MedianVolumeError, measured.MedianVolumeError);
  ASSERT_EQ(read.Labels.size(), measured.Labels.size());
  for (std::size_t m = 0; m < read.Labels.size(); ++m)
  {
    EXPECT_EQ(read.Labels[m].Voxels, measured.Labels[m].Voxels);
    EXPECT_EQ(read.Labels[m].VoxelsRight, measured.Labels[m].VoxelsRight);
    EXPECT_EQ(read.Labels[m].MeshVolume, measured.Labels[m].MeshVolume);
    EXPECT_EQ(read.Labels[m].VolumeError, measured.Labels[m].VolumeError);
  }
  vtkNew<vtkFieldData> partial; // without the counts: not read
  partial->DeepCopy(out->GetFieldData());
  partial->RemoveArray(ArrayNames::UncoveredVoxels);
  EXPECT_FALSE(ReadLabelAgreement(partial, read, readLabels));
  const double misplaced =
    out->GetFieldData()->GetArray(ArrayNames::MisplacedVoxelFraction)->GetTuple1(0);
  EXPECT_GE(misplaced, 0.0);
  EXPECT_LT(misplaced, 0.1);
  for (const auto& [label, error] : VolumeErrors(out, chain.Grid))
  {
    SCOPED_TRACE(label);
    EXPECT_LT(std::abs(error), 0.08); // measured -4 % and -2 % (2026-12-14, this test)
  }
}

TEST(ClusterToMesh, TorusThinPlateAndBlobsAreValid)
{
  for (const char* name : { "torus", "thin-plate", "border", "dumbbell" })
  {
    SCOPED_TRACE(name);
    Chain chain(MakeVolume(name, 40), 700);
    ExpectValidMesh(chain.Mesh(), 700);
    EXPECT_EQ(chain.Messages->Errors, 0) << chain.Messages->LastError;
  }
  for (std::uint32_t seed = 1; seed <= 6; ++seed)
  {
    SCOPED_TRACE(seed);
    Chain chain(MakeRandomBlobs(32, 1 + static_cast<int>(seed % 4), seed), 400);
    ExpectValidMesh(chain.Mesh(), 400);
  }
}

TEST(ClusterToMesh, TheSitesPortGivesTheSameMesh)
{
  Chain chain(MakeVolume("sphere", 32), 300);
  vtkNew<vtkUnstructuredGrid> fromImage;
  fromImage->DeepCopy(chain.Mesh());
  chain.Dual->SetInputConnection(1, chain.Clustering->GetOutputPort(1));
  vtkUnstructuredGrid* fromSites = chain.Mesh();
  ASSERT_EQ(fromSites->GetNumberOfCells(), fromImage->GetNumberOfCells());
  for (vtkIdType c = 0; c < fromImage->GetNumberOfCells(); ++c)
  {
    vtkIdType na, nb;
    const vtkIdType *a, *b;
    fromImage->GetCellPoints(c, na, a);
    fromSites->GetCellPoints(c, nb, b);
    ASSERT_TRUE(std::equal(a, a + na, b));
  }
}

TEST(ClusterToMesh, ThreadCountDoesNotChangeTheMesh)
{
  Chain chain(MakeRandomBlobs(36, 3, 11), 500);
  chain.Dual->SetNumberOfThreads(1);
  vtkNew<vtkUnstructuredGrid> one;
  one->DeepCopy(chain.Mesh());
  chain.Dual->SetNumberOfThreads(2);
  chain.Dual->Modified();
  vtkUnstructuredGrid* two = chain.Mesh();
  ASSERT_EQ(one->GetNumberOfCells(), two->GetNumberOfCells());
  std::vector<long long> la, lb;
  const TetMesh a = ToCore(one, la), b = ToCore(two, lb);
  EXPECT_EQ(a.Tets, b.Tets);
  EXPECT_EQ(a.Material, b.Material);
}

TEST(ClusterToMesh, AnImageWithoutClusteringIsAnErrorWithEmptyOutput)
{
  vtkNew<vtkCVDDualTetrahedralizer> dual;
  vtkNew<voxeltet::testing::MessageCatcher> messages;
  messages->Watch(dual);
  dual->SetInputData(voxeltet::testing::MakeImage("sphere", 16)); // labels only, no ClusterId
  dual->Update();
  EXPECT_EQ(messages->Errors, 1);
  EXPECT_NE(messages->LastError.find("ClusterId"), std::string::npos) << messages->LastError;
  EXPECT_EQ(dual->GetOutput()->GetNumberOfCells(), 0);
  EXPECT_EQ(dual->GetOutput()->GetNumberOfPoints(), 0);
}

TEST(ClusterToMesh, TooFewSitesIsAnErrorWithEmptyOutput)
{
  // 3 clusters cannot make a tetrahedron.
  Chain chain(MakeVolume("sphere", 16), 3);
  vtkUnstructuredGrid* out = chain.Mesh();
  EXPECT_EQ(chain.Messages->Errors, 1);
  EXPECT_EQ(out->GetNumberOfCells(), 0);
}

TEST(ClusterToMesh, ProgressReachesOneAndAbortGivesAnEmptyOutput)
{
  Chain chain(MakeVolume("sphere", 24), 200);
  vtkNew<voxeltet::testing::ProgressCounter> progress;
  chain.Dual->AddObserver(vtkCommand::ProgressEvent, progress);
  EXPECT_GT(chain.Mesh()->GetNumberOfCells(), 0);
  EXPECT_GT(progress->Events, 2);
  EXPECT_DOUBLE_EQ(progress->Max, 1.0);

  vtkNew<voxeltet::testing::AbortOnProgress> abort;
  chain.Dual->AddObserver(vtkCommand::ProgressEvent, abort);
  chain.Dual->Modified();
  vtkUnstructuredGrid* out = chain.Mesh();
  EXPECT_EQ(out->GetNumberOfCells(), 0);
  EXPECT_EQ(chain.Messages->Errors, 0);
}

TEST(ClusterToMesh, DefaultsAgreeWithTheCoreAndTheXmlAndPrintSelfShowsThem)
{
  std::ifstream file(std::string(VOXELTET_DATA_DIR) + "/../Plugin/CVDDualTetrahedralizer.xml");
  ASSERT_TRUE(file.good());
  std::stringstream text;
  text << file.rdbuf();
  const std::string xml = text.str();
  vtkNew<vtkCVDDualTetrahedralizer> dual;
  const DualParameters core;
  EXPECT_EQ(dual->GetMaximumRepairVisits(), core.MaximumRepairVisits);
  EXPECT_EQ(dual->GetBoundarySliverAngle(), core.BoundarySliverAngle);
  EXPECT_EQ(dual->GetComputeDualAgreement(), core.ComputeDualAgreement);
  EXPECT_EQ(dual->GetNumberOfThreads(), core.NumberOfThreads);
  EXPECT_EQ(XmlDefault(xml, "MaximumRepairVisits"), std::to_string(core.MaximumRepairVisits));
  EXPECT_EQ(std::stod(XmlDefault(xml, "BoundarySliverAngle")), core.BoundarySliverAngle);
  EXPECT_EQ(XmlDefault(xml, "ComputeDualAgreement"), core.ComputeDualAgreement ? "1" : "0");
  EXPECT_EQ(XmlDefault(xml, "NumberOfThreads"), std::to_string(core.NumberOfThreads));
  std::ostringstream print;
  dual->Print(print);
  for (const char* name :
    { "MaximumRepairVisits", "BoundarySliverAngle", "ComputeDualAgreement", "NumberOfThreads" })
  {
    EXPECT_NE(print.str().find(name), std::string::npos) << name;
  }
  dual->SetMaximumRepairVisits(0);
  EXPECT_EQ(dual->GetMaximumRepairVisits(), 1);
  dual->SetBoundarySliverAngle(90);
  EXPECT_EQ(dual->GetBoundarySliverAngle(), 60.0);
}
