// What a change of the data costs the core: RayCaster::Prepare after InvalidateData (the
// macro-cells' scan of the labels and gray values, their activation, the objects' own gray
// ranges, the image footprint), on the sphere phantom (float gray values, 8-bit labels, the
// sphere R = 0.35 of the grid), with 1 and 2 threads taking tasks from a counter (as the
// mapper's vtkSMPTools work items do). Prints the median and the fastest of the repeats.
//
//   attributedvolume-rebuild-benchmark [--size N] [--repeats R] [--smoke]
//
// It uses only the core's API, so the same file builds against an older checkout for an A/B.
#include "avolTestScenes.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

using namespace avol;
using namespace avol::test;

int main(int argc, char** argv)
{
  int size = 512, repeats = 9;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--size") && i + 1 < argc)
      size = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--repeats") && i + 1 < argc)
      repeats = std::atoi(argv[++i]);
    else if (!std::strcmp(argv[i], "--smoke"))
      size = 48, repeats = 2;
    else
    {
      std::fprintf(stderr, "usage: %s [--size N] [--repeats R] [--smoke]\n", argv[0]);
      return 2;
    }
  }
  if (size < 2 || repeats < 1)
  {
    std::fprintf(stderr, "the size must be at least 2 and the repeats at least 1\n");
    return 2;
  }
  Volume<float, std::uint8_t> v(size, size, size);
  const double c = 0.5 * (size - 1), radius = 0.35 * size;
  auto distance = [c](double i, double j, double k) {
    return std::sqrt((i - c) * (i - c) + (j - c) * (j - c) + (k - c) * (k - c));
  };
  v.Fill([&](double i, double j, double k) { return 200.0 * std::min(1.0, std::max(0.0, radius - distance(i, j, k) + 0.5)); },
    [&](int i, int j, int k) { return distance(i, j, k) < radius + 2 ? 1 : 0; });
  Frame f = MakeFrame(v, dvec3(c, c, -3.0 * size), dvec3(c, c, c), dvec3(0, 1, 0), 0.6 * size, 0.6 * size, 512, 512);
  ObjectDesc sphere;
  sphere.Label = 1;
  sphere.Lower = 100;
  sphere.Upper = 200;
  f.Objects.push_back(sphere);
  std::printf("# A change of the data: RayCaster::Prepare after InvalidateData, sphere phantom %d^3\n\n", size);
  std::printf("| threads | median ms | fastest ms | of |\n|---|---|---|---|\n");
  for (const int threads : { 1, 2 })
  {
    RayCaster rc;
    Parallelism par;
    par.Workers = threads;
    if (threads > 1)
    {
      par.Run = [threads](int count, const std::function<void(int)>& task) {
        std::atomic<int> next(0);
        std::vector<std::thread> pool;
        for (int w = 0; w < threads; ++w)
          pool.emplace_back([&] {
            for (int t; (t = next++) < count;)
              task(t);
          });
        for (std::thread& t : pool)
          t.join();
      };
    }
    rc.SetParallelism(par);
    std::vector<double> ms;
    for (int r = 0; r <= repeats; ++r) // the first: warm-up (allocations, page faults)
    {
      rc.InvalidateData();
      const auto start = std::chrono::steady_clock::now();
      const std::string err = rc.Prepare(f);
      const double t = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
      if (!err.empty())
      {
        std::fprintf(stderr, "Prepare failed: %s\n", err.c_str());
        return 1;
      }
      if (r > 0)
        ms.push_back(t);
    }
    std::sort(ms.begin(), ms.end());
    std::printf("| %d | %.1f | %.1f | %d |\n", threads, ms[ms.size() / 2], ms.front(), repeats);
  }
  return 0;
}
