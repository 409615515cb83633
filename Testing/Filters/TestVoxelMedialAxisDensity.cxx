// vtkVoxelMedialAxisDensity through its VTK interface: arrays, geometry, bad input, progress,
// abort, defaults, and the chain into vtkDiscreteCVDClustering.
#include "vtkDiscreteCVDClustering.h"
#include "vtkVoxelMedialAxisDensity.h"

#include "Common/ArrayNames.h"
#include "Density/MedialAxisDensity.h"
#include "TestHelpers.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkMatrix3x3.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <regex>
#include <sstream>

using namespace voxeltet;
using voxeltet::testing::MakeImage;
using voxeltet::testing::MessageCatcher;

namespace
{
struct DensityRun
{
  vtkNew<vtkVoxelMedialAxisDensity> Filter;
  vtkNew<MessageCatcher> Messages;
  explicit DensityRun(vtkImageData* image)
  {
    this->Messages->Watch(this->Filter);
    this->Filter->SetInputData(image);
    this->Filter->OutputFeatureArraysOn(); // the tests look at every array
  }
  vtkImageData* Output()
  {
    return vtkImageData::SafeDownCast(this->Filter->GetOutputDataObject(0));
  }
  void Update() { this->Filter->Update(); }
};

/// The label array moved from point data to cell data (one voxel per cell).
vtkSmartPointer<vtkImageData> CellImage(const LabelGrid& grid)
{
  auto points = MakeImage(grid);
  auto image = vtkSmartPointer<vtkImageData>::New();
  const auto& d = grid.Geometry.Dims;
  image->SetDimensions(d[0] + 1, d[1] + 1, d[2] + 1);
  image->SetSpacing(grid.Geometry.Spacing.data());
  image->SetOrigin(grid.Geometry.Origin.data());
  image->GetCellData()->SetScalars(points->GetPointData()->GetScalars());
  return image;
}

void ExpectEmptyWithError(DensityRun& run)
{
  EXPECT_GE(run.Messages->Errors, 1);
  EXPECT_EQ(run.Output()->GetNumberOfPoints(), 0);
}
} // namespace

TEST(VoxelMedialAxisDensity, KeepsTheLabelsAndWritesTheFiveArrays)
{
  const LabelGrid grid = MakeVolume("dumbbell", 24);
  auto image = MakeImage(grid);
  DensityRun run(image);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  vtkPointData* pd = run.Output()->GetPointData();
  ASSERT_NE(pd->GetArray("Labels"), nullptr);
  const vtkIdType n = image->GetNumberOfPoints();
  for (const char* name :
    { ArrayNames::Distance, ArrayNames::LocalFeatureSize, ArrayNames::Size, ArrayNames::Density })
  {
    ASSERT_TRUE(vtkFloatArray::SafeDownCast(pd->GetArray(name))) << name;
    EXPECT_EQ(pd->GetArray(name)->GetNumberOfTuples(), n) << name;
  }
  auto* medial = vtkUnsignedCharArray::SafeDownCast(pd->GetArray(ArrayNames::MedialAxis));
  ASSERT_TRUE(medial);
  EXPECT_EQ(medial->GetNumberOfTuples(), n);
  EXPECT_GT(run.Filter->GetLastNumberOfMedialVoxels(), 0);
  // The filter writes what the core computes.
  Progress silent;
  const MedialAxisDensityResult core = MedialAxisDensity({}).Run(grid, {}, silent);
  vtkDataArray* density = pd->GetArray(ArrayNames::Density);
  for (vtkIdType p = 0; p < n; ++p)
  {
    ASSERT_EQ(density->GetComponent(p, 0), core.Density[p]);
    ASSERT_EQ(medial->GetValue(p), core.MedialAxis[p]);
  }
}

