// Hard cases for the ray caster: inputs chosen to break it, each with a concrete property.
//
// Every render goes through CheckImage(), which asserts what must hold for ANY input:
//  - no NaN/Inf in Position, Normal, Depth; Depth in [0, 1];
//  - a pixel without a hit has Position = Normal = 0, Depth = 1 and the background colour;
//  - a hit has a drawn label of the table, a unit normal (| |n| - 1 | <= 1e-5) facing the viewer
//    (n . d <= 1e-6), lies on its pixel's ray inside the ray's interval [T0, T1], and its depth is
//    the window depth of its position;
//  - loops are bounded: Samples <= sum over rays of (min(floor(T1/dt) - ceil(T0/dt), 2^24) + 3)
//    (voxel DDA: dims_x + dims_y + dims_z + 3 per ray), and RefinementSteps <= Hits x the bound of
//    the locator (bisection: min(MaxRefinementSteps, ceil(log2(segment / 1e-7)) + 1), its bracket
//    width bound; Illinois: MaxRefinementSteps; linear and none: 0);
//  - a cut face (the ray starts inside an object: volume boundary or near plane) has the normal
//    -d and lies at T0;
//  - where the scene has an exact truth, |signed distance| of every other hit <= a stated bound.
// Every render runs under a watchdog (AVOL_WATCHDOG_SECONDS, default 30 s): a hang fails the test
// with a message instead of blocking CI.
//
// The randomized property test runs AVOL_STRESS_ITERATIONS iterations (default 40, a few
// seconds); AVOL_STRESS_SEED changes its seed.
#include "avolInterpolation.h"
#include "avolKernel.h"
#include "avolPhantom.h"
#include "avolRayCaster.h"
#include "avolRootFind.h"
#include "avolTestScenes.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <future>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

using namespace avol;
using avol::test::Image;

namespace
{
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr float kFloatMax = std::numeric_limits<float>::max();

// =============================================================================================
// Volumes of any scalar / label type, filled from world-space functions.

std::size_t GraySize(ScalarType t)
{
  switch (t)
  {
    case ScalarType::UInt8:
      return 1;
    case ScalarType::Int16:
    case ScalarType::UInt16:
      return 2;
    default:
      return 4;
  }
}

std::size_t LabelSize(LabelType t)
{
  switch (t)
  {
    case LabelType::UInt8:
      return 1;
    case LabelType::Int16:
    case LabelType::UInt16:
      return 2;
    default:
      return 4;
  }
}

template <class T>
T Saturate(double v)
{
  if constexpr (std::is_floating_point<T>::value)
  {
    return T(v);
  }
  else
  {
    if (std::isnan(v))
      return T(0);
    const double lo = double(std::numeric_limits<T>::lowest()), hi = double(std::numeric_limits<T>::max());
    return T(std::lround(std::min(std::max(v, lo), hi)));
  }
}

dmat4 MakeIndexToWorld(dvec3 spacing, const dmat3& direction = dmat3(1.0), dvec3 origin = dvec3(0.0))
{
  dmat3 s(0.0);
  s[0][0] = spacing.x;
  s[1][1] = spacing.y;
  s[2][2] = spacing.z;
  dmat4 m(direction * s);
  m[3] = glm::dvec4(origin, 1.0);
  return m;
}

/// A volume owned by the test, any gray and label type, with its index -> world transform.
struct Data
{
  int Dims[3] = { 0, 0, 0 };
  ScalarType GrayType = ScalarType::Float32;
  LabelType LabelKind = LabelType::UInt8;
  std::vector<unsigned char> Gray, Labels;
  dmat4 IndexToWorld{ 1.0 };

  Data() = default;
  Data(int nx, int ny, int nz, ScalarType g = ScalarType::Float32, LabelType l = LabelType::UInt8,
    const dmat4& i2w = dmat4(1.0))
    : Dims{ nx, ny, nz }
    , GrayType(g)
    , LabelKind(l)
    , IndexToWorld(i2w)
  {
    Gray.assign(Count() * GraySize(g), 0);
    Labels.assign(Count() * LabelSize(l), 0);
  }
  std::size_t Count() const { return std::size_t(Dims[0]) * Dims[1] * Dims[2]; }
  std::size_t Index(int i, int j, int k) const { return (std::size_t(k) * Dims[1] + j) * Dims[0] + i; }
  dvec3 World(double i, double j, double k) const
  {
    return dvec3(IndexToWorld * glm::dvec4(i, j, k, 1.0));
  }

