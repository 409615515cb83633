// vtkTetFlipOptimizer through its VTK interface: arrays, statistics, the image port, bad input,
// progress, abort, defaults.
#include "vtkTetFlipOptimizer.h"

#include "Adapters/ImageAdapter.h"
#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "Flips/FlipOptimizer.h"
#include "SampleMeshes.h" // Testing/Common
#include "TestHelpers.h"

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkIdTypeArray.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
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

/// [origin, -origin]^3 as an n^3 label image of 0.05-wide voxels: background but inside the
/// axis-aligned box of half-width `half` about the origin, which holds 5 where x < 0.3, else 9.
vtkSmartPointer<vtkImageData> LabelImage(int n, double origin, double half)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(n, n, n);
  image->SetSpacing(0.05, 0.05, 0.05);
  image->SetOrigin(origin, origin, origin);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Labels");
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const double x = origin + 0.05 * i, y = origin + 0.05 * j, z = origin + 0.05 * k;
        const bool inside = std::max({ std::abs(x), std::abs(y), std::abs(z) }) <= half + 1e-9;
        labels->InsertNextValue(!inside ? 0 : x < 0.3 ? 5 : 9);
      }
  image->GetPointData()->SetScalars(labels);
  return image;
}

/// The cube [-1, 1]^3 as a 41^3 label image: 5 where x < 0.3, else 9 (MakeGrid's materials are
/// split at x = 0.1, so the two disagree on a slab).
vtkSmartPointer<vtkImageData> SplitImage()
{
  return LabelImage(41, -1, std::numeric_limits<double>::infinity());
}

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
  // The per-tet quality agrees with the statistics: its least MinDihedral is the mesh's.
  auto* quality = vtkFloatArray::SafeDownCast(out->GetCellData()->GetArray(ArrayNames::TetQuality));
  ASSERT_NE(quality, nullptr);
  ASSERT_EQ(quality->GetNumberOfComponents(), 4);
  ASSERT_EQ(quality->GetNumberOfTuples(), out->GetNumberOfCells());
  EXPECT_STREQ(quality->GetComponentName(0), "MinDihedral");
  double range[2];
  quality->GetRange(range, 0);
  EXPECT_NEAR(range[0], after, 1e-4 * std::max(1.0, after));
  quality->GetRange(range, 3);
  EXPECT_GT(range[0], 0.0);
  EXPECT_LE(range[1], 1.0 + 1e-6);
  EXPECT_NE(out->GetFieldData()->GetAbstractArray(ArrayNames::OptimizerStopReason), nullptr);
  EXPECT_NE(out->GetFieldData()->GetArray(ArrayNames::VertexMoves), nullptr);
  // The work (queue pops) within its budget, and the guard's refusals.
  auto* pops = vtkIdTypeArray::SafeDownCast(out->GetFieldData()->GetArray("OptimizerQueuePops"));
  ASSERT_NE(pops, nullptr);
  ASSERT_EQ(pops->GetNumberOfValues(), 2);
  EXPECT_GT(pops->GetValue(0), 0);
  EXPECT_LE(pops->GetValue(0), pops->GetValue(1));
  EXPECT_EQ(pops->GetValue(1), static_cast<vtkIdType>(100 * grid->GetNumberOfCells() + 1000));
  EXPECT_NE(out->GetFieldData()->GetArray("SurfaceGuardRefusals"), nullptr);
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
  auto image = SplitImage();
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

