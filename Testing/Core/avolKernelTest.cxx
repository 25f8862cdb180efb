// Unit tests of the ray-casting core: interpolation, root finding, reclassification, surface
// location, determinism and the agreement of specialized kernels with the reference.
#include "avolInterpolation.h"
#include "avolKernel.h"
#include "avolRayCaster.h"
#include "avolRootFind.h"
#include "avolSortedUnion.h"
#include "avolTestScenes.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <thread>
#include <stdexcept>
#include <functional>
#include <numeric>
#include <chrono>
#include <atomic>
#include <array>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <type_traits>
#include <vector>

using namespace avol;
using avol::test::Image;
using avol::test::MakeFrame;
using avol::test::Volume;

namespace
{

// ---------------------------------------------------------------------------------------------
// Interpolation is exact on linear fields, for every scalar type read in place.

template <class T>
class LinearField : public ::testing::Test
{
};
using ScalarTypes = ::testing::Types<std::uint8_t, std::int16_t, std::uint16_t, float>;
TYPED_TEST_SUITE(LinearField, ScalarTypes);

TYPED_TEST(LinearField, TrilinearBSplineAndGradientsAreExact)
{
  const int dims[3] = { 9, 8, 7 };
  const double a = 10, b = 3, c = 2, d = 5; // values 10 .. 10 + 24 + 14 + 30 fit every type
  Volume<TypeParam> v(dims[0], dims[1], dims[2]);
  v.Fill([&](double i, double j, double k) { return a + b * i + c * j + d * k; },
    [](int, int, int) { return 0; });
  const index_t inc[3] = { 1, dims[0], index_t(dims[0]) * dims[1] };
  CornerSteps steps;
  steps.Set(dims, inc);
  std::mt19937 rng(7);
  // Interior points, so the 4x4x4 block of the B-spline is never clamped.
  std::uniform_real_distribution<double> ux(1.0, dims[0] - 2.0), uy(1.0, dims[1] - 2.0),
    uz(1.0, dims[2] - 2.0);
  for (int n = 0; n < 200; ++n)
  {
    const dvec3 p(ux(rng), uy(rng), uz(rng));
    const Cell cell = LocateCell(p, dims);
    float corner[8];
    Gather8(v.Gray.data(), steps, steps.Offset(cell.Base), corner);
    const double exact = a + b * p.x + c * p.y + d * p.z;
    EXPECT_NEAR(Trilinear(corner, cell.Frac), exact, 1e-4 * exact);
    const vec3 tg = TrilinearGradient(corner, cell.Frac);
    EXPECT_NEAR(tg.x, b, 1e-4);
    EXPECT_NEAR(tg.y, c, 1e-4);
    EXPECT_NEAR(tg.z, d, 1e-4);
    float block[64];
    int idx[3][4];
    Gather64(v.Gray.data(), dims, inc, cell.Base, block, idx);
    vec3 bg;
    // The cubic B-spline reproduces linear polynomials exactly.
    EXPECT_NEAR(BSpline(block, cell.Frac, &bg), exact, 1e-4 * exact);
    EXPECT_NEAR(bg.x, b, 1e-3);
    EXPECT_NEAR(bg.y, c, 1e-3);
    EXPECT_NEAR(bg.z, d, 1e-3);
    const vec3 cd = CentralDifferenceGradient(block, idx, cell.Frac);
    EXPECT_NEAR(cd.x, b, 1e-4);
    EXPECT_NEAR(cd.y, c, 1e-4);
    EXPECT_NEAR(cd.z, d, 1e-4);
  }
}

TYPED_TEST(LinearField, Gather64ReadsTheClampedBlockOverTheWholeRange)
{
  // Values over the type's whole range (the vector path widens 8- and 16-bit rows, signed and
  // unsigned), at every base voxel: the grid's ends clamp the block (rows not contiguous).
  const int dims[3] = { 7, 6, 5 };
  const index_t inc[3] = { 1, dims[0], index_t(dims[0]) * dims[1] };
  std::vector<TypeParam> data(std::size_t(dims[0]) * dims[1] * dims[2]);
  const double lo = std::is_floating_point<TypeParam>::value ? -1e6 : double(std::numeric_limits<TypeParam>::lowest());
  const double hi = std::is_floating_point<TypeParam>::value ? 1e6 : double(std::numeric_limits<TypeParam>::max());
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(lo, hi);
  for (TypeParam& x : data)
  {
    x = TypeParam(u(rng));
  }
  data[8] = TypeParam(lo);
  data[9] = TypeParam(hi);
  for (int z = 0; z < dims[2] - 1; ++z)
  {
    for (int y = 0; y < dims[1] - 1; ++y)
    {
      for (int x = 0; x < dims[0] - 1; ++x)
      {
        const int base[3] = { x, y, z };
        float block[64];
        int idx[3][4];
        Gather64(data.data(), dims, inc, base, block, idx);
        for (int n = 0; n < 64; ++n)
        {
          int v[3];
          for (int a = 0; a < 3; ++a)
          {
            const int i = (a == 0 ? n : (a == 1 ? n / 4 : n / 16)) % 4;
            v[a] = std::min(std::max(base[a] - 1 + i, 0), dims[a] - 1);
            ASSERT_EQ(idx[a][i], v[a]);
          }
          ASSERT_EQ(block[n], float(data[std::size_t(v[0] + inc[1] * v[1] + inc[2] * v[2])]))
            << "base " << x << " " << y << " " << z << ", entry " << n;
        }
      }
    }
  }
}

TEST(Interpolation, SingleSampleAxisIsConstant)
{
  const int dims[3] = { 4, 4, 1 };
  const dvec3 p(1.25, 2.5, 0.4);
  const Cell c = LocateCell(p, dims);
  EXPECT_EQ(c.Base[2], 0);
  EXPECT_EQ(c.Frac[2], 0.f);
  CornerSteps s;
  const index_t inc[3] = { 1, 4, 16 };
  s.Set(dims, inc);
  EXPECT_EQ(s.Step[2], 0);
}

TEST(Interpolation, LocateCellClampsNonFinite)
{
  const int dims[3] = { 5, 5, 5 };
  const Cell c = LocateCell(dvec3(std::nan(""), 1e300, -1e300), dims);
  for (int a = 0; a < 3; ++a)
  {
    EXPECT_GE(c.Base[a], 0);
    EXPECT_LE(c.Base[a], 3);
    EXPECT_GE(c.Frac[a], 0.f);
    EXPECT_LE(c.Frac[a], 1.f);
  }
}

// ---------------------------------------------------------------------------------------------
// Root finders on closed-form profiles.

TEST(PixelResult, ColourBytesRoundAsLround)
{
  // The bytes of a colour component: std::lround(255 v) of v clamped to [0, 1], exactly, also
  // within a few ulps of every rounding boundary (k + 0.5) / 255, and 0 for NaN.
  auto reference = [](float v) {
    return static_cast<unsigned char>(std::lround(255.f * std::min(std::max(v, 0.f), 1.f)));
  };
  std::vector<float> values = { -1.f, -0.f, 0.f, 1e-30f, 1.f, 1.5f, 1e30f };
  for (int k = 0; k <= 255; ++k)
  {
    for (const float centre : { (k + 0.5f) / 255.f, float(k) / 255.f })
    {
      float lo = centre, hi = centre;
      for (int u = 0; u < 4; ++u)
      {
        values.push_back(lo);
        values.push_back(hi);
        lo = std::nextafter(lo, -1.f);
        hi = std::nextafter(hi, 2.f);
      }
    }
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f);
  for (int n = 0; n < 100000; ++n)
    values.push_back(u(rng));
  for (float v : values)
    ASSERT_EQ(int(avol::detail::PixelResult::Byte(v)), int(reference(v))) << v;
  EXPECT_EQ(int(avol::detail::PixelResult::Byte(std::nanf(""))), 0);
}

TEST(FlatBound, TheLargestMagnitudeTimesTheFactorOrTheGlobalBound)
{
  // kFlatGradient times the largest |v| (NaN ignored), or `global` where that is smaller: for
  // the block sizes the kernels pass (64, 8, 6) and other lengths, wherever the largest value,
  // a NaN or an infinity is, and whatever its sign.
  auto flatBound = [](int n, const float* v, float global) {
    using avol::detail::FlatBound;
    switch (n)
    {
      case 0: return FlatBound<0>(v, global);
      case 1: return FlatBound<1>(v, global);
      case 3: return FlatBound<3>(v, global);
      case 4: return FlatBound<4>(v, global);
      case 5: return FlatBound<5>(v, global);
      case 6: return FlatBound<6>(v, global);
      case 8: return FlatBound<8>(v, global);
      case 63: return FlatBound<63>(v, global);
      case 64: return FlatBound<64>(v, global);
    }
    ADD_FAILURE() << "no FlatBound<" << n << ">";
    return 0.f;
  };
  auto reference = [](const std::vector<float>& v, float global) {
    float m = 0;
    for (float x : v)
      m = std::fabs(x) > m ? std::fabs(x) : m;
    return std::min(float(avol::kFlatGradient) * m, global);
  };
  std::mt19937 rng(11);
  std::uniform_real_distribution<float> u(-100.f, 100.f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::nanf("");
  for (int n : { 0, 1, 3, 4, 5, 6, 8, 63, 64 })
  {
    for (int at = 0; at < std::max(n, 1); ++at)
    {
      for (float special : { -1e4f, 1e4f, nan, -inf, -0.f })
      {
        std::vector<float> v(n);
        for (float& x : v)
          x = u(rng);
        if (n)
          v[at] = special;
        for (float global : { inf, 1e-3f, 0.f })
        {
          const float bound = flatBound(n, v.data(), global);
          const float expected = reference(v, global);
          ASSERT_TRUE(bound == expected) << n << " values, " << special << " at " << at << ": " << bound
                                         << " instead of " << expected;
        }
      }
    }
  }
}

TEST(RootFind, LinearFormulaAndPlateau)
{
  EXPECT_DOUBLE_EQ(LinearRoot(-1.0, 3.0), 0.25);
  EXPECT_DOUBLE_EQ(LinearRoot(-2.0, -2.0), 1.0); // g_i == g_{i-1}: no division by zero
  EXPECT_DOUBLE_EQ(LinearRoot(std::nan(""), 1.0), 1.0);
  // An infinite end (a gray value of +-Inf): inf / inf is NaN, the line's root is at the
  // finite end (a NaN here became a NaN position and depth).
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_DOUBLE_EQ(LinearRoot(-inf, 2.0), 1.0);
  EXPECT_DOUBLE_EQ(LinearRoot(-inf, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(LinearRoot(-1.0, inf), 0.0);
  EXPECT_DOUBLE_EQ(LinearRoot(-inf, inf), 0.5);
}

TEST(RootFind, IllinoisOutOfStepsIsNoWorseThanTheLinearStep)
{
  // Regula falsi's estimates approach a convex profile's root from one side: each is at least
  // as close as the linear step. The result after the last step is that estimate (it was the
  // final bracket's midpoint, farther off than the linear step after one or two steps).
  for (const double r : { 0.3718, 0.81, 0.05 })
  {
    auto f = [r](double s) { return std::exp(3.0 * s) - std::exp(3.0 * r); };
    double previous = std::fabs(LinearRoot(f(0), f(1)) - r);
    for (int steps = 0; steps <= 6; ++steps)
    {
      const RootResult il = Illinois(f, f(0), f(1), 0.0, steps, 1e-15);
      const double error = std::fabs(il.S - r);
      EXPECT_LE(error, previous + 1e-15) << "root " << r << ", " << steps << " steps";
      previous = error;
    }
  }
}

// The sparse labels' merge (vtkAttributedVolumeMapper's Compact): the union of two sorted lists
// of distinct values in chunks of at most `grain` values, for lists of every shape.
TEST(SortedUnion, ChunksAreSmallAndMakeTheUnion)
{
  std::mt19937_64 rng(20261218);
  auto sortedDistinct = [&rng](std::size_t n, std::int64_t lo, std::int64_t hi) {
    std::uniform_int_distribution<std::int64_t> u(lo, hi);
    std::vector<std::int64_t> x(n);
    for (std::int64_t& v : x)
      v = u(rng);
    std::sort(x.begin(), x.end());
    x.erase(std::unique(x.begin(), x.end()), x.end());
    return x;
  };
  std::vector<std::int64_t> rising(70000);
  std::iota(rising.begin(), rising.end(), std::int64_t(-(1 << 30)));
  const std::vector<std::int64_t> low(rising.begin(), rising.begin() + 35000), high(rising.begin() + 35000, rising.end());
  const std::vector<std::int64_t> random = sortedDistinct(60000, -1000000, 1000000);
  struct Case
  {
    const char* Name;
    std::vector<std::int64_t> A, B;
  };
  const std::vector<Case> cases = {
    { "disjoint, rising labels (the second list beyond the first)", low, high },
    { "disjoint, the other way", high, low },
    { "one value and a long list", { 5 }, random },
    { "a long list and none", random, {} },
    { "none and a long list", {}, random },
    { "both empty", {}, {} },
    { "equal lists", random, random },
    { "interleaved", sortedDistinct(50000, 0, 200000), sortedDistinct(50000, 0, 200000) },
    { "short and long, overlapping", sortedDistinct(300, 0, 1000), sortedDistinct(80000, 0, 100000) },
    { "every value of one in the other", low, rising },
  };
  for (const Case& k : cases)
  {
    for (std::size_t grain : { std::size_t(2), std::size_t(3), std::size_t(64), std::size_t(1) << 15 })
    {
      SCOPED_TRACE(std::string(k.Name) + ", grain " + std::to_string(grain));
      const std::vector<std::int64_t> splits = avol::UnionSplits(k.A, k.B, grain);
      ASSERT_TRUE(std::adjacent_find(splits.begin(), splits.end(), std::greater_equal<std::int64_t>()) == splits.end())
        << "the cuts increase";
      std::vector<std::int64_t> joined, expected;
      std::size_t largest = 0;
      // Chunks in reverse order, as threads may finish them: each is the same on its own.
      std::vector<std::vector<std::int64_t>> chunks(splits.size() + 1);
      for (std::size_t c = chunks.size(); c-- > 0;)
      {
        avol::UnionChunk(k.A, k.B, splits, c, chunks[c]);
        largest = std::max(largest, chunks[c].size());
      }
      for (const std::vector<std::int64_t>& chunk : chunks)
        joined.insert(joined.end(), chunk.begin(), chunk.end());
      std::set_union(k.A.begin(), k.A.end(), k.B.begin(), k.B.end(), std::back_inserter(expected));
      EXPECT_EQ(joined, expected);
      EXPECT_LE(largest, grain) << "of " << expected.size() << " values";
      // Not more chunks than the lists have cuts: about (|a| + |b|) / (grain / 2).
      EXPECT_LE(chunks.size(), (k.A.size() + k.B.size()) / std::max<std::size_t>(grain / 2, 1) + 1);
    }
  }
}

TEST(RootFind, BisectionAndIllinoisConvergeOnSmoothProfiles)
{
  // A cubic profile like the trilinear interpolant along a ray: root at s = 0.3718.
  const double r = 0.3718;
  auto f = [r](double s) { return (s - r) + 2.0 * (s - r) * (s - r) * (s - r); };
  const double tol = 1e-9;
  const RootResult b = Bisect(f, tol, 100, 1e-15);
  const RootResult il = Illinois(f, f(0), f(1), tol, 100, 1e-15);
  EXPECT_NEAR(b.S, r, 1e-8);
  EXPECT_NEAR(il.S, r, 1e-8);
  // The superlinear finder needs far fewer evaluations for the same tolerance.
  EXPECT_LT(il.Steps, b.Steps / 2);
}

TEST(RootFind, BoundedForUnreachableToleranceAndNaN)
{
  auto f = [](double s) { return s - 0.5000001; };
  // Tolerance 0 can never be met: stops at the step bound or the bracket width.
  const RootResult b = Bisect(f, 0.0, 40, 1e-12);
  EXPECT_LE(b.Steps, 40);
  EXPECT_NEAR(b.S, 0.5000001, 1e-9);
  const RootResult il = Illinois(f, f(0), f(1), 0.0, 40, 1e-12);
  EXPECT_LE(il.Steps, 40);
  EXPECT_NEAR(il.S, 0.5000001, 1e-9);
  auto nan = [](double) { return std::nan(""); };
  const RootResult bn = Bisect(nan, 1e-3, 1000, 1e-9);
  EXPECT_LE(bn.Steps, 40); // the bracket width bound ends it long before the step bound
  EXPECT_GE(bn.S, 0.0);
  EXPECT_LE(bn.S, 1.0);
  const RootResult iln = Illinois(nan, -1.0, 1.0, 1e-3, 1000, 1e-9);
  EXPECT_GE(iln.S, 0.0);
  EXPECT_LE(iln.S, 1.0);
}

// ---------------------------------------------------------------------------------------------
// Reclassification and surface location on 1D profiles (rays along +x, exact answers).

/// A gray ramp g = slope * x along x, constant in y and z, labels by x.
Volume<float> Ramp(double slope, const std::function<int(int)>& labelOfX, int n = 16)
{
  Volume<float> v(n, 6, 6);
  v.Fill([slope](double i, double, double) { return slope * i; },
    [&](int i, int, int) { return labelOfX(i); });
  return v;
}

/// Renders one ray along +x through y = z = 2.5 and returns the hit x (NaN if none).
struct AxisHit
{
  double X = std::nan("");
  int Label = 0;
  vec3 Normal{ 0.f };
};
template <class T, class L>
AxisHit CastAlongX(const Volume<T, L>& v, std::vector<ObjectDesc> objects,
  SurfaceLocator locator = SurfaceLocator::Bisection, double sampleDistance = 0.5)
{
  // A 1x1 image: the single ray goes through the centre of the view.
  Frame f = MakeFrame(v, dvec3(-5, 2.5, 2.5), dvec3(10, 2.5, 2.5), dvec3(0, 0, 1), 0.5, 0.5, 1, 1);
  f.Objects = std::move(objects);
  f.Settings.Locator = locator;
  f.Settings.SampleDistance = sampleDistance;
  f.Settings.Tolerance = 1e-8;
  RayCaster rc;
  EXPECT_EQ(rc.Prepare(f), "");
  Image img = avol::test::Render(rc);
  AxisHit h;
  if (img.Label[0])
  {
    h.X = img.Position[0];
    h.Label = img.Label[0];
    h.Normal = vec3(img.Normal[0], img.Normal[1], img.Normal[2]);
  }
  return h;
}

ObjectDesc Threshold(std::int64_t label, double lo, double hi)
{
  ObjectDesc o;
  o.Label = label;
  o.Lower = lo;
  o.Upper = hi;
  return o;
}

TEST(Reclassify, CounterZeroIsUnclassified)
{
  const Volume<float> v = Ramp(10, [](int) { return 1; });
  const AxisHit h = CastAlongX(v, { Threshold(1, 1000, 2000) });
  EXPECT_TRUE(std::isnan(h.X));
}

TEST(Reclassify, ThresholdSurfaceIsExactOnARamp)
{
  // g = 10 x; object [47, 1000]: the surface is at x = 4.7 whatever the sampling.
  const Volume<float> v = Ramp(10, [](int) { return 1; });
  for (double dt : { 0.5, 0.37, 0.1 })
  {
    const AxisHit h = CastAlongX(v, { Threshold(1, 47, 1000) }, SurfaceLocator::Bisection, dt);
    EXPECT_NEAR(h.X, 4.7, 1e-5) << "dt " << dt;
    EXPECT_EQ(h.Label, 1);
    EXPECT_NEAR(h.Normal.x, -1.f, 1e-5f); // toward the viewer at -x
    const AxisHit l = CastAlongX(v, { Threshold(1, 47, 1000) }, SurfaceLocator::Linear, dt);
    EXPECT_NEAR(l.X, 4.7, 1e-5) << "linear is exact on a linear profile";
    const AxisHit i = CastAlongX(v, { Threshold(1, 47, 1000) }, SurfaceLocator::Illinois, dt);
    EXPECT_NEAR(i.X, 4.7, 1e-5);
  }
  // Without location the hit is the first sample inside: on the sample lattice, past 4.7.
  const AxisHit n = CastAlongX(v, { Threshold(1, 47, 1000) }, SurfaceLocator::None, 0.5);
  EXPECT_GT(n.X, 4.7);
  EXPECT_LT(n.X, 4.7 + 0.5 + 1e-9);
}

TEST(Reclassify, UpperBoundIsTheThresholdWhenComingFromAbove)
{
  // g = 150 - 10 x: the ray starts above the range [0, 103] and enters it at x = 4.7.
  Volume<float> v(16, 6, 6);
  v.Fill([](double i, double, double) { return 150 - 10 * i; }, [](int, int, int) { return 3; });
  const AxisHit h = CastAlongX(v, { Threshold(3, 0, 103) });
  EXPECT_NEAR(h.X, 4.7, 1e-5);
}

TEST(Reclassify, TouchingRangesGiveOneBoundary)
{
  // Two objects whose ranges touch at 70: object 1 [0, 70), object 2 [70, 1000]; labels
  // change at x = 5 (label 1 below), the gray boundary is at x = 7.
  const Volume<float> v = Ramp(10, [](int i) { return i < 5 ? 1 : 2; });
  std::vector<ObjectDesc> objs = { Threshold(1, 0, 69.999), Threshold(2, 70, 1000) };
  objs[0].Visible = false;
  const AxisHit h = CastAlongX(v, objs);
  EXPECT_NEAR(h.X, 7.0, 1e-5);
  EXPECT_EQ(h.Label, 2);
}

TEST(Reclassify, GapLeavesUnclassifiedSpaceBetweenTwoSurfaces)
{
  // Ranges [0, 40] and [60, 1000] with a gap; labels change at x = 5.
  const Volume<float> v = Ramp(10, [](int i) { return i < 5 ? 1 : 2; });
  std::vector<ObjectDesc> objs = { Threshold(1, 0, 40), Threshold(2, 60, 1000) };
  objs[0].Visible = false;
  const AxisHit h = CastAlongX(v, objs);
  EXPECT_NEAR(h.X, 6.0, 1e-5); // the front-facing surface of object 2
  objs[0].Visible = true;
  objs[1].Visible = false;
  // Object 1 starts at the volume's entry (x = 0): a cut face there, normal toward the viewer.
  const AxisHit first = CastAlongX(v, objs);
  EXPECT_NEAR(first.X, 0.0, 1e-9);
  EXPECT_NEAR(first.Normal.x, -1.f, 1e-6f);
}

TEST(Reclassify, OverlapRuleOneLocatesTheSurfaceOnTheEnteredRange)
{
  // Object 1 [0, 200] (hidden) up to x = 5 and object 2 [56, 200] from x = 6 overlap; g = 10 x.
  // Where both labels are around and both ranges hold g, the label indicator classifies (§2.2):
  // object 2 from x = 5.5 on. At the first sample of object 2 the sample before lies outside
  // its range (g < 56) wherever the samples fall: its surface is its threshold, x = 5.6 (rule 1).
  const Volume<float> v = Ramp(10, [](int i) { return i <= 5 ? 1 : 2; });
  std::vector<ObjectDesc> objs = { Threshold(1, 0, 200), Threshold(2, 56, 200) };
  objs[0].Visible = false;
  for (const double dt : { 0.5, 0.2, 0.1, 0.03 })
  {
    const AxisHit h = CastAlongX(v, objs, SurfaceLocator::Bisection, dt);
    EXPECT_EQ(h.Label, 2);
    EXPECT_NEAR(h.X, 5.6, 1e-5) << "sample distance " << dt;
  }
  // With its range entered before its labels (object 2 from g = 50), no threshold separates the
  // two: the boundary is the indicator's 0.5 level, x = 5.5 (rule 3).
  objs[1].Lower = 50;
  for (const double dt : { 0.5, 0.2, 0.1, 0.03 })
  {
    const AxisHit h = CastAlongX(v, objs, SurfaceLocator::Bisection, dt);
    EXPECT_EQ(h.Label, 2);
    EXPECT_NEAR(h.X, 5.5, 1e-5) << "sample distance " << dt;
  }
}

TEST(Reclassify, AnObjectWhoseRangeIsEnteredBeforeItsLabelsStartsOnce)
{
  // Object 1 [40, 200] (hidden) up to x = 10 and object 2 [100, 255] (half transparent) from
  // x = 11; g = 100 + 10 (x - 10.1): object 2's range is entered at x = 10.1, before its label
  // indicator reaches 0.5 at x = 10.5. Samples in between hold both labels and both ranges.
  // The class taken there by the range the ray had just entered was handed back to object 1 by
  // the next sample's indicator, and object 2 began again at 10.5 (at sample distances below
  // the gap): two surfaces, composited twice (alpha 0.75 instead of 0.5). Now one, at 10.5.
  Volume<float> v(20, 6, 6);
  v.Fill([](double i, double, double) { return 100 + 10 * (i - 10.1); },
    [](int i, int, int) { return i <= 10 ? 1 : 2; });
  std::vector<ObjectDesc> objs = { Threshold(1, 40, 200), Threshold(2, 100, 255) };
  objs[0].Visible = false;
  objs[1].Opacity = 0.5;
  for (const double dt : { 0.5, 0.2, 0.1, 0.05 })
  {
    Frame f = MakeFrame(v, dvec3(-5, 2.5, 2.5), dvec3(10, 2.5, 2.5), dvec3(0, 0, 1), 0.5, 0.5, 1, 1);
    f.Objects = objs;
    f.Settings.SampleDistance = dt;
    f.Settings.Tolerance = 1e-8;
    RayCaster rc;
    ASSERT_EQ(rc.Prepare(f), "");
    const Image img = avol::test::Render(rc);
    EXPECT_EQ(img.Stats.Hits, 1u) << "sample distance " << dt;
    EXPECT_EQ(img.Color[3], 128) << "sample distance " << dt;
    EXPECT_EQ(img.Label[0], 2);
    EXPECT_NEAR(img.Position[0], 10.5, 1e-5) << "sample distance " << dt; // rule 3
  }
}

TEST(Reclassify, ManualObjectsUseTheLabelIndicator)
{
  // Constant gray (no boundary); label 4 for x >= 6: indicator 0.5 at x = 5.5.
  Volume<float> v(16, 6, 6);
  v.Fill([](double, double, double) { return 100; }, [](int i, int, int) { return i >= 6 ? 4 : 0; });
  ObjectDesc m;
  m.Label = 4;
  m.Manual = true;
  const AxisHit h = CastAlongX(v, { m });
  EXPECT_EQ(h.Label, 4);
  EXPECT_NEAR(h.X, 5.5, 1e-5);
  EXPECT_NEAR(h.Normal.x, -1.f, 1e-5f);
}

TEST(Reclassify, RuleThreeUsesAttributeInterpolationWhenNoThresholdSeparates)
{
  // Two threshold objects with the same range (gyri of the gray matter): no threshold
  // separates them, so their boundary is the 0.5 level of the label indicator, x = 6.5.
  Volume<float> v(16, 6, 6);
  v.Fill([](double, double, double) { return 100; }, [](int i, int, int) { return i >= 7 ? 2 : 1; });
  std::vector<ObjectDesc> objs = { Threshold(1, 50, 150), Threshold(2, 50, 150) };
  objs[0].Visible = false;
  const AxisHit h = CastAlongX(v, objs);
  EXPECT_EQ(h.Label, 2);
  EXPECT_NEAR(h.X, 6.5, 1e-5);
}

TEST(Reclassify, NaNAndInfinityClassifyAsNothing)
{
  Volume<float> v(16, 6, 6);
  v.Fill([](double i, double, double) { return i < 8 ? std::nan("") : (i < 10 ? INFINITY : 100.0); },
    [](int, int, int) { return 1; });
  Frame f = MakeFrame(v, dvec3(-5, 2.5, 2.5), dvec3(10, 2.5, 2.5), dvec3(0, 0, 1), 3, 3, 8, 8);
  f.Objects = { Threshold(1, 50, 1e30) };
  RayCaster rc;
  ASSERT_EQ(rc.Prepare(f), "");
  const Image img = avol::test::Render(rc);
  for (std::size_t p = 0; p < img.Label.size(); ++p)
  {
    for (int k = 0; k < 3; ++k)
    {
      ASSERT_TRUE(std::isfinite(img.Position[3 * p + k]));
      ASSERT_TRUE(std::isfinite(img.Normal[3 * p + k]));
    }
    if (img.Label[p])
    {
      // The cells that touch x = 9 (Inf) or x < 8 (NaN) interpolate to non-finite values.
      EXPECT_GE(img.Position[3 * p], 10.0 - 1e-9);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// A partial-volume sphere: accuracy, determinism, skipping and the reference kernel.

struct SphereScene
{
  // Testing/ACCURACY.md's sphere: R = 16 voxels, centre off the grid by (0.31, -0.17, 0.43).
  Volume<std::uint8_t> V{ 48, 48, 48 };
  dvec3 Centre{ 24.31, 23.83, 24.43 };
  double Radius = 16;

  SphereScene()
  {
    // Gray = 200 x coverage of the voxel box (4^3 supersampling); label = the centre's.
    const int n = 4;
    V.Fill(
      [&](double i, double j, double k) {
        int inside = 0;
        for (int c = 0; c < n; ++c)
          for (int b = 0; b < n; ++b)
            for (int a = 0; a < n; ++a)
            {
              const dvec3 q(i - 0.5 + (a + 0.5) / n, j - 0.5 + (b + 0.5) / n, k - 0.5 + (c + 0.5) / n);
              inside += glm::length(q - Centre) < Radius;
            }
        return std::lround(200.0 * inside / (n * n * n));
      },
      [&](int i, int j, int k) { return glm::length(dvec3(i, j, k) - Centre) < Radius ? 1 : 0; });
  }

  Frame View(int pixels) const
  {
    Frame f = MakeFrame(V, Centre + dvec3(-40, -13, 9), Centre, dvec3(0, 0, 1), Radius * 1.2,
      Radius * 1.2, pixels, pixels);
    ObjectDesc s = Threshold(1, 100, 255);
    f.Objects = { s };
    f.Settings.SampleDistance = 0.25;
    return f;
  }

  struct Errors
  {
    double PositionRms = 0, NormalMean = 0;
    int Hits = 0;
  };
  Errors Measure(const Image& img) const
  {
    Errors e;
    double sum2 = 0, sumAngle = 0;
    for (std::size_t p = 0; p < img.Label.size(); ++p)
    {
      if (!img.Label[p])
        continue;
      const dvec3 x(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]);
      const double d = glm::length(x - Centre) - Radius;
      sum2 += d * d;
      const dvec3 n(img.Normal[3 * p], img.Normal[3 * p + 1], img.Normal[3 * p + 2]);
      const double c = glm::dot(glm::normalize(n), glm::normalize(x - Centre));
      sumAngle += std::acos(std::min(1.0, std::max(-1.0, c))) * 180.0 / glm::pi<double>();
      ++e.Hits;
    }
    e.PositionRms = std::sqrt(sum2 / std::max(e.Hits, 1));
    e.NormalMean = sumAngle / std::max(e.Hits, 1);
    return e;
  }
};

TEST(Sphere, ReclassificationIsSubvoxelAccurateAndClassicalModesAreNot)
{
  SphereScene scene;
  RayCaster rc;
  Frame f = scene.View(96);
  ASSERT_EQ(rc.Prepare(f), "");
  const SphereScene::Errors e = scene.Measure(avol::test::Render(rc));
  EXPECT_GT(e.Hits, 4000);
  EXPECT_LT(e.PositionRms, 0.05);
  EXPECT_LT(e.NormalMean, 3.0);

  f.Settings.Mode = RenderMode::VoxelDDA;
  ASSERT_EQ(rc.Prepare(f), "");
  const SphereScene::Errors dda = scene.Measure(avol::test::Render(rc));
  f.Settings.Mode = RenderMode::PointNearest;
  ASSERT_EQ(rc.Prepare(f), "");
  const SphereScene::Errors nearest = scene.Measure(avol::test::Render(rc));
  EXPECT_GT(dda.PositionRms, 5 * e.PositionRms);
  EXPECT_GT(nearest.PositionRms, 5 * e.PositionRms);
}

void ExpectSameImage(const Image& a, const Image& b, double positionTolerance = 0.0)
{
  ASSERT_EQ(a.Label, b.Label);
  for (std::size_t i = 0; i < a.Color.size(); ++i)
  {
    ASSERT_LE(std::abs(int(a.Color[i]) - int(b.Color[i])), positionTolerance > 0 ? 1 : 0) << i;
  }
  for (std::size_t i = 0; i < a.Position.size(); ++i)
  {
    ASSERT_LE(std::fabs(a.Position[i] - b.Position[i]), positionTolerance) << i;
  }
}

TEST(Sphere, ImageDoesNotDependOnTilesOrTheirOrder)
{
  SphereScene scene;
  RayCaster rc;
  ASSERT_EQ(rc.Prepare(scene.View(64)), "");
  const Image a = avol::test::Render(rc, 16, false);
  const Image b = avol::test::Render(rc, 7, true);
  ExpectSameImage(a, b);
  EXPECT_EQ(a.Depth, b.Depth);
  EXPECT_EQ(a.Normal, b.Normal);
}

TEST(Sphere, EmptySpaceSkippingChangesNothingButTheWork)
{
  SphereScene scene;
  RayCaster rc;
  Frame f = scene.View(64);
  ASSERT_EQ(rc.Prepare(f), "");
  const Image skipped = avol::test::Render(rc);
  f.Settings.EmptySpaceSkipping = false;
  ASSERT_EQ(rc.Prepare(f), "");
  const Image full = avol::test::Render(rc);
  ExpectSameImage(skipped, full);
  EXPECT_GT(skipped.Stats.SkippedCells, 0u);
  EXPECT_EQ(full.Stats.SkippedCells, 0u);
  EXPECT_LT(skipped.Stats.Samples, full.Stats.Samples);
}

TEST(Sphere, NormalsAreOutwardAlsoAtTheSilhouette)
{
  // The Normal array holds the outward normal. At a grazing ray the estimated one may point a
  // little away from the viewer: it was turned toward the viewer then, 180 degrees off the true
  // normal (46 of the 127 768 hits of these twelve views around the sphere). Now none is more
  // than 30 degrees off, and the few beyond the silhouette are reported as they are.
  SphereScene scene;
  RayCaster rc;
  int hits = 0, reversed = 0, beyond = 0;
  double worst = 0;
  for (int view = 0; view < 12; ++view)
  {
    const double a = glm::radians(30.0 * view + 7.0);
    const dvec3 eye = scene.Centre + dvec3(40 * std::cos(a), 40 * std::sin(a), 12 * std::sin(3 * a));
    Frame f = MakeFrame(scene.V, eye, scene.Centre, dvec3(0, 0, 1), scene.Radius * 1.1, scene.Radius * 1.1, 128, 128);
    f.Objects = { Threshold(1, 100, 255) };
    ASSERT_EQ(rc.Prepare(f), "");
    const Image img = avol::test::Render(rc);
    const dvec3 dir = glm::normalize(scene.Centre - eye);
    for (std::size_t p = 0; p < img.Label.size(); ++p)
    {
      if (!img.Label[p])
        continue;
      const dvec3 x(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]);
      const dvec3 n(img.Normal[3 * p], img.Normal[3 * p + 1], img.Normal[3 * p + 2]);
      const double angle = glm::degrees(std::acos(std::min(1.0, std::max(-1.0, glm::dot(n, glm::normalize(x - scene.Centre))))));
      worst = std::max(worst, angle);
      reversed += angle > 90;
      beyond += glm::dot(n, dir) > 0; // (a perspective ray's direction is within a few degrees)
      ++hits;
    }
  }
  EXPECT_GT(hits, 50000);
  EXPECT_EQ(reversed, 0) << "of " << hits << " hits";
  EXPECT_LT(worst, 30.0);
  EXPECT_GT(beyond, 0) << "no grazing normal beyond the silhouette: the case is not exercised";
}

TEST(Sphere, SpecializedKernelsEqualTheReference)
{
  SphereScene scene;
  for (Reconstruction k : { Reconstruction::Trilinear, Reconstruction::CubicBSpline })
  {
    for (SurfaceLocator l : { SurfaceLocator::Linear, SurfaceLocator::Bisection, SurfaceLocator::Illinois })
    {
      RayCaster rc;
      Frame f = scene.View(48);
      f.Settings.Kernel = k;
      f.Settings.Locator = l;
      ASSERT_EQ(rc.Prepare(f), "");
      const std::string name = rc.GetKernelName();
      const Image fast = avol::test::Render(rc);
      f.Settings.ReferenceKernel = true;
      ASSERT_EQ(rc.Prepare(f), "");
      EXPECT_NE(name, rc.GetKernelName());
      const Image ref = avol::test::Render(rc);
      ExpectSameImage(fast, ref, 1e-5);
    }
  }
}

TEST(Sphere, ColourChangesKeepTheAccelerationStructures)
{
  SphereScene scene;
  RayCaster rc;
  Frame f = scene.View(16);
  ASSERT_EQ(rc.Prepare(f), "");
  EXPECT_EQ(rc.GetDataBuilds(), 1);
  EXPECT_EQ(rc.GetTableBuilds(), 1);
  f.Objects[0].Color[0] = 0.2f;
  ASSERT_EQ(rc.Prepare(f), "");
  EXPECT_EQ(rc.GetTableBuilds(), 1);
  f.Objects[0].Lower = 120;
  ASSERT_EQ(rc.Prepare(f), "");
  EXPECT_EQ(rc.GetTableBuilds(), 2);
  EXPECT_EQ(rc.GetDataBuilds(), 1);
  rc.InvalidateData();
  ASSERT_EQ(rc.Prepare(f), "");
  EXPECT_EQ(rc.GetDataBuilds(), 2);
}

TEST(Sphere, TheTablesPartStoppedOrThrownIsMadeAgain)
{
  // A table whose labels changed (an object of a label the data lacks) has its gray ranges made
  // again; stopped in its activation or in those ranges, or left by an exception of the
  // progress callback there, it leaves the ranges half made. The next Prepare, of the table
  // before, must make them again: the same ranges, tolerances and image as at first. (The
  // key of the ranges once named them until the ranges were complete: after an exception,
  // the table before found its key and kept NaN ranges.) No data change: the activation
  // reports up to 0.25, the ranges the rest.
  SphereScene scene;
  RayCaster rc;
  const Frame f = scene.View(32);
  ASSERT_EQ(rc.Prepare(f), "");
  const std::vector<std::array<double, 2>> ranges = rc.OwnRanges;
  const std::vector<double> widths = rc.ToleranceWidths;
  const Image first = avol::test::Render(rc);
  ASSERT_GE(ranges.size(), 2u);
  ASSERT_TRUE(std::isfinite(ranges[1][0]) && std::isfinite(ranges[1][1]));
  Frame other = f;
  other.Objects.push_back(Threshold(7, 0, 255));
  struct Case
  {
    const char* Where;
    double From; // the first report at or beyond it stops or throws
    bool Throws;
  };
  for (const Case& c : { Case{ "the activation", 0.0, false }, Case{ "the gray ranges", 0.3, false },
         Case{ "the activation", 0.0, true }, Case{ "the gray ranges", 0.3, true } })
  {
    Parallelism par;
    bool reached = false;
    par.Progress = [&](double at) {
      if (at < c.From)
        return true;
      reached = true;
      if (c.Throws)
        throw std::runtime_error("observer");
      return false;
    };
    rc.SetParallelism(par);
    if (c.Throws)
      EXPECT_THROW(rc.Prepare(other), std::runtime_error) << c.Where;
    else
      EXPECT_EQ(rc.Prepare(other), RayCaster::Aborted) << c.Where;
    EXPECT_TRUE(reached) << c.Where;
    rc.SetParallelism(Parallelism());
    ASSERT_EQ(rc.Prepare(f), "") << c.Where;
    ASSERT_EQ(rc.OwnRanges.size(), ranges.size());
    for (std::size_t o = 1; o < ranges.size(); ++o)
      EXPECT_TRUE(rc.OwnRanges[o] == ranges[o]) << c.Where << (c.Throws ? ", thrown" : ", stopped") << ": object " << o
                                                << "'s range " << rc.OwnRanges[o][0] << " .. " << rc.OwnRanges[o][1];
    EXPECT_EQ(rc.ToleranceWidths, widths) << c.Where;
    ExpectSameImage(avol::test::Render(rc), first);
  }
}

TEST(Sphere, ClassicalModesClassifyEachObjectOnItsOwnVolume)
{
  // The sphere's object is classified on a second volume; the first holds nothing in its
  // range. Every mode finds the sphere (the classical ones once read volume 0 for all).
  SphereScene scene;
  Volume<std::uint8_t> empty = scene.V;
  std::fill(empty.Gray.begin(), empty.Gray.end(), std::uint8_t(0));
  Frame f = scene.View(48);
  f.NumberOfVolumes = 2;
  f.Gray[1] = f.Gray[0];
  f.Gray[0].Data = empty.Gray.data();
  f.Objects[0].Volume = 1;
  for (RenderMode m : { RenderMode::Reclassify, RenderMode::VoxelDDA, RenderMode::PointNearest })
  {
    f.Settings.Mode = m;
    RayCaster rc;
    ASSERT_EQ(rc.Prepare(f), "");
    const SphereScene::Errors e = scene.Measure(avol::test::Render(rc));
    EXPECT_GT(e.Hits, 1000) << rc.GetKernelName();
    EXPECT_LT(e.PositionRms, 1.0) << rc.GetKernelName();
  }
}

TEST(Sphere, NormalsDoNotDependOnThePixelsRenderedBefore)
{
  // The kernel keeps the last gradient's 4x4x4 gray block for the next surface point in the
  // same cell (neighbouring pixels, about two a voxel). Two halves of the sphere (by y) are
  // two objects classified on two volumes whose gradients differ (the second tilted along z):
  // along a row the rays cross from one to the other within a cell. Tiles of one pixel (no
  // block carried over) must give the very normals of 16-pixel tiles.
  SphereScene scene;
  Frame f = scene.View(96);
  const int n = scene.V.Dims[0];
  std::vector<std::uint8_t> tilted(scene.V.Gray.size()), labels(scene.V.Labels.size());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
      {
        const std::size_t v = scene.V.Index(i, j, k);
        tilted[v] = std::uint8_t(std::min(255, std::max(0, int(scene.V.Gray[v]) + 4 * (k - 24))));
        labels[v] = scene.V.Labels[v] ? (j < 24 ? 1 : 2) : 0;
      }
  f.Labels.Data = labels.data();
  f.Labels.Range[1] = 2;
  f.NumberOfVolumes = 2;
  f.Gray[1] = f.Gray[0];
  f.Gray[1].Data = tilted.data();
  const auto range = std::minmax_element(tilted.begin(), tilted.end());
  f.Gray[1].Range[0] = *range.first;
  f.Gray[1].Range[1] = *range.second;
  ObjectDesc second = Threshold(2, 100, 255);
  second.Volume = 1;
  f.Objects.push_back(second);
  RayCaster rc;
  ASSERT_EQ(rc.Prepare(f), "");
  const Image tiled = avol::test::Render(rc, 16, false);
  const Image single = avol::test::Render(rc, 1, true);
  EXPECT_EQ(tiled.Normal, single.Normal);
  EXPECT_EQ(tiled.Label, single.Label);
  // Both objects are seen, side by side in some row.
  int borders = 0;
  for (int y = 0; y < f.Height; ++y)
    for (int x = 1; x < f.Width; ++x)
    {
      const std::size_t p = std::size_t(y) * f.Width + x;
      borders += tiled.Label[p] && tiled.Label[p - 1] && tiled.Label[p] != tiled.Label[p - 1];
    }
  EXPECT_GT(borders, 10);
}

TEST(Prepare, RejectsBadFramesWithAMessage)
{
  SphereScene scene;
  RayCaster rc;
  Frame f = scene.View(8);
  Frame bad = f;
  bad.Settings.SampleDistance = 0;
  EXPECT_NE(rc.Prepare(bad).find("sample distance"), std::string::npos);
  bad = f;
  bad.Settings.Tolerance = -1;
  EXPECT_NE(rc.Prepare(bad).find("tolerance"), std::string::npos);
  bad = f;
  bad.Objects[0].Lower = 300;
  EXPECT_NE(rc.Prepare(bad).find("lower bound"), std::string::npos);
  bad = f;
  bad.Labels.Data = nullptr;
  EXPECT_NE(rc.Prepare(bad), "");
  bad = f;
  bad.Gray[0].Dims[0] = 3;
  EXPECT_NE(rc.Prepare(bad).find("grid"), std::string::npos);
  // A sample distance so small that the lattice index along a ray would leave the range
  // where it is exact (2^52 samples between the near and the far plane).
  bad = f;
  bad.Settings.SampleDistance = 1e-18;
  EXPECT_NE(rc.Prepare(bad).find("sample distance"), std::string::npos);
  // A sample distance that would cut rays inside the volume short: more than 2^24 samples
  // along its longest diagonal (81 voxels) is refused; a little less renders.
  bad = f;
  bad.Settings.SampleDistance = 4.8e-6;
  EXPECT_NE(rc.Prepare(bad).find("too small for the volume"), std::string::npos);
  bad.Settings.SampleDistance = 4.9e-6;
  EXPECT_EQ(rc.Prepare(bad), "");
  // A near plane 1e14 voxels away (a spacing of 1e-12 along x): index-space rays would lose
  // subvoxel precision.
  bad = f;
  bad.IndexToWorld = f.IndexToWorld * glm::scale(dmat4(1.0), dvec3(1e-12, 1, 1));
  bad.WorldToIndex = glm::inverse(bad.IndexToWorld);
  EXPECT_NE(rc.Prepare(bad).find("precision"), std::string::npos);
  // Nothing is rendered after a failed Prepare.
  Image img;
  const Buffers b = img.Bind(8, 8);
  rc.RenderTile(Tile{ 0, 0, 8, 8 }, b, img.Stats);
  EXPECT_EQ(img.Stats.Rays, 0u);
}

} // namespace

namespace
{

/// Views of byte labels (0 .. labelMax) and byte gray values on a contiguous x-fastest grid.
void ByteViews(const std::vector<std::uint8_t>& labels, const std::vector<std::uint8_t>& gray, const int dims[3],
  std::int64_t labelMax, LabelView& lv, VolumeView& gv)
{
  lv.Data = labels.data();
  lv.Type = LabelType::UInt8;
  lv.Range[0] = 0;
  lv.Range[1] = labelMax;
  gv.Data = gray.data();
  gv.Type = ScalarType::UInt8;
  for (int a = 0; a < 3; ++a)
  {
    lv.Dims[a] = gv.Dims[a] = dims[a];
  }
  lv.Inc[0] = gv.Inc[0] = 1;
  lv.Inc[1] = gv.Inc[1] = dims[0];
  lv.Inc[2] = gv.Inc[2] = index_t(dims[0]) * dims[1];
}

/// visit(c, lo, hi) for every macro-cell c of a grid of `cd` cells over `dims` voxels, with the
/// voxels [lo, hi] (per axis) its samples can touch: [4c - 1, 4c + 5], clipped.
template <class Visit>
void ForEachCellSpan(const int cd[3], const int dims[3], Visit&& visit)
{
  for (int cz = 0; cz < cd[2]; ++cz)
    for (int cy = 0; cy < cd[1]; ++cy)
      for (int cx = 0; cx < cd[0]; ++cx)
      {
        const int c[3] = { cx, cy, cz };
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a)
        {
          lo[a] = std::max(4 * c[a] - 1, 0);
          hi[a] = std::min(4 * c[a] + 5, dims[a] - 1);
        }
        visit(c, lo, hi);
      }
}

TEST(MacroCells, SummariesAndLeapsEqualABruteForceScan)
{
  // Cells of 4^3 interpolation cells over a grid that is no multiple of 4: each cell's
  // uniform label and Chebyshev distance to the active cells, against a direct scan of the
  // voxels its samples can touch ([4c - 1, 4c + 5] per axis, clipped) and a direct search of
  // the nearest active cell. Scattered labels, a uniform block, a hidden object, a manual one.
  // Labelled voxels 0.04 % (1) and 0.4 % (10) of the grid: long leaps and short ones.
  for (const unsigned density : { 1u, 10u })
  {
    SCOPED_TRACE("density " + std::to_string(density));
    const int dims[3] = { 61, 22, 45 };
    const std::size_t n = std::size_t(dims[0]) * dims[1] * dims[2];
    std::vector<std::uint8_t> labels(n, 0), gray(n);
    std::mt19937 rng(20261217 + density);
    for (std::size_t v = 0; v < n; ++v)
    {
      gray[v] = std::uint8_t(rng() % 256);
      const unsigned r = rng() % 20000;
      labels[v] = r < 4 * density ? 1 : (r < 6 * density ? 3 : (r < 8 * density ? 4 : 0));
    }
    for (int z = 20; z < 33; ++z)
      for (int y = 4; y < 17; ++y)
        for (int x = 30; x < 50; ++x)
          labels[(std::size_t(z) * dims[1] + y) * dims[0] + x] = 2;
    LabelView lv;
    VolumeView gv;
    ByteViews(labels, gray, dims, 4, lv, gv);
    std::vector<ObjectDesc> objects(5); // [0]: the placeholder of "no object"
    for (int o = 1; o <= 4; ++o)
    {
      objects[o].Label = o;
    }
    objects[1].Lower = 250, objects[1].Upper = 255; // active where a 1 meets a gray value >= 250
    objects[2].Lower = 0, objects[2].Upper = 255;
    objects[3].Lower = 0, objects[3].Upper = 255;
    objects[3].Visible = false; // hidden: never active
    objects[4].Manual = true;   // manual: active wherever its label is
    MacroCells cells;
    cells.Build(lv, &gv, 1);
    cells.Activate(objects);
    const int* cd = cells.CellDims();
    ASSERT_EQ(cd[0], 15);
    ASSERT_EQ(cd[1], 6);
    ASSERT_EQ(cd[2], 11);
    std::vector<int> active;
    int uniformWrong = 0;
    ForEachCellSpan(cd, dims, [&](const int c[3], const int lo[3], const int hi[3]) {
          float gmin = 1e9f, gmax = -1e9f;
          std::set<int> present;
          for (int z = lo[2]; z <= hi[2]; ++z)
            for (int y = lo[1]; y <= hi[1]; ++y)
              for (int x = lo[0]; x <= hi[0]; ++x)
              {
                const std::size_t v = (std::size_t(z) * dims[1] + y) * dims[0] + x;
                gmin = std::min(gmin, float(gray[v]));
                gmax = std::max(gmax, float(gray[v]));
                present.insert(labels[v]);
              }
          bool on = false;
          for (int l : present)
            for (int o = 1; o <= 4; ++o)
              // A label's signature bit stands for every object label of that bit.
              if (LabelBit(l) == LabelBit(o) && objects[o].Visible &&
                (objects[o].Manual || RangeMeets(gmin, gmax, float(objects[o].Lower), float(objects[o].Upper))))
                on = true;
          const std::size_t i = cells.Index(c);
          if (on)
            active.push_back(int(i));
          const std::uint32_t uniform = present.size() == 1 ? std::uint32_t(*present.begin()) : MacroCells::Mixed;
          uniformWrong += cells.UniformLabel(i) != uniform;
        });
    EXPECT_EQ(uniformWrong, 0);
    int leapWrong = 0, uniformCells = 0, farthest = 0;
    for (int cz = 0; cz < cd[2]; ++cz)
      for (int cy = 0; cy < cd[1]; ++cy)
        for (int cx = 0; cx < cd[0]; ++cx)
        {
          const int c[3] = { cx, cy, cz };
          int best = MacroCells::MaxLeap;
          for (int i : active)
          {
            const int q[3] = { i % cd[0], i / cd[0] % cd[1], i / (cd[0] * cd[1]) };
            best = std::min(best, std::max({ std::abs(q[0] - cx), std::abs(q[1] - cy), std::abs(q[2] - cz) }));
          }
          leapWrong += cells.Leap(cells.Index(c)) != best;
          farthest = std::max(farthest, best);
          uniformCells += cells.UniformLabel(cells.Index(c)) != MacroCells::Mixed;
        }
    EXPECT_EQ(leapWrong, 0);
    // The scene has both kinds of cells, and leaps of several cells.
    EXPECT_GT(active.size(), 20u);
    EXPECT_LT(active.size(), std::size_t(cd[0]) * cd[1] * cd[2] * (density == 1 ? 5 : 9) / 10);
    EXPECT_GT(uniformCells, 10);
    EXPECT_GE(farthest, density == 1 ? 3 : 1);
  }
}

// ForReporting with RunPolling (threads whose caller only waits, as VTK's STDThread backend's):
// the reports rise, come from the calling thread only, end at 1 exactly once; a false one
// skips the tasks not yet started; an exception of the progress callback reaches the caller
// after the tasks' threads have ended.
TEST(Parallelism, ForReportingWithPollingReportsFromTheCallingThread)
{
  Parallelism par;
  par.Workers = 2;
  par.Run = [](int count, const std::function<void(int)>& task) {
    std::atomic<int> next(0);
    std::thread a([&] {
      for (int t; (t = next++) < count;)
        task(t);
    });
    std::thread b([&] {
      for (int t; (t = next++) < count;)
        task(t);
    });
    a.join();
    b.join();
  };
  // As the mapper's: the tasks on a helper thread, the caller polling until they end.
  par.RunPolling = [run = par.Run](int count, const std::function<void(int)>& task, const std::function<void()>& poll) {
    std::atomic<bool> finished(false);
    std::thread helper([&] {
      run(count, task);
      finished = true;
    });
    std::exception_ptr failure;
    while (!finished.load())
    {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      try
      {
        if (!failure)
          poll();
      }
      catch (...)
      {
        failure = std::current_exception();
      }
    }
    helper.join();
    if (!failure)
      poll();
    if (failure)
      std::rethrow_exception(failure);
  };
  const std::thread::id caller = std::this_thread::get_id();
  std::vector<double> reports;
  bool elsewhere = false;
  std::atomic<int> ran(0);
  auto slowTask = [&ran](int) { // 40 of them: 0.1 s on two threads
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
    ++ran;
  };
  par.Progress = [&](double f) {
    elsewhere |= std::this_thread::get_id() != caller;
    reports.push_back(f);
    return true;
  };
  EXPECT_TRUE(par.ForReporting(40, slowTask));
  EXPECT_EQ(ran.load(), 40);
  ASSERT_FALSE(reports.empty());
  EXPECT_GE(reports.size(), 2u) << "reports while the tasks run, not only at the end";
  EXPECT_FALSE(elsewhere);
  EXPECT_EQ(reports.back(), 1.0);
  EXPECT_EQ(std::count(reports.begin(), reports.end(), 1.0), 1);
  EXPECT_TRUE(std::is_sorted(reports.begin(), reports.end()) &&
    std::adjacent_find(reports.begin(), reports.end()) == reports.end());
  // Stopped at the first report: the tasks not yet started are skipped.
  ran = 0;
  reports.clear();
  par.Progress = [&](double f) {
    reports.push_back(f);
    return false;
  };
  EXPECT_FALSE(par.ForReporting(40, slowTask));
  EXPECT_EQ(reports.size(), 1u);
  EXPECT_LT(ran.load(), 40);
  // A throwing callback: its exception comes out (no std::terminate), the tasks skipped.
  ran = 0;
  par.Progress = [](double) -> bool { throw std::runtime_error("observer"); };
  EXPECT_THROW(par.ForReporting(40, slowTask), std::runtime_error);
  EXPECT_LT(ran.load(), 40);
}

// Every cell's label signature, uniform label and gray range against a direct scan of the
// voxels its samples can touch ([4c - 1, 4c + 5] per axis, clipped): float gray values with NaN
// (ignored) and +-inf (kept), signed 16-bit labels in runs and scattered, on grids of 1 to 13
// voxels along each axis (and longer), with contiguous rows and with every other
// element (x increment 2), in one slab and cut into several (the scan's pieces).
TEST(MacroCells, SignaturesAndGrayRangesEqualABruteForceScan)
{
  const int grids[][3] = { { 1, 1, 1 }, { 1, 5, 9 }, { 2, 2, 2 }, { 3, 7, 1 }, { 4, 8, 12 }, { 5, 10, 6 },
    { 6, 11, 4 }, { 7, 12, 5 }, { 8, 4, 7 }, { 9, 6, 8 }, { 10, 9, 11 }, { 11, 12, 10 }, { 12, 7, 9 },
    { 13, 6, 10 }, { 17, 9, 35 }, { 40, 3, 21 } };
  std::mt19937 rng(20261218);
  for (const auto& dims : grids)
    for (const int stride : { 1, 2 })
      for (const int workers : { 1, 3 })
      {
        SCOPED_TRACE(std::to_string(dims[0]) + "x" + std::to_string(dims[1]) + "x" + std::to_string(dims[2]) +
          " x increment " + std::to_string(stride) + ", " + std::to_string(workers) + " pieces");
        const std::size_t n = std::size_t(dims[0]) * dims[1] * dims[2];
        std::vector<float> gray(n * stride, -7.f);          // (the other elements: never read)
        std::vector<std::int16_t> labels(n * stride, 999); // (idem; 999 is no label below)
        std::int16_t run = 0;
        for (std::size_t v = 0; v < n; ++v)
        {
          const unsigned r = rng() % 100;
          gray[v * stride] = r < 3 ? std::numeric_limits<float>::quiet_NaN()
                                   : (r < 5 ? (r == 3 ? 1.f : -1.f) * std::numeric_limits<float>::infinity()
                                            : float(int(rng() % 2001) - 1000) * 0.25f);
          run = rng() % 8 == 0 ? std::int16_t(int(rng() % 9) - 4) : run;
          labels[v * stride] = rng() % 50 == 0 ? std::int16_t(int(rng() % 300) - 150) : run;
        }
        LabelView lv;
        VolumeView gv;
        lv.Data = labels.data();
        lv.Type = LabelType::Int16;
        lv.Range[0] = -150;
        lv.Range[1] = 149;
        gv.Data = gray.data();
        gv.Type = ScalarType::Float32;
        for (int a = 0; a < 3; ++a)
          lv.Dims[a] = gv.Dims[a] = dims[a];
        lv.Inc[0] = gv.Inc[0] = stride;
        lv.Inc[1] = gv.Inc[1] = index_t(stride) * dims[0];
        lv.Inc[2] = gv.Inc[2] = index_t(stride) * dims[0] * dims[1];
        Parallelism par;
        par.Workers = workers;
        MacroCells cells;
        ASSERT_TRUE(cells.Build(lv, &gv, 1, par));
        const int* cd = cells.CellDims();
        int wrong = 0;
        ForEachCellSpan(cd, dims, [&](const int c[3], const int lo[3], const int hi[3]) {
              float gmin = std::numeric_limits<float>::infinity(), gmax = -gmin;
              std::uint64_t signature = 0;
              std::set<int> present;
              for (int z = lo[2]; z <= hi[2]; ++z)
                for (int y = lo[1]; y <= hi[1]; ++y)
                  for (int x = lo[0]; x <= hi[0]; ++x)
                  {
                    const std::size_t v = (std::size_t(z) * dims[1] + y) * dims[0] + x;
                    const float g = gray[v * stride];
                    if (g == g)
                    {
                      gmin = std::min(gmin, g);
                      gmax = std::max(gmax, g);
                    }
                    signature |= std::uint64_t(1) << LabelBit(labels[v * stride]);
                    present.insert(labels[v * stride]);
                  }
              const std::size_t i = cells.Index(c);
              float clo, chi;
              cells.GrayRange(i, 0, clo, chi);
              const std::uint32_t uniform =
                present.size() == 1 ? std::uint32_t(*present.begin() - lv.Range[0]) : MacroCells::Mixed;
              wrong += cells.LabelSignature(i) != signature || cells.UniformLabel(i) != uniform ||
                !(clo == gmin) || !(chi == gmax);
            });
        EXPECT_EQ(wrong, 0);
      }
}

// The leaps are the exact chessboard distance (in cells, capped at MaxLeap) to the nearest
// active cell, also for few active cells far apart, on thin grids (one cell along an axis),
// and beyond the cap (a grid of more than 255 cells along x). Active cells are made by a
// manual object's voxels: a cell is active where its footprint (its voxels, one below and two
// above) holds one.
TEST(MacroCells, LeapsAreTheCappedChessboardDistanceOnSparseGrids)
{
  std::mt19937 rng(20261218);
  const int shapes[][3] = { { 1100, 3, 2 }, { 2, 90, 61 }, { 45, 38, 29 }, { 5, 5, 5 }, { 130, 1, 70 } };
  int compared = 0, beyondCap = 0, wrong = 0;
  for (const auto& dims : shapes)
  {
    for (int trial = 0; trial < 4; ++trial)
    {
      const std::size_t n = std::size_t(dims[0]) * dims[1] * dims[2];
      std::vector<std::uint8_t> labels(n, 0), gray(n, 0);
      const int marks = 1 + int(rng() % 4);
      for (int k = 0; k < marks; ++k)
      {
        labels[rng() % n] = 1;
      }
      if (trial == 0 && &dims == &shapes[0])
      {
        std::fill(labels.begin(), labels.end(), 0);
        labels[0] = 1; // the other end of the grid lies 274 cells away
      }
      LabelView lv;
      VolumeView gv;
      ByteViews(labels, gray, dims, 1, lv, gv);
      std::vector<ObjectDesc> objects(2);
      objects[1].Label = 1;
      objects[1].Manual = true;
      MacroCells cells;
      cells.Build(lv, &gv, 1);
      cells.Activate(objects);
      const int* cd = cells.CellDims();
      std::vector<std::array<int, 3>> active;
      for (int cz = 0; cz < cd[2]; ++cz)
        for (int cy = 0; cy < cd[1]; ++cy)
          for (int cx = 0; cx < cd[0]; ++cx)
          {
            const int c[3] = { cx, cy, cz };
            bool on = false;
            for (int z = std::max(4 * cz - 1, 0); z <= std::min(4 * cz + 5, dims[2] - 1) && !on; ++z)
              for (int y = std::max(4 * cy - 1, 0); y <= std::min(4 * cy + 5, dims[1] - 1) && !on; ++y)
                for (int x = std::max(4 * cx - 1, 0); x <= std::min(4 * cx + 5, dims[0] - 1) && !on; ++x)
                  on = labels[(std::size_t(z) * dims[1] + y) * dims[0] + x] == 1;
            if (on)
              active.push_back({ c[0], c[1], c[2] });
          }
      for (int cz = 0; cz < cd[2]; ++cz)
        for (int cy = 0; cy < cd[1]; ++cy)
          for (int cx = 0; cx < cd[0]; ++cx)
          {
            int best = std::numeric_limits<int>::max();
            for (const auto& q : active)
              best = std::min(best, std::max({ std::abs(q[0] - cx), std::abs(q[1] - cy), std::abs(q[2] - cz) }));
            beyondCap += best > MacroCells::MaxLeap;
            const int c[3] = { cx, cy, cz };
            wrong += cells.Leap(cells.Index(c)) != std::min(best, int(MacroCells::MaxLeap));
            ++compared;
          }
    }
  }
  EXPECT_EQ(wrong, 0) << "of " << compared << " cells";
  EXPECT_GT(beyondCap, 0); // the cap was reached
}

} // namespace
