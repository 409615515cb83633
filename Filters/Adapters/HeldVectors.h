// Core output vectors behind VTK arrays without a copy (the peak through the pipeline is the
// core's own), and back: a later stage that may consume its input (the pipeline releases it
// after the run) takes the vector instead of copying it.
#pragma once

#include "Common/LabelGrid.h"

#include <vtkDataSetAttributes.h>
#include <vtkNew.h>

#include <memory>
#include <vector>

class vtkDataArray;

namespace voxeltet
{
/// VTK's free function gets only the data pointer, so each vector is kept here under its
/// pointer until VTK releases it (the array is deleted, or reallocated: vtkBuffer then copies
/// and frees the old one) or a stage takes it back.
class HeldVectors
{
public:
  /// The data of `values`, now held (values is left empty); for vtkAOSDataArrayTemplate::
  /// SetArray with VTK_DATA_ARRAY_USER_DEFINED and then SetArrayFreeFunction(&Release).
  template<typename T>
  static T* Hold(std::vector<T>& values)
  {
    auto held = std::make_unique<Held<T>>();
    held->Values.swap(values);
    T* data = held->Values.data();
    Insert(data, std::move(held));
    return data;
  }
  /// The free function of the arrays made with Hold.
  static void Release(void* data);
  /// The vector behind an array of T (float or std::int32_t) made with Hold and referenced only
  /// once (by the data set it is in): the array is emptied (no longer held) and true returned;
  /// false otherwise (the array untouched).
  template<typename T>
  static bool Take(vtkDataArray* array, std::vector<T>& out);

private:
  struct Base
  {
    virtual ~Base() = default;
  };
  template<typename T>
  struct Held : Base
  {
    std::vector<T> Values;
  };
  struct Store;
  static Store& Instance();
  static void Insert(void* data, std::unique_ptr<Base> held);
  static std::unique_ptr<Base> Remove(void* data);
};

/// Hands a core array to a new VTK array of `data` (no copy: the peak through the pipeline is
/// the core's own) and empties `values`. A cropped grid's array is first put into the whole
/// image, `fill` outside the crop.
template<typename ArrayT, typename T>
void AddHeldArray(vtkDataSetAttributes* data,
  const char* name,
  std::vector<T>& values,
  const GridCrop& crop,
  T fill)
{
  if (crop.IsCrop())
  {
    std::vector<T> full(crop.FullNumberOfVoxels());
    UncropVoxels(values.data(), crop, fill, full.data());
    std::vector<T>().swap(values);
    values.swap(full);
  }
  vtkNew<ArrayT> array;
  array->SetName(name);
  const vtkIdType count = static_cast<vtkIdType>(values.size());
  T* held = HeldVectors::Hold(values);
  array->SetArray(held, count, 0, ArrayT::VTK_DATA_ARRAY_USER_DEFINED);
  array->SetArrayFreeFunction(&HeldVectors::Release); // after SetArray, which sets free()
  data->AddArray(array);
}
} // namespace voxeltet
