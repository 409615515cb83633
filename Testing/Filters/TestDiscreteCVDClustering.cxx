// vtkDiscreteCVDClustering through its VTK interface: arrays, geometry, bad input, progress, abort.
#include "vtkDiscreteCVDClustering.h"
#include "vtkVoxelMedialAxisDensity.h"

#include "Adapters/ClusteringAdapter.h"
#include "Clustering/DiscreteCVD.h"
#include "Common/ArrayNames.h"
#include "TestHelpers.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDemandDrivenPipeline.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkFloatArray.h>
#include <vtkImageData.h>
#include <vtkLongLongArray.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkSmartPointer.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <regex>
#include <set>
#include <sstream>
#include <vector>

using namespace voxeltet;
using voxeltet::testing::MakeImage;
using voxeltet::testing::MessageCatcher;

namespace
{
struct Clustered
{
  vtkNew<vtkDiscreteCVDClustering> Filter;
  vtkNew<MessageCatcher> Messages;
  explicit Clustered(vtkImageData* image, int clusters = 50)
  {
    this->Messages->Watch(this->Filter);
    this->Filter->SetInputData(image);
    this->Filter->SetNumberOfClusters(clusters);
  }
  vtkImageData* Image() { return vtkImageData::SafeDownCast(this->Filter->GetOutputDataObject(0)); }
  vtkPolyData* Sites() { return vtkPolyData::SafeDownCast(this->Filter->GetOutputDataObject(1)); }
  void Update() { this->Filter->Update(); }
};
} // namespace

TEST(DiscreteCVDClustering, WritesClusterIdsAndSites)
{
  auto image = MakeImage("two-materials", 24);
  Clustered run(image, 60);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  vtkDataArray* ids = run.Image()->GetPointData()->GetArray(ArrayNames::ClusterId);
  ASSERT_NE(ids, nullptr);
  ASSERT_NE(run.Image()->GetPointData()->GetArray("Labels"), nullptr) << "labels are kept";
  std::set<int> distinct;
  for (vtkIdType p = 0; p < ids->GetNumberOfTuples(); ++p)
  {
    const int id = static_cast<int>(ids->GetTuple1(p));
    const int label = static_cast<int>(image->GetPointData()->GetScalars()->GetTuple1(p));
    EXPECT_EQ(id < 0, label == 0);
    if (id >= 0)
    {
      distinct.insert(id);
    }
  }
  EXPECT_EQ(distinct.size(), 60u);
  EXPECT_EQ(run.Sites()->GetNumberOfPoints(), 60);
  EXPECT_EQ(run.Sites()->GetNumberOfVerts(), 60);
  for (const char* name : { ArrayNames::SiteClass, ArrayNames::SiteLabels, ArrayNames::SiteEnergy })
  {
    EXPECT_NE(run.Sites()->GetPointData()->GetArray(name), nullptr) << name;
  }
  vtkFieldData* field = run.Image()->GetFieldData();
  ASSERT_NE(field->GetArray(ArrayNames::SitePosition), nullptr);
  EXPECT_EQ(field->GetArray(ArrayNames::SitePosition)->GetNumberOfTuples(), 60);
  // The per-level report: its last line is the input grid's level with the passes reported.
  const std::string report = run.Filter->GetLastLevelReport();
  const std::string level0 = "clustering level 0: 24x24x24 grid, ";
  ASSERT_NE(report.find(level0), std::string::npos) << report;
  EXPECT_NE(report.find(" " + std::to_string(run.Filter->GetLastNumberOfPasses()) + " passes",
              report.find(level0)),
    std::string::npos)
    << report;
}

TEST(DiscreteCVDClustering, CellDataLabelsGiveCellDataClusters)
{
  auto points = MakeImage("sphere", 16);
  vtkNew<vtkImageData> cells;
  cells->SetDimensions(17, 17, 17);
  cells->SetSpacing(points->GetSpacing());
  cells->SetOrigin(points->GetOrigin());
  cells->GetCellData()->SetScalars(points->GetPointData()->GetScalars());
  Clustered run(cells, 20);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  EXPECT_NE(run.Image()->GetCellData()->GetArray(ArrayNames::ClusterId), nullptr);
  EXPECT_EQ(run.Sites()->GetNumberOfPoints(), 20);
}