// By default only Density is added to the labels (the clustering reads nothing else), the same
// values as with the feature arrays, cropped or not.
TEST(VoxelMedialAxisDensity, WithoutFeatureArraysTheOutputHasTheDensityOnly)
{
  auto image = MakeImage("dumbbell", 24);
  for (const bool crop : { true, false })
  {
    DensityRun all(image), density(image);
    all.Filter->SetCropToDomain(crop);
    density.Filter->SetCropToDomain(crop);
    density.Filter->OutputFeatureArraysOff();
    all.Update();
    density.Update();
    ASSERT_EQ(density.Messages->Errors, 0) << density.Messages->LastError;
    vtkPointData* pd = density.Output()->GetPointData();
    EXPECT_EQ(pd->GetNumberOfArrays(), 2);
    ASSERT_NE(pd->GetArray("Labels"), nullptr);
    for (const char* name : { ArrayNames::Distance,
           ArrayNames::MedialAxis,
           ArrayNames::LocalFeatureSize,
           ArrayNames::Size })
    {
      EXPECT_EQ(pd->GetArray(name), nullptr) << name;
      EXPECT_NE(all.Output()->GetPointData()->GetArray(name), nullptr) << name;
    }
    vtkDataArray* a = all.Output()->GetPointData()->GetArray(ArrayNames::Density);
    vtkDataArray* b = pd->GetArray(ArrayNames::Density);
    ASSERT_NE(b, nullptr);
    ASSERT_EQ(a->GetNumberOfTuples(), b->GetNumberOfTuples());
    for (vtkIdType p = 0; p < a->GetNumberOfTuples(); ++p)
    {
      ASSERT_EQ(a->GetComponent(p, 0), b->GetComponent(p, 0)) << p;
    }
    EXPECT_EQ(
      density.Filter->GetLastNumberOfMedialVoxels(), all.Filter->GetLastNumberOfMedialVoxels());
  }
}

// The output arrays take over the core's vectors without a copy: they must outlive the
// filter and its output, survive a re-execution, and grow (VTK reallocates and releases the
// held vector) like any array.
TEST(VoxelMedialAxisDensity, OutputArraysOwnTheirValues)
{
  const LabelGrid grid = MakeVolume("dumbbell", 20);
  Progress silent;
  const MedialAxisDensityResult core = MedialAxisDensity({}).Run(grid, {}, silent);
  vtkSmartPointer<vtkFloatArray> density;
  vtkSmartPointer<vtkUnsignedCharArray> medial;
  {
    auto image = MakeImage(grid);
    DensityRun run(image);
    run.Update();
    ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
    density =
      vtkFloatArray::SafeDownCast(run.Output()->GetPointData()->GetArray(ArrayNames::Density));
    medial = vtkUnsignedCharArray::SafeDownCast(
      run.Output()->GetPointData()->GetArray(ArrayNames::MedialAxis));
    ASSERT_TRUE(density && medial);
    run.Filter->Modified();
    run.Update(); // the first output's arrays are released by the output, not by us
    ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  }
  const vtkIdType n = static_cast<vtkIdType>(core.Density.size());
  ASSERT_EQ(density->GetNumberOfValues(), n);
  for (vtkIdType p = 0; p < n; ++p)
  {
    ASSERT_EQ(density->GetValue(p), core.Density[p]);
    ASSERT_EQ(medial->GetValue(p), core.MedialAxis[p]);
  }
  density->InsertNextValue(1.5f); // reallocates: the held vector goes, the values stay
  medial->InsertNextValue(1);
  ASSERT_EQ(density->GetNumberOfValues(), n + 1);
  EXPECT_EQ(density->GetValue(n), 1.5f);
  for (vtkIdType p = 0; p < n; ++p)
  {
    ASSERT_EQ(density->GetValue(p), core.Density[p]);
    ASSERT_EQ(medial->GetValue(p), core.MedialAxis[p]);
  }
}

