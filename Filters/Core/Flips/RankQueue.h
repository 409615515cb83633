// The flip queue's heap (FlipSession.h, QueuePass in FlipOptimizer.cxx): (rank, slot) entries,
// the least first. (rank, slot) pairs are totally ordered and equal pairs are alike, so any
// exact min-queue pops the same sequence as std::priority_queue did: stale entries included,
// which QueuePass counts as pops (MaximumNumberOfIterations, the stall windows). A 4-ary heap:
// half the levels of a binary one, and a node's four children share a cache line (the queue
// holds about a million entries on the atlases, and its sift-downs missed the cache).
#pragma once

#include <cstddef>
#include <utility>
#include <vector>

namespace voxeltet
{
class RankQueue
{
public:
  using Entry = std::pair<double, int>;

  bool empty() const { return this->Heap.empty(); }
  std::size_t size() const { return this->Heap.size(); }
  const Entry& top() const { return this->Heap.front(); }

  void push(const Entry& e)
  {
    std::size_t i = this->Heap.size();
    this->Heap.push_back(e);
    while (i > 0)
    {
      const std::size_t parent = (i - 1) / Arity;
      if (!(e < this->Heap[parent]))
      {
        break;
      }
      this->Heap[i] = this->Heap[parent];
      i = parent;
    }
    this->Heap[i] = e;
  }

  void pop()
  {
    const Entry last = this->Heap.back();
    this->Heap.pop_back();
    const std::size_t n = this->Heap.size();
    if (n == 0)
    {
      return;
    }
    std::size_t i = 0;
    for (;;)
    {
      const std::size_t first = Arity * i + 1;
      if (first >= n)
      {
        break;
      }
      std::size_t least = first;
      const std::size_t end = first + Arity < n ? first + Arity : n;
      for (std::size_t c = first + 1; c < end; ++c)
      {
        least = this->Heap[c] < this->Heap[least] ? c : least;
      }
      if (!(this->Heap[least] < last))
      {
        break;
      }
      this->Heap[i] = this->Heap[least];
      i = least;
    }
    this->Heap[i] = last;
  }

  /// Calls f(entry) for every entry, in no particular order, and empties the queue (keeps its
  /// memory): what popping them all would do, without the sift-downs.
  template<class F>
  void Drain(F&& f)
  {
    for (const Entry& e : this->Heap)
    {
      f(e);
    }
    this->Heap.clear();
  }

private:
  static constexpr std::size_t Arity = 4;
  std::vector<Entry> Heap;
};
} // namespace voxeltet
