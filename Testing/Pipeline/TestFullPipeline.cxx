// The four filters chained as a user chains them (each from its main input alone), on the
// bundled Data/ samples: every mesh is valid, labelled, and the same for the same seed.
#include "vtkCVDDualTetrahedralizer.h"
#include "vtkDiscreteCVDClustering.h"
#include "vtkTetFlipOptimizer.h"
#include "vtkVoxelMedialAxisDensity.h"

#include "Adapters/MeshAdapter.h"
#include "Common/ArrayNames.h"
#include "Common/MeshValidity.h"
#include "Common/TetQuality.h"
#include "TestHelpers.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>

#include <gtest/gtest.h>

#include <set>
#include <string>

using namespace voxeltet;

namespace
{
struct Chain
{
  vtkNew<vtkXMLImageDataReader> Reader;
  vtkNew<vtkVoxelMedialAxisDensity> Density;
  vtkNew<vtkDiscreteCVDClustering> Clustering;
  vtkNew<vtkCVDDualTetrahedralizer> Dual;
  vtkNew<vtkTetFlipOptimizer> Optimizer;
  vtkNew<voxeltet::testing::MessageCatcher> Messages;

  Chain(const std::string& file, int vertices)
  {
    this->Reader->SetFileName((std::string(VOXELTET_DATA_DIR) + "/" + file).c_str());
    this->Density->SetInputConnection(this->Reader->GetOutputPort());
    this->Clustering->SetInputConnection(this->Density->GetOutputPort());
    this->Clustering->SetNumberOfClusters(vertices);
    this->Dual->SetInputConnection(this->Clustering->GetOutputPort(0));
    this->Optimizer->SetInputConnection(this->Dual->GetOutputPort());
    for (vtkObject* o : std::initializer_list<vtkObject*>{
           this->Density, this->Clustering, this->Dual, this->Optimizer })
    {
      this->Messages->Watch(o);
    }
  }
  vtkUnstructuredGrid* Raw() { return this->Dual->GetOutput(); }
  vtkUnstructuredGrid* Optimized() { return this->Optimizer->GetOutput(); }
};

TetMesh ToCore(vtkUnstructuredGrid* grid, std::vector<long long>& labels)
{
  TetMesh mesh;
  std::string error;
  EXPECT_TRUE(FromUnstructuredGrid(grid, mesh, labels, error)) << error;
  return mesh;
}

void ExpectValid(vtkUnstructuredGrid* grid, const std::set<long long>& expectedLabels, int vertices)
{
  std::vector<long long> labels;
  const TetMesh mesh = ToCore(grid, labels);
  ASSERT_GT(mesh.Tets.size(), 0u);
  EXPECT_EQ(static_cast<int>(mesh.Points.size()), vertices);
  const ValidityReport report = CheckTetMesh(mesh);
  EXPECT_TRUE(report.Valid()) << report.Summary();
  EXPECT_EQ(std::set<long long>(labels.begin(), labels.end()), expectedLabels);
  EXPECT_NE(grid->GetPointData()->GetArray(ArrayNames::VertexClass), nullptr);
}
} // namespace

TEST(FullPipeline, TwoMaterialSampleGivesAValidMesh)
{
  Chain chain("two-materials-48.vti", 1500);
  chain.Optimizer->Update();
  EXPECT_EQ(chain.Messages->Errors, 0) << chain.Messages->LastError;
  ExpectValid(chain.Raw(), { 1, 2 }, 1500);
  ExpectValid(chain.Optimized(), { 1, 2 }, 1500);
  std::vector<long long> labels;
  const QualitySummary raw = SummarizeQuality(ToCore(chain.Raw(), labels));
  const QualitySummary optimized = SummarizeQuality(ToCore(chain.Optimized(), labels));
  EXPECT_GE(optimized.Q1.Min, raw.Q1.Min) << "the optimizer never lowers the worst quality";
}

TEST(FullPipeline, EverySampleGivesAValidMesh)
{
  for (const char* file :
    { "sphere-48.vti", "torus-48.vti", "dumbbell-48.vti", "border-48.vti", "blobs-40.vti" })
  {
    SCOPED_TRACE(file);
    Chain chain(file, 600);
    chain.Optimizer->Update();
    EXPECT_EQ(chain.Messages->Errors, 0) << chain.Messages->LastError;
    std::vector<long long> labels;
    const TetMesh mesh = ToCore(chain.Optimized(), labels);
    const ValidityReport report = CheckTetMesh(mesh);
    EXPECT_TRUE(report.Valid()) << report.Summary();
    EXPECT_EQ(mesh.Points.size(), 600u);
  }
}

