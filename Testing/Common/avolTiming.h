// avolTiming.h: the wall clock and the median the benchmark programs report.
#ifndef avolTiming_h
#define avolTiming_h

#include <algorithm>
#include <chrono>
#include <limits>
#include <vector>

namespace avol
{
namespace timing
{
using Clock = std::chrono::steady_clock;

/// Milliseconds from a to b.
inline double Ms(Clock::time_point a, Clock::time_point b)
{
  return std::chrono::duration<double, std::milli>(b - a).count();
}

/// Median of the values (NaN for none).
inline double Median(std::vector<double> v)
{
  if (v.empty())
  {
    return std::numeric_limits<double>::quiet_NaN();
  }
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}
} // namespace timing
} // namespace avol

#endif
