// vtkTetFlipOptimizer through its VTK interface: arrays, statistics, the image port, bad input,
// progress, abort, defaults.
#include "vtkTetFlipOptimizer.h"

#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SampleMeshes.h"
#include "TestHelpers.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>

using namespace voxeltet;
using voxeltet::testing::MessageCatcher;

namespace
{
/// A Delaunay cube mesh with MaterialId values 5 and 9 and a point array to pass through.
vtkSmartPointer<vtkUnstructuredGrid> MakeGrid(int points, std::uint32_t seed)
{
  const TetMesh mesh = MakeDelaunayCube(points, seed);
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  ToUnstructuredGrid(mesh, { 5, 9 }, grid);
  vtkNew<vtkDoubleArray> temperature;
  temperature->SetName("Temperature");
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
  {
    temperature->InsertNextValue(0.5 * static_cast<double>(i));
  }
  grid->GetPointData()->AddArray(temperature);
  return grid;
}

struct Optimized
{
  vtkNew<vtkTetFlipOptimizer> Filter;
  vtkNew<MessageCatcher> Messages;
  explicit Optimized(vtkUnstructuredGrid* grid)
  {
    this->Messages->Watch(this->Filter);
    this->Filter->SetInputData(grid);
  }
  vtkUnstructuredGrid* Output() { return this->Filter->GetOutput(); }
  void Update() { this->Filter->Update(); }
};

double Statistic(vtkUnstructuredGrid* grid, const char* array, const std::string& name)
{
  auto* names = vtkStringArray::SafeDownCast(
    grid->GetFieldData()->GetAbstractArray(ArrayNames::QualityStatisticNames));
  auto* values = vtkDoubleArray::SafeDownCast(grid->GetFieldData()->GetArray(array));
  for (vtkIdType i = 0; names && values && i < names->GetNumberOfValues(); ++i)
  {
    if (names->GetValue(i) == name)
    {
      return values->GetValue(i);
    }
  }
  return -1e300;
}
} // namespace

TEST(TetFlipOptimizer, WritesAValidMeshArraysAndStatistics)
{
  auto grid = MakeGrid(600, 3);
  Optimized run(grid);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  vtkUnstructuredGrid* out = run.Output();
  TetMesh mesh;
  std::vector<long long> labels;
  std::string error;
  ASSERT_TRUE(FromUnstructuredGrid(out, mesh, labels, error)) << error;
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  EXPECT_EQ(labels, (std::vector<long long>{ 5, 9 }));
  EXPECT_EQ(out->GetNumberOfPoints(), grid->GetNumberOfPoints());
  auto* temperature = out->GetPointData()->GetArray("Temperature");
  ASSERT_NE(temperature, nullptr);
  EXPECT_EQ(temperature->GetComponent(7, 0), 3.5);
  auto* classes =
    vtkUnsignedCharArray::SafeDownCast(out->GetPointData()->GetArray(ArrayNames::VertexClass));
  ASSERT_NE(classes, nullptr);
  EXPECT_EQ(classes->GetNumberOfValues(), out->GetNumberOfPoints());

  auto* kinds =
    vtkStringArray::SafeDownCast(out->GetFieldData()->GetAbstractArray(ArrayNames::FlipKinds));
  auto* counts =
    vtkIdTypeArray::SafeDownCast(out->GetFieldData()->GetArray(ArrayNames::FlipCounts));
  ASSERT_NE(kinds, nullptr);
  ASSERT_NE(counts, nullptr);
  EXPECT_EQ(kinds->GetNumberOfValues(), NumberOfFlipKinds);
  vtkIdType flips = 0;
  for (vtkIdType k = 0; k < counts->GetNumberOfValues(); ++k)
  {
    flips += counts->GetValue(k);
  }
  EXPECT_GT(flips, 0);
  const double before = Statistic(out, ArrayNames::QualityBefore, "MinDihedralMin");
  const double after = Statistic(out, ArrayNames::QualityAfter, "MinDihedralMin");
  EXPECT_GT(before, -1.0);
  EXPECT_GE(after, before);
  EXPECT_EQ(Statistic(out, ArrayNames::QualityAfter, "NumberOfTets"), out->GetNumberOfCells());
  EXPECT_LE(Statistic(out, ArrayNames::QualityAfter, "Below12"),
    Statistic(out, ArrayNames::QualityBefore, "Below12"));
  EXPECT_NE(out->GetFieldData()->GetAbstractArray(ArrayNames::OptimizerStopReason), nullptr);
  EXPECT_NE(out->GetFieldData()->GetArray(ArrayNames::VertexMoves), nullptr);
}