TEST(VoxelMedialAxisDensity, CellDataLabelsGiveCellDataArrays)
{
  auto image = CellImage(MakeVolume("sphere", 16));
  DensityRun run(image);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  vtkCellData* cd = run.Output()->GetCellData();
  ASSERT_NE(cd->GetArray(ArrayNames::Density), nullptr);
  EXPECT_EQ(cd->GetArray(ArrayNames::Density)->GetNumberOfTuples(), image->GetNumberOfCells());
  EXPECT_EQ(run.Output()->GetPointData()->GetArray(ArrayNames::Density), nullptr);
}

TEST(VoxelMedialAxisDensity, DistancesAreInPhysicalUnitsAndGeometryIsKept)
{
  LabelGrid grid = MakeVolume("torus", 20);
  auto unit = MakeImage(grid);
  grid.Geometry.Spacing = {
    2.0 * grid.Geometry.Spacing[0], 3.0 * grid.Geometry.Spacing[1], 0.5 * grid.Geometry.Spacing[2]
  };
  grid.Geometry.Origin = { 5, -7, 11 };
  grid.Geometry.Direction = { 0, -1, 0, 1, 0, 0, 0, 0, 1 };
  auto stretched = MakeImage(grid);
  DensityRun a(unit), b(stretched);
  a.Update();
  b.Update();
  ASSERT_EQ(b.Messages->Errors, 0) << b.Messages->LastError;
  vtkImageData* out = b.Output();
  EXPECT_DOUBLE_EQ(out->GetSpacing()[1], grid.Geometry.Spacing[1]);
  EXPECT_DOUBLE_EQ(out->GetOrigin()[2], 11.0);
  EXPECT_DOUBLE_EQ(out->GetDirectionMatrix()->GetElement(0, 1), -1.0);
  // A domain voxel next to the background along x is within half an x spacing of that face;
  // the nearest of all is half the smallest spacing away (physical units, not voxels).
  vtkDataArray* d1 = a.Output()->GetPointData()->GetArray(ArrayNames::Distance);
  vtkDataArray* d2 = out->GetPointData()->GetArray(ArrayNames::Distance);
  const auto& g = grid.Geometry;
  int checked = 0;
  double nearest = 1e300;
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 1; i < g.Dims[0]; ++i)
      {
        const std::size_t p = g.Index(i, j, k);
        if (grid.Material[p] == Outside)
        {
          continue;
        }
        nearest = std::min(nearest, d2->GetComponent(p, 0));
        if (grid.Material[p - 1] == Outside)
        {
          EXPECT_LE(d2->GetComponent(p, 0), 0.5 * g.Spacing[0] + 1e-5);
          EXPECT_LE(d1->GetComponent(p, 0), 0.5 * unit->GetSpacing()[0] + 1e-5);
          ++checked;
        }
      }
  EXPECT_GT(checked, 4);
  EXPECT_NEAR(nearest, 0.5 * g.Spacing[2], 1e-5);
}

TEST(VoxelMedialAxisDensity, UserDensityMultipliesIn)
{
  auto image = MakeImage("sphere", 16);
  vtkNew<vtkFloatArray> painted;
  painted->SetName("Painted");
  painted->SetNumberOfValues(image->GetNumberOfPoints());
  for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p)
  {
    painted->SetValue(p, p % 2 ? 3.0f : 1.0f);
  }
  image->GetPointData()->AddArray(painted);
  DensityRun plain(image), weighted(image);
  weighted.Filter->SetUserDensityArrayName("Painted");
  plain.Update();
  weighted.Update();
  ASSERT_EQ(weighted.Messages->Errors, 0) << weighted.Messages->LastError;
  vtkDataArray* a = plain.Output()->GetPointData()->GetArray(ArrayNames::Density);
  vtkDataArray* b = weighted.Output()->GetPointData()->GetArray(ArrayNames::Density);
  double ratio = 0;
  for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p)
  {
    if (a->GetComponent(p, 0) > 0)
    {
      const double r = b->GetComponent(p, 0) / (painted->GetValue(p) * a->GetComponent(p, 0));
      ratio = ratio == 0 ? r : ratio;
      EXPECT_NEAR(r, ratio, 1e-5 * ratio);
    }
  }
  EXPECT_GT(ratio, 0);

  DensityRun missing(image);
  missing.Filter->SetUserDensityArrayName("NoSuchArray");
  missing.Update();
  ExpectEmptyWithError(missing);
  painted->SetValue(3, -1.0f);
  DensityRun negative(image);
  negative.Filter->SetUserDensityArrayName("Painted");
  negative.Update();
  ExpectEmptyWithError(negative);
}