TEST(DiscreteCVDClustering, SitesAreInWorldCoordinates)
{
  // Anisotropic spacing, an origin and a 90-degree rotation about z.
  LabelGrid grid = MakeVolume("anisotropic", 24);
  grid.Geometry.Origin = { 1000.0, -500.0, 20.0 };
  grid.Geometry.Direction = { 0, -1, 0, 1, 0, 0, 0, 0, 1 };
  auto image = MakeImage(grid);
  Clustered run(image, 40);
  run.Update();
  ASSERT_EQ(run.Sites()->GetNumberOfPoints(), 40);
  double bounds[6];
  run.Sites()->GetBounds(bounds);
  // The ball of radius 100 around the image centre, mapped to the world frame.
  const double h = 0.5 * (grid.Geometry.Dims[0] - 1) * grid.Geometry.Spacing[0];
  const Vec3 centre =
    grid.Geometry.ToWorld({ h, h, 0.5 * (grid.Geometry.Dims[2] - 1) * grid.Geometry.Spacing[2] });
  // Sites lie on the voxel faces of the domain: up to half a voxel beyond the centres, where the
  // ball meets the image's sides (junction curves of the ball's surface and the image border).
  const double reach =
    101.0 +
    0.5 *
      std::max({ grid.Geometry.Spacing[0], grid.Geometry.Spacing[1], grid.Geometry.Spacing[2] });
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_GT(bounds[2 * a], centre[a] - reach) << a;
    EXPECT_LT(bounds[2 * a + 1], centre[a] + reach) << a;
    EXPECT_GT(bounds[2 * a + 1] - bounds[2 * a], 100.0) << "sites spread over the ball " << a;
  }
}

TEST(DiscreteCVDClustering, SameSeedSameClusters)
{
  auto image = MakeImage("torus", 24);
  Clustered a(image, 30), b(image, 30);
  b.Filter->SetNumberOfThreads(1);
  a.Update();
  b.Update();
  vtkDataArray* ia = a.Image()->GetPointData()->GetArray(ArrayNames::ClusterId);
  vtkDataArray* ib = b.Image()->GetPointData()->GetArray(ArrayNames::ClusterId);
  ASSERT_TRUE(ia && ib);
  for (vtkIdType p = 0; p < ia->GetNumberOfTuples(); ++p)
  {
    ASSERT_EQ(ia->GetTuple1(p), ib->GetTuple1(p)) << p;
  }
}

TEST(DiscreteCVDClustering, FloatImageNeedsAnIsoValue)
{
  auto image = MakeImage("sphere", 12);
  vtkNew<vtkFloatArray> grey;
  grey->SetName("Grey");
  grey->SetNumberOfValues(image->GetNumberOfPoints());
  for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p)
  {
    grey->SetValue(
      p, 100.0f * static_cast<float>(image->GetPointData()->GetScalars()->GetTuple1(p)));
  }
  image->GetPointData()->SetScalars(grey);
  Clustered bad(image, 10);
  bad.Update();
  EXPECT_EQ(bad.Messages->Errors, 1);
  EXPECT_NE(bad.Messages->LastError.find("iso-value"), std::string::npos)
    << bad.Messages->LastError;
  EXPECT_EQ(bad.Sites()->GetNumberOfPoints(), 0);

  Clustered good(image, 10);
  good.Filter->UseIsoValueOn();
  good.Filter->SetIsoValue(50.0);
  good.Update();
  EXPECT_EQ(good.Messages->Errors, 0) << good.Messages->LastError;
  EXPECT_EQ(good.Sites()->GetNumberOfPoints(), 10);
}

TEST(DiscreteCVDClustering, EmptyDomainIsAnError)
{
  LabelGrid grid = MakeVolume("sphere", 8);
  std::fill(grid.Material.begin(), grid.Material.end(), Outside);
  auto image = MakeImage(grid);
  Clustered run(image, 10);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 1);
  EXPECT_EQ(run.Sites()->GetNumberOfPoints(), 0);
}

TEST(DiscreteCVDClustering, MissingLabelArrayIsAnError)
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(4, 4, 4);
  Clustered run(image, 10);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 1);
  EXPECT_NE(run.Messages->LastError.find("label array"), std::string::npos);
}