TEST(TetFlipOptimizer, LabelArrayNamePicksTheImageArray)
{
  // The scalars are uniform (no boundary to enhance); the real labels are a named cell array.
  vtkNew<vtkImageData> image;
  image->SetDimensions(42, 42, 42);
  image->SetSpacing(0.05, 0.05, 0.05);
  image->SetOrigin(-1.025, -1.025, -1.025);
  vtkNew<vtkIntArray> uniform;
  uniform->SetName("Uniform");
  for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p)
  {
    uniform->InsertNextValue(5);
  }
  image->GetPointData()->SetScalars(uniform);
  vtkNew<vtkIntArray> labels;
  labels->SetName("Tissue");
  for (int k = 0; k < 41; ++k)
    for (int j = 0; j < 41; ++j)
      for (int i = 0; i < 41; ++i)
        labels->InsertNextValue(-1 + 0.05 * i < 0.3 ? 5 : 9);
  image->GetCellData()->AddArray(labels);
  auto grid = MakeGrid(800, 4);
  auto misassigned = [](vtkUnstructuredGrid* out)
  {
    auto* a =
      vtkIdTypeArray::SafeDownCast(out->GetFieldData()->GetArray(ArrayNames::MisassignedVoxels));
    return a ? a->GetValue(0) : -1;
  };

  vtkNew<vtkTetFlipOptimizer> defaults;
  EXPECT_STREQ(defaults->GetLabelArrayName(), "");
  Optimized scalars(grid); // default: the point scalars, one label inside the domain
  scalars.Filter->SetInputData(1, image);
  scalars.Filter->SetSmoothing(false);
  scalars.Update();
  ASSERT_EQ(scalars.Messages->Errors, 0) << scalars.Messages->LastError;

  Optimized named(grid);
  named.Filter->SetInputData(1, image);
  named.Filter->SetSmoothing(false);
  named.Filter->SetLabelArrayName("Tissue");
  named.Update();
  ASSERT_EQ(named.Messages->Errors, 0) << named.Messages->LastError;
  // The same counts as an image whose only labels are that array.
  vtkNew<vtkImageData> only;
  only->SetDimensions(42, 42, 42);
  only->SetSpacing(0.05, 0.05, 0.05);
  only->SetOrigin(-1.025, -1.025, -1.025);
  only->GetCellData()->SetScalars(labels);
  Optimized reference(grid);
  reference.Filter->SetInputData(1, only);
  reference.Filter->SetSmoothing(false);
  reference.Update();
  ASSERT_EQ(reference.Messages->Errors, 0) << reference.Messages->LastError;
  EXPECT_EQ(misassigned(named.Output()), misassigned(reference.Output()));
  EXPECT_NE(misassigned(named.Output()), misassigned(scalars.Output()));

  Optimized missing(grid);
  missing.Filter->SetInputData(1, image);
  missing.Filter->SetLabelArrayName("NoSuchArray");
  missing.Update();
  EXPECT_EQ(missing.Messages->Errors, 1);
  EXPECT_NE(missing.Messages->LastError.find("NoSuchArray"), std::string::npos);
}

