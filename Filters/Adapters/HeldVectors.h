// Core output vectors behind VTK arrays without a copy (the peak through the pipeline is the
// core's own), and back: a later stage that may consume its input (the pipeline releases it
// after the run) takes the vector instead of copying it.
#pragma once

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
  /// The vector behind a float array made with Hold and referenced only once (by the data set
  /// it is in): the array is emptied (no longer held) and true returned; false otherwise (the
  /// array untouched).
  static bool TakeFloats(vtkDataArray* array, std::vector<float>& out);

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
} // namespace voxeltet