  void SetGray(std::size_t n, double v)
  {
    switch (GrayType)
    {
      case ScalarType::UInt8:
        reinterpret_cast<std::uint8_t*>(Gray.data())[n] = Saturate<std::uint8_t>(v);
        break;
      case ScalarType::Int16:
        reinterpret_cast<std::int16_t*>(Gray.data())[n] = Saturate<std::int16_t>(v);
        break;
      case ScalarType::UInt16:
        reinterpret_cast<std::uint16_t*>(Gray.data())[n] = Saturate<std::uint16_t>(v);
        break;
      case ScalarType::Float32:
        // Values beyond float's range are stored as +-Inf (no UB in the conversion).
        reinterpret_cast<float*>(Gray.data())[n] = std::isfinite(v) && std::fabs(v) > kFloatMax
          ? float(v > 0 ? kInf : -kInf)
          : float(v);
        break;
    }
  }
  double GetGray(std::size_t n) const
  {
    switch (GrayType)
    {
      case ScalarType::UInt8:
        return reinterpret_cast<const std::uint8_t*>(Gray.data())[n];
      case ScalarType::Int16:
        return reinterpret_cast<const std::int16_t*>(Gray.data())[n];
      case ScalarType::UInt16:
        return reinterpret_cast<const std::uint16_t*>(Gray.data())[n];
      default:
        return reinterpret_cast<const float*>(Gray.data())[n];
    }
  }
  void SetLabel(std::size_t n, std::int64_t l)
  {
    switch (LabelKind)
    {
      case LabelType::UInt8:
        reinterpret_cast<std::uint8_t*>(Labels.data())[n] = std::uint8_t(l);
        break;
      case LabelType::UInt16:
        reinterpret_cast<std::uint16_t*>(Labels.data())[n] = std::uint16_t(l);
        break;
      case LabelType::Int16:
        reinterpret_cast<std::int16_t*>(Labels.data())[n] = std::int16_t(l);
        break;
      case LabelType::Int32:
        reinterpret_cast<std::int32_t*>(Labels.data())[n] = std::int32_t(l);
        break;
    }
  }
  std::int64_t GetLabel(std::size_t n) const
  {
    switch (LabelKind)
    {
      case LabelType::UInt8:
        return reinterpret_cast<const std::uint8_t*>(Labels.data())[n];
      case LabelType::UInt16:
        return reinterpret_cast<const std::uint16_t*>(Labels.data())[n];
      case LabelType::Int16:
        return reinterpret_cast<const std::int16_t*>(Labels.data())[n];
      default:
        return reinterpret_cast<const std::int32_t*>(Labels.data())[n];
    }
  }
  std::int64_t LabelAtVoxel(int i, int j, int k) const { return GetLabel(Index(i, j, k)); }

  /// gray(world point of voxel), label(world point of voxel).
  void Fill(const std::function<double(const dvec3&)>& gray, const std::function<std::int64_t(const dvec3&)>& label)
  {
    for (int k = 0; k < Dims[2]; ++k)
      for (int j = 0; j < Dims[1]; ++j)
        for (int i = 0; i < Dims[0]; ++i)
        {
          const dvec3 w = World(i, j, k);
          SetGray(Index(i, j, k), gray(w));
          SetLabel(Index(i, j, k), label(w));
        }
  }
  void FillIndex(const std::function<double(int, int, int)>& gray, const std::function<std::int64_t(int, int, int)>& label)
  {
    for (int k = 0; k < Dims[2]; ++k)
      for (int j = 0; j < Dims[1]; ++j)
        for (int i = 0; i < Dims[0]; ++i)
        {
          SetGray(Index(i, j, k), gray(i, j, k));
          SetLabel(Index(i, j, k), label(i, j, k));
        }
  }