TEST(FullPipeline, SameSeedGivesTheSameMeshAfterEveryStage)
{
  Chain a("torus-48.vti", 500), b("torus-48.vti", 500);
  b.Clustering->SetNumberOfThreads(1);
  a.Optimizer->Update();
  b.Optimizer->Update();
  auto same = [](vtkDataArray* x, vtkDataArray* y)
  {
    if (!x || !y || x->GetNumberOfValues() != y->GetNumberOfValues())
    {
      return false;
    }
    for (vtkIdType i = 0; i < x->GetNumberOfValues(); ++i)
    {
      if (x->GetVariantValue(i) != y->GetVariantValue(i))
      {
        return false;
      }
    }
    return true;
  };
  EXPECT_TRUE(same(a.Density->GetOutput()->GetPointData()->GetArray(ArrayNames::Density),
    b.Density->GetOutput()->GetPointData()->GetArray(ArrayNames::Density)));
  EXPECT_TRUE(same(a.Clustering->GetOutput()->GetPointData()->GetArray(ArrayNames::ClusterId),
    b.Clustering->GetOutput()->GetPointData()->GetArray(ArrayNames::ClusterId)));
  EXPECT_TRUE(same(a.Raw()->GetPoints()->GetData(), b.Raw()->GetPoints()->GetData()));
  EXPECT_TRUE(
    same(a.Raw()->GetCells()->GetConnectivityArray(), b.Raw()->GetCells()->GetConnectivityArray()));
  EXPECT_TRUE(same(a.Optimized()->GetPoints()->GetData(), b.Optimized()->GetPoints()->GetData()));
  EXPECT_TRUE(same(a.Optimized()->GetCells()->GetConnectivityArray(),
    b.Optimized()->GetCells()->GetConnectivityArray()));
}

TEST(FullPipeline, TheDensityBudgetAndTheImageScaleDoNotChangeTheClustering)
{
  // The GUI chain leaves the density filter's NumberOfVertices at its default (1000) while the
  // clustering has N: the density then differs by a constant factor only, which the clustering
  // divides out. Scaling the image by 1e-8 or 1e9 (spacing and origin) gives the same clusters
  // and a valid mesh (the density failed there with "inf" or "zero" before).
  Chain reference("two-materials-48.vti", 700);
  reference.Density->SetNumberOfVertices(700);
  reference.Clustering->Update();
  vtkDataArray* expected =
    reference.Clustering->GetOutput()->GetPointData()->GetArray(ArrayNames::ClusterId);
  ASSERT_NE(expected, nullptr);
  auto same = [expected](vtkImageData* image)
  {
    vtkDataArray* ids = image->GetPointData()->GetArray(ArrayNames::ClusterId);
    if (!ids || ids->GetNumberOfValues() != expected->GetNumberOfValues())
    {
      return false;
    }
    for (vtkIdType p = 0; p < ids->GetNumberOfValues(); ++p)
    {
      if (ids->GetComponent(p, 0) != expected->GetComponent(p, 0))
      {
        return false;
      }
    }
    return true;
  };
  Chain gui("two-materials-48.vti", 700); // density NumberOfVertices left at 1000
  gui.Clustering->Update();
  EXPECT_TRUE(same(gui.Clustering->GetOutput()));
  for (const double scale : { 1e-8, 1e9 })
  {
    SCOPED_TRACE(scale);
    Chain chain("two-materials-48.vti", 700);
    chain.Reader->Update();
    vtkNew<vtkImageData> scaled;
    scaled->ShallowCopy(chain.Reader->GetOutput());
    double spacing[3], origin[3];
    scaled->GetSpacing(spacing);
    scaled->GetOrigin(origin);
    scaled->SetSpacing(spacing[0] * scale, spacing[1] * scale, spacing[2] * scale);
    scaled->SetOrigin(origin[0] * scale, origin[1] * scale, origin[2] * scale);
    chain.Density->SetInputData(scaled);
    chain.Density->SetNumberOfVertices(700);
    chain.Optimizer->Update();
    EXPECT_EQ(chain.Messages->Errors, 0) << chain.Messages->LastError;
    EXPECT_TRUE(same(chain.Clustering->GetOutput()));
    std::vector<long long> labels;
    const TetMesh mesh = ToCore(chain.Optimized(), labels);
    const ValidityReport report = CheckTetMesh(mesh);
    EXPECT_TRUE(report.Valid()) << report.Summary();
  }
}