TEST(VoxelMedialAxisDensity, BadInputIsAnErrorWithEmptyOutput)
{
  LabelGrid background;
  background.Geometry.Dims = { 5, 4, 3 };
  const std::vector<int> zeros(60, 0);
  background.SetFromLabels(zeros.data(), 0);
  DensityRun empty(MakeImage(background));
  empty.Update();
  ExpectEmptyWithError(empty);

  auto sphere = MakeImage("sphere", 12);
  DensityRun flat(sphere);
  flat.Filter->SetGradation(0.0);
  flat.Update();
  ExpectEmptyWithError(flat);
  DensityRun negative(sphere);
  negative.Filter->SetGradation(-3.0); // clamped to 0: still an error
  negative.Update();
  ExpectEmptyWithError(negative);

  DensityRun inverted(sphere);
  inverted.Filter->SetMinimumSize(10.0);
  inverted.Filter->SetMaximumSize(5.0);
  inverted.Update();
  ExpectEmptyWithError(inverted);
  EXPECT_NE(inverted.Messages->LastError.find("MinimumSize"), std::string::npos);

  auto grey = vtkSmartPointer<vtkImageData>::New();
  grey->SetDimensions(6, 6, 6);
  vtkNew<vtkFloatArray> values;
  values->SetName("Grey");
  values->SetNumberOfValues(216);
  for (vtkIdType p = 0; p < 216; ++p)
  {
    values->SetValue(p, p % 7 == 0 ? 1.0f : 0.0f);
  }
  grey->GetPointData()->SetScalars(values);
  DensityRun floating(grey);
  floating.Update();
  ExpectEmptyWithError(floating);
  DensityRun iso(grey);
  iso.Filter->UseIsoValueOn();
  iso.Update();
  EXPECT_EQ(iso.Messages->Errors, 0) << iso.Messages->LastError;
}

TEST(VoxelMedialAxisDensity, NoBoundaryWarnsAndGivesAUniformDensity)
{
  LabelGrid full;
  full.Geometry.Dims = { 5, 4, 3 };
  const std::vector<int> ones(60, 4);
  full.SetFromLabels(ones.data(), 0);
  DensityRun run(MakeImage(full));
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0);
  EXPECT_EQ(run.Messages->Warnings, 1);
  vtkDataArray* density = run.Output()->GetPointData()->GetArray(ArrayNames::Density);
  vtkDataArray* distance = run.Output()->GetPointData()->GetArray(ArrayNames::Distance);
  ASSERT_TRUE(density && distance);
  for (vtkIdType p = 0; p < 60; ++p)
  {
    EXPECT_EQ(density->GetComponent(p, 0), density->GetComponent(0, 0));
    EXPECT_EQ(distance->GetComponent(p, 0), -1.0);
  }
}

TEST(VoxelMedialAxisDensity, ProgressReachesOneAndAbortGivesEmptyOutput)
{
  auto image = MakeImage("sphere", 20);
  DensityRun run(image);
  vtkNew<voxeltet::testing::ProgressCounter> progress;
  run.Filter->AddObserver(vtkCommand::ProgressEvent, progress);
  run.Update();
  EXPECT_GT(progress->Events, 2);
  EXPECT_DOUBLE_EQ(progress->Max, 1.0);

  DensityRun aborted(image);
  vtkNew<voxeltet::testing::AbortOnProgress> stopper;
  aborted.Filter->AddObserver(vtkCommand::ProgressEvent, stopper);
  aborted.Update();
  EXPECT_EQ(aborted.Output()->GetNumberOfPoints(), 0);
  EXPECT_EQ(aborted.Messages->Errors, 0);
}