TEST(TetFlipOptimizer, GivenCornerClassesKeepEveryPoint)
{
  auto grid = MakeGrid(300, 4);
  vtkNew<vtkIntArray> classes;
  classes->SetName(ArrayNames::VertexClass);
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
  {
    classes->InsertNextValue(3);
  }
  grid->GetPointData()->AddArray(classes);
  Optimized run(grid);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
  {
    double a[3], b[3];
    grid->GetPoint(i, a);
    run.Output()->GetPoint(i, b);
    EXPECT_TRUE(a[0] == b[0] && a[1] == b[1] && a[2] == b[2]);
  }
}

TEST(TetFlipOptimizer, EmptyInputGivesAnEmptyOutputWithoutError)
{
  vtkNew<vtkUnstructuredGrid> empty;
  Optimized run(empty);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0);
  EXPECT_EQ(run.Output()->GetNumberOfCells(), 0);
}

TEST(TetFlipOptimizer, NonTetrahedralInputIsAnError)
{
  vtkNew<vtkUnstructuredGrid> hex;
  vtkNew<vtkPoints> points;
  for (int i = 0; i < 8; ++i)
  {
    points->InsertNextPoint(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  }
  hex->SetPoints(points);
  const vtkIdType ids[8] = { 0, 1, 3, 2, 4, 5, 7, 6 };
  hex->InsertNextCell(VTK_HEXAHEDRON, 8, ids);
  Optimized run(hex);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 1);
  EXPECT_EQ(run.Output()->GetNumberOfCells(), 0);
}

TEST(TetFlipOptimizer, FloatMaterialIdIsAnError)
{
  auto grid = MakeGrid(100, 5);
  vtkNew<vtkDoubleArray> material;
  material->SetName(ArrayNames::MaterialId);
  material->SetNumberOfValues(grid->GetNumberOfCells());
  material->Fill(1.5);
  grid->GetCellData()->AddArray(material);
  Optimized run(grid);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 1);
  EXPECT_EQ(run.Output()->GetNumberOfCells(), 0);
}

TEST(TetFlipOptimizer, FaceOnThreeTetsIsAnError)
{
  auto grid = MakeGrid(100, 6);
  vtkIdType npts;
  const vtkIdType* pts;
  grid->GetCellPoints(0, npts, pts);
  const std::vector<vtkIdType> copy(pts, pts + npts);
  grid->InsertNextCell(VTK_TETRA, 4, copy.data()); // a duplicate tet
  auto* material = grid->GetCellData()->GetArray(ArrayNames::MaterialId);
  material->InsertNextTuple1(material->GetTuple1(0));
  Optimized run(grid);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 1) << "duplicate tet accepted";
  EXPECT_EQ(run.Output()->GetNumberOfCells(), 0);
}

TEST(TetFlipOptimizer, ImageOnPortOneDrivesTheBoundaryEnhancement)
{
  // Labels 5 (x < 0.3) and 9; the mesh splits its materials at x = 0.1.
  vtkNew<vtkImageData> image;
  image->SetDimensions(41, 41, 41);
  image->SetSpacing(0.05, 0.05, 0.05);
  image->SetOrigin(-1, -1, -1);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Labels");
  for (int k = 0; k < 41; ++k)
    for (int j = 0; j < 41; ++j)
      for (int i = 0; i < 41; ++i)
        labels->InsertNextValue(-1 + 0.05 * i < 0.3 ? 5 : 9);
  image->GetPointData()->SetScalars(labels);
  auto grid = MakeGrid(800, 4);
  Optimized run(grid);
  run.Filter->SetInputData(1, image);
  run.Filter->SetSmoothing(false);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  auto* changes = vtkIdTypeArray::SafeDownCast(
    run.Output()->GetFieldData()->GetArray(ArrayNames::EnhancementFlips));
  auto* misassigned = vtkIdTypeArray::SafeDownCast(
    run.Output()->GetFieldData()->GetArray(ArrayNames::MisassignedVoxels));
  ASSERT_NE(changes, nullptr);
  ASSERT_NE(misassigned, nullptr);
  EXPECT_GT(changes->GetValue(0), 0);
  EXPECT_LT(misassigned->GetValue(1), misassigned->GetValue(0));
  TetMesh mesh;
  std::vector<long long> values;
  std::string error;
  ASSERT_TRUE(FromUnstructuredGrid(run.Output(), mesh, values, error));
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();

  // Without the image the enhancement does not run.
  Optimized plain(grid);
  plain.Filter->SetSmoothing(false);
  plain.Update();
  EXPECT_EQ(vtkIdTypeArray::SafeDownCast(
              plain.Output()->GetFieldData()->GetArray(ArrayNames::EnhancementFlips))
              ->GetValue(0),
    0);
}

