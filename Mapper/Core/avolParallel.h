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
#include <atomic>
#include <functional>
#include <thread>

namespace avol
{

struct Parallelism
{
  /// Runs task(0), ..., task(count - 1) in any order, on any threads, and returns when all
  /// are done. Empty: in order, on this thread.
  std::function<void(int count, const std::function<void(int)>& task)> Run;
  /// Optional, for threads whose caller only waits for them (VTK's STDThread backend): as Run,
  /// calling poll() on the calling thread every few milliseconds while the tasks run and once
  /// after they are all done; an exception from poll() (from Progress) is rethrown once the
  /// tasks have ended. ForReporting reports from there; without it, from the calling thread
  /// after each task it ran itself.
  std::function<void(int count, const std::function<void(int)>& task, const std::function<void()>& poll)> RunPolling;
  /// How many pieces to cut a divisible job into (at least 1).
  int Workers = 1;
  /// The long preparations (a change of the data) report to it, on the thread that started
  /// them, the fraction done (0..1] after each of their pieces (with RunPolling: every few
  /// milliseconds and at the end); false stops them (Prepare returns RayCaster::Aborted).
  /// Empty: no reports.
  std::function<bool(double fraction)> Progress;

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
  /// Pieces of at least `grain` items, and at least Workers pieces (of one item or more): finer
  /// than Pieces, for jobs long enough to report their progress.
  int FinePieces(long long size, long long grain) const
  {
    return int(std::max(1LL, std::min(size, std::max<long long>(std::max(this->Workers, 1), size / grain))));
  }
  /// The same threads, reporting the fraction f of a job as lo + (hi - lo) f: a part of a
  /// longer one.
  Parallelism Part(double lo, double hi) const
  {
    Parallelism part = *this;
    if (this->Progress)
    {
      part.Progress = [whole = this->Progress, lo, hi](double f) { return whole(lo + (hi - lo) * f); };
    }
    return part;
  }
  /// Reports the fraction f of a serial job from the calling thread; false: stop.
  bool Report(double f) const { return !this->Progress || this->Progress(f); }
  /// For, reporting to Progress as the tasks end, from the calling thread only; once it returns
  /// false, the tasks not yet started are skipped. Returns false then.
  bool ForReporting(int count, const std::function<void(int)>& task) const
  {
    if (!this->Progress)
    {
      this->For(count, task);
      return true;
    }
    std::atomic<int> done(0);
    std::atomic<bool> stopped(false);
    if (this->RunPolling && this->Run && count > 1)
    {
      int reported = 0;
      this->RunPolling(
        count,
        [&](int i) {
          if (!stopped.load())
          {
            task(i);
            ++done;
          }
        },
        [&] {
          const int finished = done.load();
          if (finished > reported && !stopped.load())
          {
            reported = finished;
            try
            {
              stopped = !this->Progress(double(finished) / count);
            }
            catch (...)
            {
              stopped = true; // the tasks not yet started are skipped; RunPolling rethrows it
              throw;
            }
          }
        });
      return !stopped.load();
    }
    const std::thread::id caller = std::this_thread::get_id();
    this->For(count, [&](int i) {
      if (stopped.load())
      {
        return;
      }
      task(i);
      const int finished = ++done;
      if (std::this_thread::get_id() == caller && !this->Progress(double(finished) / count))
      {
        stopped = true;
      }
    });
    return !stopped.load();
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
