// Helpers shared by the VTK-level tests: catch vtkErrorMacro / vtkWarningMacro messages,
// build images from synthetic volumes, count progress events.
#pragma once

#include "Common/SyntheticVolumes.h"

#include <vtkAlgorithm.h>
#include <vtkCommand.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkMatrix3x3.h>
#include <vtkNew.h>
#include <vtkObjectFactory.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>

#include <string>

namespace voxeltet
{
namespace testing
{
/// Records the error and warning messages an object emits (instead of printing them).
class MessageCatcher : public vtkCommand
{
public:
  static MessageCatcher* New() { return new MessageCatcher; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    const std::string text = data ? static_cast<const char*>(data) : "";
    if (event == vtkCommand::ErrorEvent)
    {
      ++this->Errors;
      this->LastError = text;
    }
    else if (event == vtkCommand::WarningEvent)
    {
      ++this->Warnings;
      this->LastWarning = text;
    }
  }
  void Watch(vtkObject* object)
  {
    object->AddObserver(vtkCommand::ErrorEvent, this);
    object->AddObserver(vtkCommand::WarningEvent, this);
  }
  int Errors = 0;
  int Warnings = 0;
  std::string LastError, LastWarning;
};

/// Counts progress events and remembers the largest fraction seen.
class ProgressCounter : public vtkCommand
{
public:
  static ProgressCounter* New() { return new ProgressCounter; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    ++this->Events;
    const double f = *static_cast<double*>(data);
    this->Max = f > this->Max ? f : this->Max;
  }
  int Events = 0;
  double Max = 0;
};

/// Sets AbortExecute on the algorithm at its first progress event past 0 (a user pressing Abort).
class AbortOnProgress : public vtkCommand
{
public:
  static AbortOnProgress* New() { return new AbortOnProgress; }
  void Execute(vtkObject* caller, unsigned long, void* data) override
  {
    if (*static_cast<double*>(data) > 0.0)
    {
      static_cast<vtkAlgorithm*>(caller)->SetAbortExecute(1);
    }
  }
};

/// A synthetic volume as the .vti reader delivers it: point array "Labels" (int), origin and
/// spacing from the grid (identity direction unless the grid has another).
inline vtkSmartPointer<vtkImageData> MakeImage(const LabelGrid& grid)
{
  auto image = vtkSmartPointer<vtkImageData>::New();
  const auto& g = grid.Geometry;
  image->SetDimensions(g.Dims[0], g.Dims[1], g.Dims[2]);
  image->SetSpacing(g.Spacing.data());
  image->SetOrigin(g.Origin.data());
  image->SetDirectionMatrix(g.Direction.data());
  vtkNew<vtkIntArray> labels;
  labels->SetName("Labels");
  const auto raw = RawLabels(grid);
  labels->SetNumberOfValues(static_cast<vtkIdType>(raw.size()));
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    labels->SetValue(static_cast<vtkIdType>(p), raw[p]);
  }
  image->GetPointData()->SetScalars(labels);
  return image;
}

inline vtkSmartPointer<vtkImageData> MakeImage(const std::string& name, int n)
{
  return MakeImage(MakeVolume(name, n));
}
} // namespace testing
} // namespace voxeltet
