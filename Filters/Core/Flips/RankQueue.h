// The flip queue's heap (FlipSession.h, QueuePass in FlipOptimizer.cxx): (rank, slot) entries,
// the least first. (rank, slot) pairs are totally ordered and equal pairs are alike, so any
// exact min-queue pops the same sequence as std::priority_queue did: stale entries included,
// which QueuePass counts as pops (MaximumNumberOfIterations, the stall windows). A 4-ary heap
// whose four children of a node fill one 64-byte line (entry k at k + 3 of line-aligned
// storage): the queue holds over a million entries on the atlases, and each level of a
// sift-down missed the cache (80 % of QueuePass's own time on aal N 20000); the lines of the
// grandchildren are prefetched while the children are compared.
#pragma once

#include <algorithm>
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace voxeltet
{
/// Storage for RankQueue: 64-byte aligned, grown by doubling. On Linux an anonymous mapping
/// that mremap grows in place or moves without a copy: a vector's growth held the old entries
/// and their copy at once, the optimizer's peak on the atlases (aal N 20000: 3 M entries,
/// 48 MB at the last doubling). Elsewhere aligned new and a copy.
template<class T>
class LineStorage
{
  static_assert(std::is_trivially_copy_constructible_v<T> && std::is_trivially_destructible_v<T>,
    "the entries are moved as bytes");

public:
  explicit LineStorage(std::size_t n) { this->Resize(n); }
  LineStorage(const LineStorage&) = delete;
  LineStorage& operator=(const LineStorage&) = delete;
  ~LineStorage() { this->Free(); }

  std::size_t size() const { return this->Size; }
  T* data() { return this->Data; }
  const T* data() const { return this->Data; }
  T& operator[](std::size_t i) { return this->Data[i]; }
  const T& operator[](std::size_t i) const { return this->Data[i]; }
  T& back() { return this->Data[this->Size - 1]; }
  void pop_back() { --this->Size; }
  void push_back(const T& e)
  {
    if (this->Size == this->Capacity)
    {
      this->Grow(this->Size + 1);
    }
    new (this->Data + this->Size++) T(e); // mapped memory: the entry is made in it
  }
  /// n entries (new ones unset) in storage for about n: what is beyond it is freed.
  void Resize(std::size_t n)
  {
    this->Free();
    this->Grow(n);
    this->Size = n;
  }

private:
  static constexpr std::size_t Page = 4096;
  void Grow(std::size_t n)
  {
    std::size_t capacity = this->Capacity > 0 ? this->Capacity : Page / sizeof(T);
    while (capacity < n)
    {
      capacity *= 2;
    }
    const std::size_t bytes = capacity * sizeof(T);
#if defined(__linux__)
    void* p = this->Data
                ? mremap(this->Data, this->Capacity * sizeof(T), bytes, MREMAP_MAYMOVE)
                : mmap(nullptr, bytes, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
    if (p == MAP_FAILED)
    {
      throw std::bad_alloc();
    }
    this->Data = static_cast<T*>(p);
#else
    T* p = static_cast<T*>(::operator new (bytes, std::align_val_t{ 64 }));
    std::copy(this->Data, this->Data + this->Size, p);
    this->Release();
    this->Data = p;
#endif
    this->Capacity = capacity;
  }
  void Free()
  {
#if defined(__linux__)
    if (this->Data)
    {
      munmap(this->Data, this->Capacity * sizeof(T));
    }
#else
    this->Release();
#endif
    this->Data = nullptr;
    this->Size = this->Capacity = 0;
  }
#if !defined(__linux__)
  void Release()
  {
    if (this->Data)
    {
      ::operator delete (this->Data, std::align_val_t{ 64 });
    }
  }
#endif
  T* Data = nullptr;
  std::size_t Size = 0, Capacity = 0;
};

class RankQueue
{
public:
  using Entry = std::pair<double, int>;

  RankQueue()
    : Heap(Offset)
  {
  }
  bool empty() const { return this->Heap.size() == Offset; }
  std::size_t size() const { return this->Heap.size() - Offset; }
  const Entry& top() const { return this->Heap[Offset]; }

  void push(const Entry& e)
  {
    this->Heap.push_back(e);
    Entry* h = this->Heap.data() + Offset;
    std::size_t i = this->size() - 1;
    while (i > 0)
    {
      const std::size_t parent = (i - 1) / Arity;
      if (!(e < h[parent]))
      {
        break;
      }
      h[i] = h[parent];
      i = parent;
    }
    h[i] = e;
  }

  void pop()
  {
    const Entry last = this->Heap.back();
    this->Heap.pop_back();
    const std::size_t n = this->size();
    if (n == 0)
    {
      return;
    }
    Entry* h = this->Heap.data() + Offset;
    std::size_t i = 0;
    for (;;)
    {
      const std::size_t first = Arity * i + 1;
      if (first >= n)
      {
        break;
      }
      for (std::size_t g = Arity * first + 1; g < n && g <= Arity * (first + Arity - 1) + 1;
           g += Arity)
      {
        __builtin_prefetch(h + g);
      }
      std::size_t least = first;
      const std::size_t end = first + Arity < n ? first + Arity : n;
      for (std::size_t c = first + 1; c < end; ++c)
      {
        least = h[c] < h[least] ? c : least;
      }
      if (!(h[least] < last))
      {
        break;
      }
      h[i] = h[least];
      i = least;
    }
    h[i] = last;
  }

  /// Calls f(entry) for every entry, in no particular order, and empties the queue: what
  /// popping them all would do, without the sift-downs. Its storage is freed (a pass's stale
  /// entries reach millions, 16 bytes each, which the surface fit after the pass would
  /// otherwise hold at its own peak: aal N 20000, 50 MB of the optimizer's 231 MB heap peak).
  template<class F>
  void Drain(F&& f)
  {
    for (std::size_t k = Offset; k < this->Heap.size(); ++k)
    {
      f(this->Heap[k]);
    }
    this->Heap.Resize(Offset);
  }

private:
  static constexpr std::size_t Arity = 4;
  static constexpr std::size_t Offset = 3; // children of node i: entries 4 i + 4 ... 4 i + 7
  LineStorage<Entry> Heap;
};
} // namespace voxeltet