TEST(DiscreteCVDClustering, BudgetIsClampedToTheVoxelCount)
{
  auto image = MakeImage("sphere", 8);
  const int voxels = static_cast<int>(MakeVolume("sphere", 8).NumberOfDomainVoxels());
  Clustered run(image, voxels + 1000);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  EXPECT_EQ(run.Messages->Warnings, 1);
  EXPECT_EQ(run.Sites()->GetNumberOfPoints(), voxels);
  run.Filter->SetNumberOfClusters(0);
  EXPECT_EQ(run.Filter->GetNumberOfClusters(), 1) << "N = 0 is clamped to 1";
}

TEST(DiscreteCVDClustering, DensityArrayIsCheckedAndUsed)
{
  auto image = MakeImage("sphere", 16);
  vtkNew<vtkDoubleArray> density;
  density->SetName("Painted");
  density->SetNumberOfValues(image->GetNumberOfPoints());
  density->FillValue(1.0);
  image->GetPointData()->AddArray(density);

  Clustered missing(image, 10);
  missing.Filter->SetDensityArrayName("NoSuchArray");
  missing.Update();
  EXPECT_EQ(missing.Messages->Errors, 1);
  EXPECT_NE(missing.Messages->LastError.find("NoSuchArray"), std::string::npos);

  for (double bad : { std::numeric_limits<double>::quiet_NaN(), -1.0 })
  {
    density->SetValue(7, bad);
    Clustered run(image, 10);
    run.Filter->SetDensityArrayName("Painted");
    run.Update();
    EXPECT_EQ(run.Messages->Errors, 1) << bad;
    EXPECT_EQ(run.Sites()->GetNumberOfPoints(), 0);
  }
  density->SetValue(7, 1.0);
  Clustered good(image, 10);
  good.Filter->SetDensityArrayName("Painted");
  good.Update();
  EXPECT_EQ(good.Messages->Errors, 0) << good.Messages->LastError;
  EXPECT_EQ(good.Sites()->GetNumberOfPoints(), 10);
}

TEST(DiscreteCVDClustering, ProgressReachesOneAndAbortGivesEmptyOutput)
{
  auto image = MakeImage("sphere", 20);
  Clustered run(image, 50);
  vtkNew<voxeltet::testing::ProgressCounter> progress;
  run.Filter->AddObserver(vtkCommand::ProgressEvent, progress);
  run.Update();
  EXPECT_GT(progress->Events, 2);
  EXPECT_DOUBLE_EQ(progress->Max, 1.0);

  // The executive clears AbortExecute when a run starts: abort from a progress observer.
  Clustered aborted(image, 50);
  vtkNew<voxeltet::testing::AbortOnProgress> stopper;
  aborted.Filter->AddObserver(vtkCommand::ProgressEvent, stopper);
  aborted.Update();
  EXPECT_EQ(aborted.Sites()->GetNumberOfPoints(), 0);
  EXPECT_EQ(aborted.Messages->Errors, 0);
}

