// The flip queue's heap (FlipSession.h, QueuePass in FlipOptimizer.cxx): (rank, slot) entries,
// the least first. (rank, slot) pairs are totally ordered and equal pairs are alike, so any
// exact min-queue pops the same sequence as std::priority_queue did: stale entries included,
// which QueuePass counts as pops (MaximumNumberOfIterations, the stall windows). A 4-ary heap
// whose four children of a node fill one 64-byte line (entry k at k + 3 of line-aligned
// storage): the queue holds over a million entries on the atlases, and each level of a
// sift-down missed the cache (80 % of QueuePass's own time on aal N 20000); the lines of the
// grandchildren are prefetched while the children are compared.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace voxeltet
{
/// Storage for RankQueue: 64-byte aligned.
template<class T>
struct LineAllocator
{
  using value_type = T;
  static constexpr std::align_val_t Line{ 64 };
  LineAllocator() = default;
  template<class U>
  LineAllocator(const LineAllocator<U>&)
  {
  }
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), Line)); }
  void deallocate(T* p, std::size_t) { ::operator delete(p, Line); }
  template<class U>
  bool operator==(const LineAllocator<U>&) const
  {
    return true;
  }
  template<class U>
  bool operator!=(const LineAllocator<U>&) const
  {
    return false;
  }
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
    decltype(this->Heap)(Offset).swap(this->Heap);
  }

private:
  static constexpr std::size_t Arity = 4;
  static constexpr std::size_t Offset = 3; // children of node i: entries 4 i + 4 ... 4 i + 7
  std::vector<Entry, LineAllocator<Entry>> Heap;
};
} // namespace voxeltet
