// avolParallel.h: how the core divides its serial preparations (the macro-cells' scan of the
// data, their activation, the objects' gray ranges, the image footprint) among the caller's
// threads. The core starts no thread of its own: the mapper lends it vtkSMPTools.
//
//   avol::Parallelism p;
//   p.Run = [](int n, const std::function<void(int)>& task) { /* task(0..n-1), any threads */ };
//   p.Workers = 2;            // how many pieces a divisible job is cut into
//   caster.SetParallelism(p); // used by Prepare
//
// Every result is the same for any Workers and any order of the tasks: the pieces are merged
// by order-free operations (minima, maxima, unions) or concatenated in piece order.
#ifndef avolParallel_h
#define avolParallel_h

#include <algorithm>
#include <functional>

namespace avol
{

struct Parallelism
{
  /// Runs task(0), ..., task(count - 1) in any order, on any threads, and returns when all
  /// are done. Empty: in order, on this thread.
  std::function<void(int count, const std::function<void(int)>& task)> Run;
  /// How many pieces to cut a divisible job into (at least 1).
  int Workers = 1;

  /// The pieces of a job over `size` items: at most Workers, at least one item each.
  int Pieces(long long size) const
  {
    return int(std::max(1LL, std::min<long long>(std::max(this->Workers, 1), size)));
  }
  /// Piece k of `pieces` over [0, size): [begin, end).
  static long long Begin(int k, int pieces, long long size) { return k * size / pieces; }
  void For(int count, const std::function<void(int)>& task) const
  {
    if (this->Run && count > 1)
    {
      this->Run(count, task);
      return;
    }
    for (int i = 0; i < count; ++i)
    {
      task(i);
    }
  }
  /// body(begin, end) over the Pieces of [0, size).
  void ForRanges(long long size, const std::function<void(long long begin, long long end)>& body) const
  {
    const int pieces = this->Pieces(size);
    this->For(pieces, [&](int k) { body(Begin(k, pieces, size), Begin(k + 1, pieces, size)); });
  }
};

} // namespace avol

#endif