TEST(TetFlipOptimizer, ProgressReachesOneAndAbortGivesEmptyOutput)
{
  auto grid = MakeGrid(1500, 7);
  Optimized run(grid);
  vtkNew<voxeltet::testing::ProgressCounter> progress;
  run.Filter->AddObserver(vtkCommand::ProgressEvent, progress);
  run.Update();
  EXPECT_GT(progress->Events, 2);
  EXPECT_DOUBLE_EQ(progress->Max, 1.0);

  Optimized aborted(grid);
  vtkNew<voxeltet::testing::AbortOnProgress> stopper;
  aborted.Filter->AddObserver(vtkCommand::ProgressEvent, stopper);
  aborted.Update();
  EXPECT_EQ(aborted.Output()->GetNumberOfCells(), 0);
  EXPECT_EQ(aborted.Messages->Errors, 0);
}

TEST(TetFlipOptimizer, DefaultsAgreeWithThePluginXmlAndTheCore)
{
  std::ifstream file(VOXELTET_PLUGIN_DIR "/TetFlipOptimizer.xml");
  ASSERT_TRUE(file.good());
  std::stringstream text;
  text << file.rdbuf();
  const std::string xml = text.str();
  auto xmlDefault = [&xml](const std::string& property)
  {
    const std::regex re("name=\"" + property + "\"[^>]*default_values=\"([^\"]*)\"");
    std::smatch m;
    return std::regex_search(xml, m, re) ? std::stod(m[1].str()) : -12345.0;
  };
  vtkNew<vtkTetFlipOptimizer> f;
  const FlipOptimizerParameters core;
  EXPECT_EQ(xmlDefault("QualityMeasure"), f->GetQualityMeasure());
  EXPECT_EQ(static_cast<int>(core.Measure), f->GetQualityMeasure());
  EXPECT_EQ(xmlDefault("TargetQuality"), f->GetTargetQuality());
  EXPECT_EQ(core.TargetQuality, f->GetTargetQuality());
  EXPECT_EQ(xmlDefault("MaximumNumberOfIterations"), f->GetMaximumNumberOfIterations());
  EXPECT_EQ(core.MaximumNumberOfIterations, f->GetMaximumNumberOfIterations());
  EXPECT_EQ(xmlDefault("InteriorFlips"), f->GetInteriorFlips());
  EXPECT_EQ(core.InteriorFlips, f->GetInteriorFlips());
  EXPECT_EQ(xmlDefault("BoundaryFlips"), f->GetBoundaryFlips());
  EXPECT_EQ(core.BoundaryFlips, f->GetBoundaryFlips());
  EXPECT_EQ(xmlDefault("CoplanarityTolerance"), f->GetCoplanarityTolerance());
  EXPECT_EQ(core.CoplanarityTolerance, f->GetCoplanarityTolerance());
  EXPECT_EQ(xmlDefault("MaximumRingSize"), f->GetMaximumRingSize());
  EXPECT_EQ(core.MaximumRingSize, f->GetMaximumRingSize());
  EXPECT_EQ(xmlDefault("Smoothing"), f->GetSmoothing());
  EXPECT_EQ(core.Smoothing, f->GetSmoothing());
  EXPECT_EQ(xmlDefault("SmoothBoundaryVertices"), f->GetSmoothBoundaryVertices());
  EXPECT_EQ(core.SmoothBoundaryVertices, f->GetSmoothBoundaryVertices());
  EXPECT_EQ(xmlDefault("NumberOfSmoothingPasses"), f->GetNumberOfSmoothingPasses());
  EXPECT_EQ(core.NumberOfSmoothingPasses, f->GetNumberOfSmoothingPasses());
  EXPECT_EQ(xmlDefault("BoundaryEnhancement"), f->GetBoundaryEnhancement());
  EXPECT_EQ(core.BoundaryEnhancement, f->GetBoundaryEnhancement());
  EXPECT_EQ(xmlDefault("BackgroundLabel"), f->GetBackgroundLabel());
  EXPECT_EQ(xmlDefault("RemoveBoundarySlivers"), f->GetRemoveBoundarySlivers());
  EXPECT_EQ(core.RemoveBoundarySlivers, f->GetRemoveBoundarySlivers());
  EXPECT_EQ(xmlDefault("BoundarySliverAngle"), f->GetBoundarySliverAngle());
  EXPECT_EQ(core.BoundarySliverAngle, f->GetBoundarySliverAngle());
  std::ostringstream printed;
  f->Print(printed);
  for (const char* p : { "QualityMeasure",
         "TargetQuality",
         "MaximumNumberOfIterations",
         "InteriorFlips",
         "BoundaryFlips",
         "CoplanarityTolerance",
         "MaximumRingSize",
         "Smoothing",
         "SmoothBoundaryVertices",
         "NumberOfSmoothingPasses",
         "BoundaryEnhancement",
         "BackgroundLabel" })
  {
    EXPECT_NE(printed.str().find(p), std::string::npos) << p;
  }
  f->SetTargetQuality(500);
  EXPECT_EQ(f->GetTargetQuality(), 180.0);
  f->SetMaximumRingSize(1);
  EXPECT_EQ(f->GetMaximumRingSize(), 3);
}