TEST(TetFlipOptimizer, SameOutputForAnyNumberOfThreads)
{
  auto grid = MakeGrid(1500, 8);
  vtkSmartPointer<vtkUnstructuredGrid> outputs[2];
  for (int threads : { 1, 2 })
  {
    Optimized run(grid);
    run.Filter->SetNumberOfThreads(threads);
    run.Update();
    ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
    outputs[threads - 1] = vtkSmartPointer<vtkUnstructuredGrid>::New();
    outputs[threads - 1]->DeepCopy(run.Output());
  }
  TetMesh a, b;
  std::vector<long long> la, lb;
  std::string error;
  ASSERT_TRUE(FromUnstructuredGrid(outputs[0], a, la, error)) << error;
  ASSERT_TRUE(FromUnstructuredGrid(outputs[1], b, lb, error)) << error;
  EXPECT_EQ(a.Points, b.Points);
  EXPECT_EQ(a.Tets, b.Tets);
  EXPECT_EQ(a.Material, b.Material);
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
  EXPECT_EQ(xmlDefault("WorkPerTet"), f->GetWorkPerTet());
  EXPECT_EQ(core.WorkPerTet, f->GetWorkPerTet());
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
  EXPECT_EQ(xmlDefault("SmoothCurveVertices"), f->GetSmoothCurveVertices());
  EXPECT_EQ(core.SmoothCurveVertices, f->GetSmoothCurveVertices());
  EXPECT_EQ(xmlDefault("MaximumNormalDeviation"), f->GetMaximumNormalDeviation());
  EXPECT_EQ(core.MaximumNormalDeviation, f->GetMaximumNormalDeviation());
  EXPECT_EQ(xmlDefault("NumberOfSmoothingPasses"), f->GetNumberOfSmoothingPasses());
  EXPECT_EQ(core.NumberOfSmoothingPasses, f->GetNumberOfSmoothingPasses());
  EXPECT_EQ(xmlDefault("BoundaryEnhancement"), f->GetBoundaryEnhancement());
  EXPECT_EQ(core.BoundaryEnhancement, f->GetBoundaryEnhancement());
  EXPECT_EQ(xmlDefault("FitSurface"), f->GetFitSurface());
  EXPECT_EQ(core.FitSurface, f->GetFitSurface());
  EXPECT_EQ(xmlDefault("BalanceVolumes"), f->GetBalanceVolumes());
  EXPECT_EQ(core.BalanceVolumes, f->GetBalanceVolumes());
  EXPECT_EQ(xmlDefault("SurfaceSmoothingScale"), f->GetSurfaceSmoothingScale());
  EXPECT_EQ(core.SurfaceSmoothingScale, f->GetSurfaceSmoothingScale());
  EXPECT_EQ(xmlDefault("BackgroundLabel"), f->GetBackgroundLabel());
  EXPECT_EQ(xmlDefault("UseIsoValue"), f->GetUseIsoValue());
  EXPECT_EQ(xmlDefault("IsoValue"), f->GetIsoValue());
  EXPECT_EQ(xmlDefault("RemoveBoundarySlivers"), f->GetRemoveBoundarySlivers());
  EXPECT_EQ(core.RemoveBoundarySlivers, f->GetRemoveBoundarySlivers());
  EXPECT_EQ(xmlDefault("BoundarySliverAngle"), f->GetBoundarySliverAngle());
  EXPECT_EQ(core.BoundarySliverAngle, f->GetBoundarySliverAngle());
  EXPECT_EQ(xmlDefault("NumberOfThreads"), f->GetNumberOfThreads());
  EXPECT_EQ(core.NumberOfThreads, f->GetNumberOfThreads());
  // The label array is picked from the image port's arrays; empty by default (the fallback).
  EXPECT_TRUE(std::regex_search(xml,
    std::regex("name=\"LabelArrayName\" command=\"SetLabelArrayName\"[^>]*default_values=\"\"")));
  EXPECT_TRUE(std::regex_search(xml,
    std::regex("<ArrayListDomain[^>]*input_domain_name=\"input_array\">\\s*<RequiredProperties>"
               "\\s*<Property name=\"Image\" function=\"Input\"/>")));
  std::ostringstream printed;
  f->Print(printed);
  for (const char* p : { "QualityMeasure",
         "TargetQuality",
         "MaximumNumberOfIterations",
         "WorkPerTet",
         "InteriorFlips",
         "BoundaryFlips",
         "CoplanarityTolerance",
         "MaximumRingSize",
         "Smoothing",
         "SmoothBoundaryVertices",
         "SmoothCurveVertices",
         "MaximumNormalDeviation",
         "NumberOfSmoothingPasses",
         "BoundaryEnhancement",
         "FitSurface",
         "BalanceVolumes",
         "SurfaceSmoothingScale",
         "UseIsoValue",
         "IsoValue",
         "BackgroundLabel",
         "LabelArrayName",
         "NumberOfThreads" })
  {
    EXPECT_NE(printed.str().find(p), std::string::npos) << p;
  }
  f->SetTargetQuality(500);
  EXPECT_EQ(f->GetTargetQuality(), 180.0);
  f->SetMaximumRingSize(1);
  EXPECT_EQ(f->GetMaximumRingSize(), 3);
  f->SetSurfaceSmoothingScale(10);
  EXPECT_EQ(f->GetSurfaceSmoothingScale(), 3.0);
}

TEST(TetFlipOptimizer, WorkBudgetGivesAWarningAndAValidMesh)
{
  auto grid = MakeGrid(3000, 3);
  Optimized run(grid);
  run.Filter->SetWorkPerTet(1.0);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  EXPECT_EQ(run.Messages->Warnings, 1);
  vtkUnstructuredGrid* out = run.Output();
  auto* reason = vtkStringArray::SafeDownCast(
    out->GetFieldData()->GetAbstractArray(ArrayNames::OptimizerStopReason));
  ASSERT_NE(reason, nullptr);
  EXPECT_EQ(reason->GetValue(0), "pass limit");
  auto* pops = vtkIdTypeArray::SafeDownCast(out->GetFieldData()->GetArray("OptimizerQueuePops"));
  ASSERT_NE(pops, nullptr);
  EXPECT_EQ(pops->GetValue(0), pops->GetValue(1));
  TetMesh mesh;
  std::vector<long long> labels;
  std::string error;
  ASSERT_TRUE(FromUnstructuredGrid(out, mesh, labels, error)) << error;
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
}