  /// The frame's views, ranges and transforms (camera, objects and settings to be set).
  Frame MakeFrame() const
  {
    Frame f;
    VolumeView& g = f.Gray[0];
    g.Data = Gray.data();
    g.Type = GrayType;
    LabelView& lv = f.Labels;
    lv.Data = Labels.data();
    lv.Type = LabelKind;
    for (int a = 0; a < 3; ++a)
    {
      g.Dims[a] = lv.Dims[a] = Dims[a];
    }
    g.Inc[0] = lv.Inc[0] = 1;
    g.Inc[1] = lv.Inc[1] = Dims[0];
    g.Inc[2] = lv.Inc[2] = index_t(Dims[0]) * Dims[1];
    double lo = kInf, hi = -kInf;
    std::int64_t llo = std::numeric_limits<std::int64_t>::max(), lhi = std::numeric_limits<std::int64_t>::min();
    for (std::size_t n = 0; n < Count(); ++n)
    {
      const double v = GetGray(n);
      if (std::isfinite(v))
      {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
      llo = std::min(llo, GetLabel(n));
      lhi = std::max(lhi, GetLabel(n));
    }
    if (!(lo <= hi))
    {
      lo = 0;
      hi = 1;
    }
    g.Range[0] = lo;
    g.Range[1] = hi;
    lv.Range[0] = llo;
    lv.Range[1] = lhi;
    f.IndexToWorld = IndexToWorld;
    f.WorldToIndex = glm::inverse(IndexToWorld);
    f.Settings.SampleDistance = 0.5 * MinSpacing();
    return f;
  }

  double Spacing(int a) const { return glm::length(dvec3(IndexToWorld[a])); }
  double MinSpacing() const
  {
    double s = kInf;
    for (int a = 0; a < 3; ++a)
      s = std::min(s, Spacing(a));
    return s;
  }
};

ObjectDesc Threshold(std::int64_t label, double lo, double hi)
{
  ObjectDesc o;
  o.Label = label;
  o.Lower = lo;
  o.Upper = hi;
  o.Color[0] = 0.9f;
  o.Color[1] = 0.7f;
  o.Color[2] = 0.5f;
  return o;
}

ObjectDesc Manual(std::int64_t label)
{
  ObjectDesc o = Threshold(label, 0, 0);
  o.Manual = true;
  return o;
}

// =============================================================================================
// Cameras.

dvec3 UpFor(const dvec3& dir)
{
  const dvec3 d = glm::normalize(dir);
  return std::fabs(d.z) < 0.9 ? dvec3(0, 0, 1) : dvec3(0, 1, 0);
}

void SetHeadlight(Frame& f, const dvec3& eye, const dvec3& target)
{
  f.Lights.clear();
  LightDesc l;
  l.Direction = glm::normalize(eye - target);
  f.Lights.push_back(l);
}

/// Parallel projection from eye toward target, the view halfW x halfH world units, near and far
/// distances from the eye (the rays start on the near plane).
void Parallel(Frame& f, dvec3 eye, dvec3 target, double halfW, double halfH, int w, int h,
  double nearD = 0.0, double farD = -1.0, dvec3 up = dvec3(0.0))
{
  if (up == dvec3(0.0))
    up = UpFor(target - eye);
  if (farD < 0)
    farD = 2.0 * glm::length(target - eye);
  const dmat4 view = glm::lookAt(eye, target, up);
  const dmat4 proj = glm::ortho(-halfW, halfW, -halfH, halfH, nearD, farD);
  f.Camera.WorldToNdc = proj * view;
  f.Camera.NdcToWorld = glm::inverse(f.Camera.WorldToNdc);
  f.Camera.Parallel = true;
  f.Camera.Position = eye;
  f.Width = w;
  f.Height = h;
  SetHeadlight(f, eye, target);
}

void Perspective(Frame& f, dvec3 eye, dvec3 target, double fovyDegrees, double nearD, double farD,
  int w, int h, dvec3 up = dvec3(0.0))
{
  if (up == dvec3(0.0))
    up = UpFor(target - eye);
  const dmat4 view = glm::lookAt(eye, target, up);
  const dmat4 proj = glm::perspective(glm::radians(fovyDegrees), double(w) / h, nearD, farD);
  f.Camera.WorldToNdc = proj * view;
  f.Camera.NdcToWorld = glm::inverse(f.Camera.WorldToNdc);
  f.Camera.Parallel = false;
  f.Camera.Position = eye;
  f.Width = w;
  f.Height = h;
  SetHeadlight(f, eye, target);
}

/// One pixel whose ray starts exactly at `origin` (world) and runs along `dir` for `length`.
void SingleRay(Frame& f, dvec3 origin, dvec3 dir, double length)
{
  dir = glm::normalize(dir);
  Parallel(f, origin, origin + dir * length, 1e-3, 1e-3, 1, 1, 0.0, length);
}

// =============================================================================================
// Rendering under a watchdog, and the checks every image must pass.

double WatchdogSeconds()
{
  const char* s = std::getenv("AVOL_WATCHDOG_SECONDS");
  return s ? std::atof(s) : 30.0;
}

Image Cast(const RayCaster& rc, int tile = 16)
{
  auto job = std::async(std::launch::async, [&rc, tile] { return avol::test::Render(rc, tile); });
  if (job.wait_for(std::chrono::duration<double>(WatchdogSeconds())) != std::future_status::ready)
  {
    const ::testing::TestInfo* t = ::testing::UnitTest::GetInstance()->current_test_info();
    std::fprintf(stderr, "\nHANG: %s.%s: a render did not finish within %g s (kernel %s, %d x %d)\n",
      t ? t->test_suite_name() : "?", t ? t->name() : "?", WatchdogSeconds(), rc.GetKernelName(),
      rc.GetFrame().Width, rc.GetFrame().Height);
    std::fflush(stderr);
    std::_Exit(97);
  }
  return job.get();
}

/// Prepares and renders; fails the test if Prepare refuses the frame.
Image PrepareAndCast(RayCaster& rc, const Frame& f, int tile = 16)
{
  const std::string err = rc.Prepare(f);
  EXPECT_EQ(err, "");
  if (!err.empty())
  {
    return Image();
  }
  return Cast(rc, tile);
}

/// Exact truth: signed distance (world units, < 0 inside) of the region of `label` at a world
/// point; NaN where the test has no truth for that label.
using Truth = std::function<double(const dvec3& world, int label)>;

struct Expect
{
  Truth SignedDistance;
  double Bound = kInf; ///< |signed distance| of surface hits (world units)
};

struct Summary
{
  int Hits = 0, CutFaces = 0, Checked = 0;
  double MaxError = 0; ///< world units, over checked surface hits
  double SumError2 = 0;
  double Rms() const { return Checked ? std::sqrt(SumError2 / Checked) : 0.0; }
};

/// The bound on the refinement steps of one surface, for the frame's locator.
std::uint64_t StepBound(const RayCaster& rc, double maxSegment)
{
  const RenderSettings& s = rc.GetFrame().Settings;
  switch (s.Locator)
  {
    case SurfaceLocator::Bisection:
    {
      const double w = maxSegment > 1e-7 ? std::ceil(std::log2(maxSegment / 1e-7)) + 1 : 1;
      return std::uint64_t(std::min<double>(s.MaxRefinementSteps, w));
    }
    case SurfaceLocator::Illinois:
      return std::uint64_t(s.MaxRefinementSteps);
    default:
      return 0;
  }
}

Summary CheckImage(const RayCaster& rc, const Image& img, const Expect& e = Expect(), const std::string& what = "")
{
  SCOPED_TRACE(what);
  Summary sum;
  const Frame& f = rc.GetFrame();
  const RenderSettings& s = f.Settings;
  const bool dda = s.Mode == RenderMode::VoxelDDA;
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a)
  {
    lo[a] = dda ? -0.5 : rc.DomainLo[a];
    hi[a] = dda ? f.Labels.Dims[a] - 0.5 : rc.DomainHi[a];
  }
  std::set<std::int64_t> drawn;
  for (const ObjectDesc& o : f.Objects)
  {
    if (o.Visible && o.Opacity > 0)
      drawn.insert(o.Label);
  }
  EXPECT_EQ(img.Width, f.Width);
  EXPECT_EQ(img.Height, f.Height);
  if (img.Width != f.Width || img.Height != f.Height)
    return sum;
  const double dt = s.SampleDistance;
  double sampleBound = 0, maxSegment = 0;
  int failures = 0;
  auto fail = [&failures]() { return ++failures <= 5; }; // report the first few pixels only
  unsigned char bg[4];
  for (int k = 0; k < 4; ++k)
    bg[k] = (unsigned char)std::lround(255.f * std::min(std::max(f.Background[k], 0.f), 1.f));
  for (int j = 0; j < f.Height; ++j)
  {
    for (int i = 0; i < f.Width; ++i)
    {
      const std::size_t p = std::size_t(j) * f.Width + i;
      const detail::Ray r = detail::MakeRay(rc, i, j, lo, hi);
      if (r.T1 >= r.T0)
      {
        if (dda)
          sampleBound += double(f.Labels.Dims[0]) + f.Labels.Dims[1] + f.Labels.Dims[2] + 3;
        else
          sampleBound += std::min(std::floor(r.T1 / dt) - std::ceil(r.T0 / dt), double(1 << 24)) + 3;
        maxSegment = std::max(maxSegment, dt * glm::length(r.Dir));
      }
      const double* x = &img.Position[3 * p];
      const float* n = &img.Normal[3 * p];
      const float depth = img.Depth[p];
      bool finite = std::isfinite(depth);
      for (int k = 0; k < 3; ++k)
        finite = finite && std::isfinite(x[k]) && std::isfinite(n[k]);
      if (!finite)
      {
        if (fail())
          ADD_FAILURE() << "pixel (" << i << ", " << j << "): non-finite output: position " << x[0] << " "
                        << x[1] << " " << x[2] << ", normal " << n[0] << " " << n[1] << " " << n[2]
                        << ", depth " << depth;
        continue;
      }
      if (!(depth >= 0.f && depth <= 1.f) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): depth " << depth << " outside [0, 1]";
      const int label = img.Label[p];
      if (label == 0)
      {
        const bool clear = x[0] == 0 && x[1] == 0 && x[2] == 0 && n[0] == 0 && n[1] == 0 && n[2] == 0 &&
          depth == 1.f && std::memcmp(&img.Color[4 * p], bg, 4) == 0;
        if (!clear && fail())
          ADD_FAILURE() << "pixel (" << i << ", " << j << "): no hit, but outputs are not cleared";
        continue;
      }
      ++sum.Hits;
      if (!drawn.count(label) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): label " << label << " is not a drawn object";
      const dvec3 pos(x[0], x[1], x[2]);
      const dvec3 nn(n[0], n[1], n[2]);
      const double len = glm::length(nn);
      if (!(std::fabs(len - 1.0) <= 1e-5) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): |normal| = " << len;
      if (!(glm::dot(nn, r.WorldDir) <= 1e-6) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): normal faces away (n.d = " << glm::dot(nn, r.WorldDir) << ")";
      if (!(r.T1 >= r.T0))
      {
        if (fail())
          ADD_FAILURE() << "pixel (" << i << ", " << j << "): a hit on a ray that misses the volume";
        continue;
      }
      const double t = glm::dot(pos - r.WorldOrigin, r.WorldDir);
      const double off = glm::length(pos - (r.WorldOrigin + t * r.WorldDir));
      const double scale = glm::length(pos) + glm::length(r.WorldOrigin) + std::fabs(r.T1);
      const double eps = 1e-12 * scale + 1e-13;
      if (!(off <= 100 * eps) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): the hit is " << off << " off its ray";
      if (!(t >= r.T0 - 100 * eps && t <= r.T1 + 100 * eps) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): hit at t = " << t << " outside [" << r.T0 << ", "
                      << r.T1 << "]";
      if (depth != detail::WindowDepth(f, pos) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): depth " << depth << " is not the depth of the hit "
                      << detail::WindowDepth(f, pos);
      const bool cut = std::fabs(t - r.T0) <= 100 * eps && glm::length(nn + dvec3(vec3(r.WorldDir))) <= 1e-6;
      sum.CutFaces += cut;
      if (e.SignedDistance)
      {
        const double sd = e.SignedDistance(pos, label);
        if (std::isfinite(sd))
        {
          if (cut)
          {
            // A cut face lies inside its object (or on its surface).
            if (!(sd <= e.Bound) && fail())
              ADD_FAILURE() << "pixel (" << i << ", " << j << "): cut face of label " << label
                            << " outside the object, signed distance " << sd;
          }
          else
          {
            ++sum.Checked;
            sum.MaxError = std::max(sum.MaxError, std::fabs(sd));
            sum.SumError2 += sd * sd;
            if (!(std::fabs(sd) <= e.Bound) && fail())
              ADD_FAILURE() << "pixel (" << i << ", " << j << "): label " << label << " at (" << pos.x << ", "
                            << pos.y << ", " << pos.z << "), signed distance " << sd << ", bound " << e.Bound;
          }
        }
      }
    }
  }
  if (failures > 5)
    ADD_FAILURE() << failures << " pixel failures in all";
  const Statistics& st = img.Stats;
  EXPECT_EQ(st.Rays, std::uint64_t(f.Width) * f.Height);
  EXPECT_LE(double(st.Samples), sampleBound) << "more samples than the rays' lengths allow";
  EXPECT_GE(st.Hits, std::uint64_t(sum.Hits));
  EXPECT_LE(st.Hits, st.Samples);
  if (s.Mode == RenderMode::Reclassify)
  {
    EXPECT_LE(st.RefinementSteps, st.Hits * StepBound(rc, maxSegment)) << "unbounded refinement";
  }
  else
  {
    EXPECT_EQ(st.RefinementSteps, 0u);
  }
  return sum;
}

/// Positions (world) of the labelled pixels of two images agree within `tol`, labels equal.
void ExpectSameHits(const Image& a, const Image& b, double tol, int colourTol, const std::string& what)
{
  SCOPED_TRACE(what);
  ASSERT_EQ(a.Label.size(), b.Label.size());
  int bad = 0;
  double worst = 0;
  for (std::size_t p = 0; p < a.Label.size(); ++p)
  {
    if (a.Label[p] != b.Label[p])
    {
      if (++bad <= 3)
        ADD_FAILURE() << "pixel " << p << ": label " << a.Label[p] << " vs " << b.Label[p];
      continue;
    }
    for (int k = 0; k < 3; ++k)
      worst = std::max(worst, std::fabs(a.Position[3 * p + k] - b.Position[3 * p + k]));
    for (int k = 0; k < 4; ++k)
    {
      if (std::abs(int(a.Color[4 * p + k]) - int(b.Color[4 * p + k])) > colourTol && ++bad <= 3)
        ADD_FAILURE() << "pixel " << p << ": colour " << int(a.Color[4 * p + k]) << " vs " << int(b.Color[4 * p + k]);
    }
  }
  EXPECT_LE(worst, tol) << "largest position difference";
  EXPECT_EQ(bad, 0);
}

void ExpectBitIdentical(const Image& a, const Image& b, const std::string& what)
{
  SCOPED_TRACE(what);
  EXPECT_TRUE(a.Color == b.Color) << "Color differs";
  EXPECT_TRUE(a.Label == b.Label) << "Label differs";
  EXPECT_EQ(std::memcmp(a.Position.data(), b.Position.data(), a.Position.size() * sizeof(double)), 0) << "Position differs";
  EXPECT_EQ(std::memcmp(a.Normal.data(), b.Normal.data(), a.Normal.size() * sizeof(float)), 0) << "Normal differs";
  EXPECT_EQ(std::memcmp(a.Depth.data(), b.Depth.data(), a.Depth.size() * sizeof(float)), 0) << "Depth differs";
}

// =============================================================================================
// Scenes with exact truth.

/// Distance-field sphere: gray = level + slope * (R - |x - c|) (world), so the level set `level`
/// is exactly the sphere; labels: `label` at voxel centres inside R, else 0.
Data SphereField(int nx, int ny, int nz, const dmat4& i2w, dvec3 c, double R, double slope = 20.0,
  double level = 100.0, ScalarType type = ScalarType::Float32, std::int64_t label = 1)
{
  Data d(nx, ny, nz, type, LabelType::UInt8, i2w);
  if (label > 255)
    d = Data(nx, ny, nz, type, LabelType::Int32, i2w);
  d.Fill([&](const dvec3& w) { return level + slope * (R - glm::length(w - c)); },
    [&](const dvec3& w) { return glm::length(w - c) < R ? label : 0; });
  return d;
}

Truth SphereTruth(dvec3 c, double R)
{
  return [c, R](const dvec3& w, int) { return glm::length(w - c) - R; };
}

/// Bound of the reconstruction error of a distance-field sphere of radius R: the trilinear
/// interpolant of |x - c| errs by <= (1/8) sum_a h_a^2 |d2r/dx_a^2| <= (1/8) sum_a h_a^2 / R, the
/// cubic B-spline (an approximation, not an interpolation) by about (1/6) sum_a h_a^2 / R; twice
/// the larger, for the higher-order terms.
double SphereInterpolationBound(const Data& d, double R)
{
  double h2 = 0;
  for (int a = 0; a < 3; ++a)
    if (d.Dims[a] > 1)
      h2 += d.Spacing(a) * d.Spacing(a);
  return 2.0 * (1.0 / 6.0) * h2 / R;
}

/// First intersection t >= 0 of origin + t dir (unit) with the sphere, or NaN.
double RaySphere(dvec3 o, dvec3 d, dvec3 c, double R, bool* startsInside = nullptr)
{
  const dvec3 m = o - c;
  const double b = glm::dot(m, d), q = glm::dot(m, m) - R * R;
  if (startsInside)
    *startsInside = q < 0;
  const double disc = b * b - q;
  if (disc < 0)
    return kNaN;
  const double s = std::sqrt(disc);
  const double t0 = -b - s, t1 = -b + s;
  if (t0 >= 0)
    return t0;
  return t1 >= 0 ? t1 : kNaN;
}

TEST(Watchdog, ReportsItsTimeout)
{
  EXPECT_GT(WatchdogSeconds(), 0.0);
}

} // namespace