TEST(VoxelMedialAxisDensity, FeedsTheClusteringWhichUsesTheDensity)
{
  auto image = MakeImage("dumbbell", 24);
  vtkNew<vtkVoxelMedialAxisDensity> density;
  density->SetInputData(image);
  vtkNew<vtkDiscreteCVDClustering> clustering;
  clustering->SetInputConnection(density->GetOutputPort());
  clustering->SetNumberOfClusters(40);
  vtkNew<MessageCatcher> messages;
  messages->Watch(clustering);
  clustering->Update();
  EXPECT_EQ(messages->Errors, 0) << messages->LastError;
  auto* out = vtkImageData::SafeDownCast(clustering->GetOutputDataObject(0));
  ASSERT_NE(out->GetPointData()->GetArray(ArrayNames::ClusterId), nullptr);
  EXPECT_NE(out->GetPointData()->GetArray(ArrayNames::Density), nullptr);
}

TEST(VoxelMedialAxisDensity, DefaultsAgreeWithThePluginXmlAndTheCore)
{
  std::ifstream file(VOXELTET_PLUGIN_DIR "/VoxelMedialAxisDensity.xml");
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
  vtkNew<vtkVoxelMedialAxisDensity> f;
  const MedialAxisDensityParameters core;
  EXPECT_EQ(xmlDefault("Gradation"), f->GetGradation());
  EXPECT_EQ(xmlDefault("MinimumSize"), f->GetMinimumSize());
  EXPECT_EQ(xmlDefault("MaximumSize"), f->GetMaximumSize());
  EXPECT_EQ(xmlDefault("Uniform"), f->GetUniform());
  EXPECT_EQ(xmlDefault("MedialAxisPruning"), f->GetMedialAxisPruning());
  EXPECT_EQ(xmlDefault("NumberOfVertices"), f->GetNumberOfVertices());
  EXPECT_EQ(xmlDefault("BackgroundLabel"), f->GetBackgroundLabel());
  EXPECT_EQ(xmlDefault("UseIsoValue"), f->GetUseIsoValue());
  EXPECT_EQ(xmlDefault("IsoValue"), f->GetIsoValue());
  EXPECT_EQ(xmlDefault("NumberOfThreads"), f->GetNumberOfThreads());
  EXPECT_EQ(xmlDefault("OutputFeatureArrays"), f->GetOutputFeatureArrays());
  EXPECT_FALSE(f->GetOutputFeatureArrays());
  EXPECT_NE(xml.find("name=\"UserDensityArrayName\""), std::string::npos);
  EXPECT_NE(xml.find("ShowInMenu category=\"VoxelTet\""), std::string::npos);
  EXPECT_EQ(core.Gradation, f->GetGradation());
  EXPECT_EQ(core.MinimumSize, f->GetMinimumSize());
  EXPECT_EQ(core.MaximumSize, f->GetMaximumSize());
  EXPECT_EQ(core.Uniform, f->GetUniform());
  EXPECT_EQ(core.MedialAxisPruning, f->GetMedialAxisPruning());
  EXPECT_EQ(core.NumberOfVertices, f->GetNumberOfVertices());
  EXPECT_EQ(core.NumberOfThreads, f->GetNumberOfThreads());
  std::ostringstream printed;
  f->Print(printed);
  for (const char* p : { "Gradation",
         "MinimumSize",
         "MaximumSize",
         "Uniform",
         "MedialAxisPruning",
         "NumberOfVertices",
         "UserDensityArrayName",
         "BackgroundLabel",
         "UseIsoValue",
         "IsoValue",
         "NumberOfThreads",
         "OutputFeatureArrays" })
  {
    EXPECT_NE(printed.str().find(p), std::string::npos) << p;
  }
}