TEST(TetFlipOptimizer, OutputCarriesItsOwnImageAgreement)
{
  // Labels 5 (x < 0.3) and 9 over the cube; the mesh's materials split at x = 0.1.
  auto image = SplitImage();
  vtkDataArray* labels = image->GetPointData()->GetScalars();
  auto grid = MakeGrid(800, 4);
  // A stale figure from an earlier stage, as the dual leaves it.
  WriteLabelAgreement(MeshLabelAgreement(), {}, grid->GetFieldData());

  Optimized run(grid);
  run.Filter->SetInputData(1, image);
  run.Filter->SetSmoothing(false);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  TetMesh mesh;
  std::vector<long long> values;
  std::string error;
  ASSERT_TRUE(FromUnstructuredGrid(run.Output(), mesh, values, error));
  LabelGrid imageGrid;
  ASSERT_TRUE(ToLabelGrid(
    image, labels, vtkDataObject::FIELD_ASSOCIATION_POINTS, LabelConversion(), imageGrid, error));
  const MeshLabelAgreement expected = MeasureLabelAgreement(imageGrid, mesh, values, 1);
  vtkFieldData* field = run.Output()->GetFieldData();
  ASSERT_NE(field->GetArray(ArrayNames::Misclassification), nullptr);
  EXPECT_DOUBLE_EQ(
    field->GetArray(ArrayNames::Misclassification)->GetTuple1(0), expected.Misclassification);
  EXPECT_GT(expected.Misclassification, 0.0); // the mesh's split is not the image's
  EXPECT_DOUBLE_EQ(
    field->GetArray(ArrayNames::MedianVolumeError)->GetTuple1(0), expected.MedianVolumeError);
  ASSERT_EQ(field->GetArray(ArrayNames::LabelValue)->GetNumberOfTuples(), 2);
  EXPECT_EQ(field->GetArray(ArrayNames::LabelValue)->GetTuple1(1), 9);
  EXPECT_DOUBLE_EQ(
    field->GetArray(ArrayNames::LabelMeshVolume)->GetTuple1(1), expected.Labels[1].MeshVolume);
  // The enhancement moved the split towards the image's: fewer voxels on the wrong side than
  // the input mesh had.
  TetMesh inputMesh;
  ASSERT_TRUE(FromUnstructuredGrid(grid, inputMesh, values, error));
  EXPECT_LT(expected.Misclassification,
    MeasureLabelAgreement(imageGrid, inputMesh, values, 1).Misclassification);

  // Without the image the input's figures would describe another mesh: they are dropped.
  Optimized plain(grid);
  plain.Filter->SetSmoothing(false);
  plain.Update();
  EXPECT_EQ(plain.Output()->GetFieldData()->GetArray(ArrayNames::Misclassification), nullptr);
  EXPECT_EQ(plain.Output()->GetFieldData()->GetArray(ArrayNames::LabelValue), nullptr);
}

TEST(TetFlipOptimizer, ItsAgreementIsTheWholeImagesWhereItReadsTheDomainsBox)
{
  // The optimizer reads the image in the domain's box when the mesh lies in it (the cube mesh
  // in a cube domain of the same size), and the whole image when the mesh reaches beyond it
  // (the same mesh over a small domain): either way the output's figures are those of the
  // output mesh against the whole image, background voxels in tets included.
  for (const double half : { 1.0, 0.3 })
  {
    auto image = LabelImage(81, -2, half); // [-2, 2]^3
    auto grid = MakeGrid(600, 3);
    Optimized run(grid);
    run.Filter->SetInputData(1, image);
    run.Filter->SetSmoothing(false);
    run.Update();
    ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
    TetMesh mesh;
    std::vector<long long> values;
    std::string error;
    ASSERT_TRUE(FromUnstructuredGrid(run.Output(), mesh, values, error)) << error;
    EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
    LabelGrid whole;
    ASSERT_TRUE(ToLabelGrid(image,
      image->GetPointData()->GetScalars(),
      vtkDataObject::FIELD_ASSOCIATION_POINTS,
      LabelConversion(),
      whole,
      error));
    const MeshLabelAgreement expected = MeasureLabelAgreement(whole, mesh, values, 1);
    vtkFieldData* field = run.Output()->GetFieldData();
    ASSERT_NE(field->GetArray(ArrayNames::BackgroundFraction), nullptr);
    EXPECT_DOUBLE_EQ(
      field->GetArray(ArrayNames::BackgroundFraction)->GetTuple1(0), expected.BackgroundFraction)
      << "half-width " << half;
    EXPECT_DOUBLE_EQ(
      field->GetArray(ArrayNames::Misclassification)->GetTuple1(0), expected.Misclassification);
    if (half < 1)
    {
      EXPECT_GT(expected.BackgroundFraction, 1.0); // the cube holds far more background
    }
  }
}
