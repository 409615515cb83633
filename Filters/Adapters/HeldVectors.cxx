#include "Adapters/HeldVectors.h"

#include <vtkAOSDataArrayTemplate.h>

#include <cstdint>

#include <mutex>
#include <unordered_map>
#include <utility>

namespace voxeltet
{
struct HeldVectors::Store
{
  std::mutex Mutex;
  std::unordered_map<void*, std::unique_ptr<Base>> ByData;
};

HeldVectors::Store& HeldVectors::Instance()
{
  static Store* store = new Store; // never destroyed: an array may outlive static destruction
  return *store;
}

void HeldVectors::Insert(void* data, std::unique_ptr<Base> held)
{
  Store& store = Instance();
  const std::lock_guard<std::mutex> lock(store.Mutex);
  store.ByData[data] = std::move(held);
}

std::unique_ptr<HeldVectors::Base> HeldVectors::Remove(void* data)
{
  Store& store = Instance();
  std::unique_ptr<Base> removed;
  const std::lock_guard<std::mutex> lock(store.Mutex);
  auto found = store.ByData.find(data);
  if (found != store.ByData.end())
  {
    removed = std::move(found->second);
    store.ByData.erase(found);
  }
  return removed;
}

void HeldVectors::Release(void* data)
{
  Remove(data); // the vector is freed here, outside the lock
}

template<typename T>
bool HeldVectors::Take(vtkDataArray* array, std::vector<T>& out)
{
  auto* typed = vtkAOSDataArrayTemplate<T>::FastDownCast(array);
  if (!typed || typed->GetReferenceCount() != 1 || typed->GetNumberOfValues() == 0)
  {
    return false;
  }
  void* data = typed->GetVoidPointer(0);
  std::unique_ptr<Base> held = Remove(data);
  auto* vector = dynamic_cast<Held<T>*>(held.get());
  if (!vector || vector->Values.size() != static_cast<std::size_t>(typed->GetNumberOfValues()))
  {
    if (held)
    {
      Insert(data, std::move(held)); // not ours to take: held as before
    }
    return false;
  }
  out.swap(vector->Values);
  typed->Initialize(); // its free function now finds nothing to free
  return true;
}

template bool HeldVectors::Take<float>(vtkDataArray*, std::vector<float>&);
template bool HeldVectors::Take<std::int32_t>(vtkDataArray*, std::vector<std::int32_t>&);
} // namespace voxeltet
