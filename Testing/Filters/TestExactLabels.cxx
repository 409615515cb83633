// 64-bit labels through the four filters, exactly: 2^60 + 1 and 2^60 + 2 are one double apart
// from nothing (both round to 2^60), so any pass through double merges them.
#include "vtkCVDDualTetrahedralizer.h"
#include "vtkDiscreteCVDClustering.h"
#include "vtkTetFlipOptimizer.h"
#include "vtkVoxelMedialAxisDensity.h"

#include "Common/ArrayNames.h"
#include "TestHelpers.h"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkLongLongArray.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedLongLongArray.h>
#include <vtkUnstructuredGrid.h>

#include <gtest/gtest.h>

#include <cstdint>
#include <set>

using namespace voxeltet;
using voxeltet::testing::MessageCatcher;

namespace
{
constexpr long long Big = (1LL << 60) + 1;

/// A two-material image whose labels are Big and Big + 1 (background 0), in an array of type A.
template<typename A>
vtkSmartPointer<vtkImageData> BigLabelImage()
{
  const LabelGrid grid = MakeVolume("two-materials", 20);
  auto image = voxeltet::testing::MakeImage(grid);
  vtkNew<A> labels;
  labels->SetName("Labels");
  labels->SetNumberOfValues(static_cast<vtkIdType>(grid.Material.size()));
  for (std::size_t p = 0; p < grid.Material.size(); ++p)
  {
    const std::int32_t m = grid.Material[p];
    labels->SetValue(static_cast<vtkIdType>(p), m == Outside ? 0 : Big + m);
  }
  image->GetPointData()->SetScalars(labels);
  return image;
}

/// The values of an integer cell array, read through its own type.
std::set<long long> Values(vtkDataArray* array)
{
  std::set<long long> values;
  auto* typed = vtkLongLongArray::SafeDownCast(array);
  EXPECT_NE(typed, nullptr) << "MaterialId should be 64-bit for labels above 2^31";
  for (vtkIdType i = 0; typed && i < typed->GetNumberOfValues(); ++i)
  {
    values.insert(typed->GetValue(i));
  }
  return values;
}

template<typename A>
void ExpectExactThroughTheChain()
{
  vtkNew<vtkVoxelMedialAxisDensity> density;
  vtkNew<vtkDiscreteCVDClustering> clustering;
  vtkNew<vtkCVDDualTetrahedralizer> dual;
  vtkNew<vtkTetFlipOptimizer> optimizer;
  vtkNew<MessageCatcher> messages;
  for (vtkObject* o : std::initializer_list<vtkObject*>{ density, clustering, dual, optimizer })
  {
    messages->Watch(o);
  }
  density->SetInputData(BigLabelImage<A>());
  clustering->SetInputConnection(density->GetOutputPort());
  clustering->SetNumberOfClusters(300);
  dual->SetInputConnection(clustering->GetOutputPort(0));
  optimizer->SetInputConnection(dual->GetOutputPort());
  optimizer->Update();
  ASSERT_EQ(messages->Errors, 0) << messages->LastError;
  const std::set<long long> expected{ Big, Big + 1 };
  vtkUnstructuredGrid* raw = dual->GetOutput();
  ASSERT_GT(raw->GetNumberOfCells(), 0);
  EXPECT_EQ(Values(raw->GetCellData()->GetArray(ArrayNames::MaterialId)), expected);
  EXPECT_EQ(
    Values(raw->GetFieldData()->GetArray(ArrayNames::LabelValue)), expected); // the agreement
  vtkUnstructuredGrid* optimized = optimizer->GetOutput();
  ASSERT_GT(optimized->GetNumberOfCells(), 0);
  EXPECT_EQ(Values(optimized->GetCellData()->GetArray(ArrayNames::MaterialId)), expected);
}
} // namespace

TEST(ExactLabels, Int64LabelsAbove2To53ComeOutExactly)
{
  ExpectExactThroughTheChain<vtkLongLongArray>();
}

TEST(ExactLabels, UInt64LabelsAbove2To53ComeOutExactly)
{
  ExpectExactThroughTheChain<vtkUnsignedLongLongArray>();
}

TEST(ExactLabels, UInt64LabelsAbove2To63AreAnError)
{
  auto image = BigLabelImage<vtkUnsignedLongLongArray>();
  auto* labels = vtkUnsignedLongLongArray::SafeDownCast(image->GetPointData()->GetScalars());
  labels->SetValue(labels->GetNumberOfValues() / 2, (1ULL << 63) + 5);
  vtkNew<vtkVoxelMedialAxisDensity> density;
  vtkNew<MessageCatcher> messages;
  messages->Watch(density);
  density->SetInputData(image);
  density->Update();
  EXPECT_GE(messages->Errors, 1);
  EXPECT_NE(messages->LastError.find("2^63"), std::string::npos) << messages->LastError;
}