TEST(DiscreteCVDClustering, DefaultsAgreeWithThePluginXml)
{
  std::ifstream file(VOXELTET_PLUGIN_DIR "/DiscreteCVDClustering.xml");
  ASSERT_TRUE(file.good());
  std::stringstream text;
  text << file.rdbuf();
  const std::string xml = text.str();
  auto xmlDefault = [&xml](const std::string& property)
  {
    const std::regex re("name=\"" + property + "\"[^>]*default_values=\"([^\"]*)\"");
    std::smatch m;
    return std::regex_search(xml, m, re) ? m[1].str() : std::string("<missing>");
  };
  vtkNew<vtkDiscreteCVDClustering> f;
  EXPECT_EQ(xmlDefault("NumberOfClusters"), std::to_string(f->GetNumberOfClusters()));
  EXPECT_EQ(xmlDefault("MaximumNumberOfPasses"), std::to_string(f->GetMaximumNumberOfPasses()));
  EXPECT_EQ(xmlDefault("Seed"), std::to_string(f->GetSeed()));
  EXPECT_EQ(xmlDefault("ConstrainBoundarySites"), std::to_string(f->GetConstrainBoundarySites()));
  EXPECT_EQ(xmlDefault("KeepAllComponents"), std::to_string(f->GetKeepAllComponents()));
  EXPECT_EQ(xmlDefault("BackgroundLabel"), std::to_string(f->GetBackgroundLabel()));
  EXPECT_EQ(xmlDefault("NumberOfThreads"), std::to_string(f->GetNumberOfThreads()));
  EXPECT_EQ(std::stod(xmlDefault("IsoValue")), f->GetIsoValue());
  EXPECT_EQ(std::stod(xmlDefault("EnergyTolerance")), f->GetEnergyTolerance());
  EXPECT_EQ(std::stod(xmlDefault("SiteTolerance")), f->GetSiteTolerance());
  EXPECT_EQ(std::stod(xmlDefault("JunctionClusterFraction")), f->GetJunctionClusterFraction());
  voxeltet::ClusteringParameters core;
  EXPECT_EQ(core.NumberOfClusters, f->GetNumberOfClusters());
  EXPECT_EQ(core.MaximumNumberOfPasses, f->GetMaximumNumberOfPasses());
  EXPECT_EQ(core.EnergyTolerance, f->GetEnergyTolerance());
  EXPECT_EQ(core.SiteTolerance, f->GetSiteTolerance());
  EXPECT_EQ(core.JunctionClusterFraction, f->GetJunctionClusterFraction());
  EXPECT_EQ(core.ConstrainBoundarySites, f->GetConstrainBoundarySites());
  EXPECT_EQ(core.KeepAllComponents, f->GetKeepAllComponents());
  std::ostringstream printed;
  f->Print(printed);
  for (const char* p : { "NumberOfClusters",
         "MaximumNumberOfPasses",
         "EnergyTolerance",
         "SiteTolerance",
         "JunctionClusterFraction",
         "Seed",
         "ConstrainBoundarySites",
         "KeepAllComponents",
         "BackgroundLabel",
         "UseIsoValue",
         "IsoValue",
         "DensityArrayName",
         "NumberOfThreads" })
  {
    EXPECT_NE(printed.str().find(p), std::string::npos) << p;
  }
}

TEST(DiscreteCVDClustering, HugeLabelsRoundTripThroughTheClusteredImage)
{
  // 64-bit labels beyond the int range, and a non-zero background.
  LabelGrid grid = MakeVolume("two-materials", 20);
  auto image = MakeImage(grid);
  vtkNew<vtkLongLongArray> big;
  big->SetName("BigLabels");
  big->SetNumberOfValues(image->GetNumberOfPoints());
  const long long values[3] = { -7, 5000000000LL, 9000000000LL }; // background, object 1, 2
  for (vtkIdType p = 0; p < image->GetNumberOfPoints(); ++p)
  {
    big->SetValue(p, values[static_cast<int>(image->GetPointData()->GetScalars()->GetTuple1(p))]);
  }
  image->GetPointData()->SetScalars(big);
  Clustered run(image, 40);
  run.Filter->SetBackgroundLabel(-7);
  run.Update();
  ASSERT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;

  LabelGrid back;
  std::vector<std::int32_t> ids;
  std::vector<ClusterSite> sites;
  std::string error;
  ASSERT_TRUE(ReadClustering(run.Image(), nullptr, back, ids, sites, error)) << error;
  EXPECT_EQ(back.LabelValues, (std::vector<long long>{ 5000000000LL, 9000000000LL }));
  EXPECT_EQ(back.Material, grid.Material);
  ASSERT_EQ(sites.size(), 40u);
  std::set<std::int32_t> seen;
  for (const ClusterSite& s : sites)
  {
    for (std::int32_t m : s.Materials)
    {
      seen.insert(m);
    }
  }
  EXPECT_TRUE(seen.count(Outside) && seen.count(0) && seen.count(1)) << "every label appears";
  // The same sites read from the poly data port.
  std::vector<ClusterSite> fromPolyData;
  ASSERT_TRUE(ReadClustering(run.Image(), run.Sites(), back, ids, fromPolyData, error)) << error;
  ASSERT_EQ(fromPolyData.size(), sites.size());
  for (std::size_t i = 0; i < sites.size(); ++i)
  {
    EXPECT_EQ(fromPolyData[i].Position, sites[i].Position);
    EXPECT_EQ(fromPolyData[i].Materials, sites[i].Materials);
  }
}

TEST(DiscreteCVDClustering, SmallComponentsAreNamedOrKeptOnRequest)
{
  // A ball and 4 one-voxel specks at N = 20: the specks are left out (ClusterId -1) with one
  // warning; KeepAllComponents gives each its own cluster (of the 20), without a warning.
  auto image = MakeImage("sphere", 24);
  vtkDataArray* labels = image->GetPointData()->GetScalars();
  const int corners[4][3] = { { 1, 1, 1 }, { 22, 1, 1 }, { 1, 22, 1 }, { 1, 1, 22 } };
  for (const auto& c : corners)
  {
    labels->SetComponent(c[0] + 24 * (c[1] + 24 * c[2]), 0, 1);
  }
  Clustered run(image, 20);
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  EXPECT_EQ(run.Messages->Warnings, 1);
  EXPECT_NE(run.Messages->LastWarning.find("4 of the 5 connected components"), std::string::npos)
    << run.Messages->LastWarning;
  EXPECT_EQ(run.Sites()->GetNumberOfPoints(), 20);
  vtkDataArray* ids = run.Image()->GetPointData()->GetArray(ArrayNames::ClusterId);
  for (const auto& c : corners)
  {
    EXPECT_EQ(ids->GetComponent(c[0] + 24 * (c[1] + 24 * c[2]), 0), -1);
  }
  run.Filter->KeepAllComponentsOn();
  run.Update();
  EXPECT_EQ(run.Messages->Errors, 0) << run.Messages->LastError;
  EXPECT_EQ(run.Messages->Warnings, 1);
  EXPECT_EQ(run.Sites()->GetNumberOfPoints(), 20);
  ids = run.Image()->GetPointData()->GetArray(ArrayNames::ClusterId);
  std::set<int> specks;
  for (const auto& c : corners)
  {
    specks.insert(static_cast<int>(ids->GetComponent(c[0] + 24 * (c[1] + 24 * c[2]), 0)));
  }
  EXPECT_EQ(specks.size(), 4u);
  EXPECT_EQ(specks.count(-1), 0u);
}

// A pipeline that releases the clustering's input lets it take the density filter's Density
// storage (cropped in place) instead of copying it: the same clusters, the input's array left
// empty and none in the output; an array referenced twice is copied, as without the flag.
TEST(DiscreteCVDClustering, AReleasedDensityIsTakenNotCopied)
{
  auto image = MakeImage("sphere", 40);
  const auto densityOf = [&image]()
  {
    vtkNew<vtkVoxelMedialAxisDensity> density;
    density->SetInputData(image);
    density->SetNumberOfVertices(80);
    density->Update();
    auto copy = vtkSmartPointer<vtkImageData>::New();
    copy->ShallowCopy(density->GetOutput());
    density->GetOutput()->ReleaseData(); // the copy alone holds Density
    return copy;
  };
  const auto clusterIds = [](vtkImageData* out)
  {
    std::vector<double> ids;
    vtkDataArray* a = out->GetPointData()->GetArray(ArrayNames::ClusterId);
    for (vtkIdType p = 0; a && p < a->GetNumberOfTuples(); ++p)
    {
      ids.push_back(a->GetTuple1(p));
    }
    return ids;
  };
  auto kept = densityOf();
  Clustered copied(kept, 80);
  copied.Update();
  ASSERT_EQ(copied.Messages->Errors, 0) << copied.Messages->LastError;
  EXPECT_NE(copied.Image()->GetPointData()->GetArray(ArrayNames::Density), nullptr);
  EXPECT_EQ(kept->GetPointData()->GetArray(ArrayNames::Density)->GetNumberOfTuples(),
    kept->GetNumberOfPoints());

  for (const bool shared : { false, true })
  {
    auto given = densityOf();
    vtkSmartPointer<vtkDataArray> other =
      shared ? given->GetPointData()->GetArray(ArrayNames::Density) : nullptr;
    Clustered released(given, 80);
    vtkDemandDrivenPipeline::SafeDownCast(released.Filter->GetInputAlgorithm()->GetExecutive())
      ->SetReleaseDataFlag(0, 1);
    released.Update();
    ASSERT_EQ(released.Messages->Errors, 0) << released.Messages->LastError;
    EXPECT_EQ(clusterIds(released.Image()), clusterIds(copied.Image())) << shared;
    EXPECT_EQ(released.Image()->GetPointData()->GetArray(ArrayNames::Density) != nullptr, shared);
    if (shared)
    {
      EXPECT_EQ(other->GetNumberOfTuples(), kept->GetNumberOfPoints()) << "not taken";
    }
  }
}
