// Hard cases for the ray caster: inputs chosen to break it, each with a concrete property.
//
// Every render goes through CheckImage(), which asserts what must hold for ANY input:
//  - no NaN/Inf in Position, Normal, Depth; Depth in [0, 1];
//  - a pixel without a hit has Position = Normal = 0, Depth = 1 and the background colour;
//  - a hit has a drawn label of the table, a unit normal (| |n| - 1 | <= 1e-5), the outward one,
//    facing the viewer up to a grazing ray's error (n . d <= kGrazing), lies on its pixel's ray
//    inside the ray's interval [T0, T1], and its depth is the window depth of its position;
//  - an opaque object's pixel is shaded with that normal, turned toward the viewer (two-sided
//    lighting; without shadows and a colour volume);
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
#include <array>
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

/// A clipping plane of random orientation within 0.15 radius of `centre`; `u` draws uniform
/// numbers in [0, 1).
void AddRandomClipPlane(Frame& f, const dvec3& centre, double radius, const std::function<double()>& u)
{
  const dvec3 normal = glm::normalize(dvec3(u() - 0.5, u() - 0.5, u() - 0.5));
  f.ClippingPlanes.push_back(ClipPlane{ normal, -glm::dot(normal, centre) + 0.3 * radius * (u() - 0.5) });
}

/// One pixel whose ray starts exactly at `origin` (world) and runs along `dir` for `length`.
void SingleRay(Frame& f, dvec3 origin, dvec3 dir, double length)
{
  dir = glm::normalize(dir);
  Parallel(f, origin, origin + dir * length, 1e-3, 1e-3, 1, 1, 0.0, length);
}

// =============================================================================================
// Rendering under a watchdog, and the checks every image must pass.

/// Scenes of a randomized test: AVOL_STRESS_ITERATIONS, or `fallback`.
int StressIterations(int fallback)
{
  const char* it = std::getenv("AVOL_STRESS_ITERATIONS");
  return it ? std::max(1, std::atoi(it)) : fallback;
}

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

/// A pixel's ray as the frame defines it (avolFrame.h: the ray through the NDC point of the
/// pixel's centre, from the near to the far plane), clipped to an index-space box. Computed
/// here from the documented conventions, not with the kernel's own code.
struct PixelRay
{
  dvec3 Origin, Dir;         // world, Dir unit
  dvec3 IndexOrigin, IndexDir; // index space, IndexDir per world unit
  double T0 = 0, T1 = -1;    // world distances from Origin; T1 < T0: misses the box
  vec3 EntryNormals[4];      // the normals a cut face at T0 may have (facing the viewer)
  int NumberOfEntryNormals = 0;
};

dvec3 UnprojectNdc(const dmat4& m, double x, double y, double z)
{
  const glm::dvec4 h = m * glm::dvec4(x, y, z, 1.0);
  return dvec3(h) / h.w;
}

PixelRay RayOfPixel(const Frame& f, int i, int j, const double lo[3], const double hi[3])
{
  PixelRay r;
  const double x = 2.0 * (i + 0.5) / f.Width - 1.0, y = 2.0 * (j + 0.5) / f.Height - 1.0;
  const dvec3 a = UnprojectNdc(f.Camera.NdcToWorld, x, y, -1.0), b = UnprojectNdc(f.Camera.NdcToWorld, x, y, 1.0);
  const double len = glm::length(b - a);
  r.Origin = a;
  if (!(len > 0) || !std::isfinite(len))
    return r;
  r.Dir = (b - a) / len;
  r.IndexOrigin = dvec3(f.WorldToIndex * glm::dvec4(a, 1.0));
  r.IndexDir = dmat3(f.WorldToIndex) * r.Dir;
  double t0 = 0, t1 = len;
  double enter[3] = { -kInf, -kInf, -kInf };
  for (int k = 0; k < 3; ++k)
  {
    if (r.IndexDir[k] == 0)
    {
      if (r.IndexOrigin[k] < lo[k] || r.IndexOrigin[k] > hi[k])
        return r;
      continue;
    }
    double ta = (lo[k] - r.IndexOrigin[k]) / r.IndexDir[k], tb = (hi[k] - r.IndexOrigin[k]) / r.IndexDir[k];
    if (ta > tb)
      std::swap(ta, tb);
    enter[k] = ta;
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 <= t1))
    return r;
  r.T0 = t0;
  r.T1 = t1;
  // A cut face is shaded with the normal of the boundary it starts on: the near plane (-d) or
  // a face of the box (any face through the entry point, for entries through edges/corners).
  r.EntryNormals[r.NumberOfEntryNormals++] = -vec3(r.Dir);
  const double eps = 1e-9 * (std::fabs(t0) + 1.0);
  for (int k = 0; k < 3; ++k)
  {
    if (std::fabs(enter[k] - t0) <= eps)
    {
      dvec3 u = glm::normalize(glm::transpose(dmat3(f.WorldToIndex))[k]);
      r.EntryNormals[r.NumberOfEntryNormals++] = vec3(glm::dot(u, r.Dir) > 0 ? -u : u);
    }
  }
  return r;
}

/// Window depth of a world point: (z_ndc + 1) / 2, clamped to [0, 1].
double DepthOf(const Frame& f, const dvec3& p)
{
  const glm::dvec4 h = f.Camera.WorldToNdc * glm::dvec4(p, 1.0);
  return std::min(std::max(0.5 * (h.z / h.w) + 0.5, 0.0), 1.0);
}

/// The bound on the refinement steps of one surface, for the frame's locator (and rule 3's
/// search beyond the sample, kLevelProbes).
std::uint64_t StepBound(const Frame& f, double maxSegment)
{
  const RenderSettings& s = f.Settings;
  switch (s.Locator)
  {
    case SurfaceLocator::Bisection:
    {
      const double w = maxSegment > 1e-7 ? std::ceil(std::log2(maxSegment / 1e-7)) + 1 : 1;
      return std::uint64_t(std::min<double>(s.MaxRefinementSteps, w) + avol::detail::kLevelProbes);
    }
    case SurfaceLocator::Illinois:
      return std::uint64_t(s.MaxRefinementSteps + avol::detail::kLevelProbes);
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
      const PixelRay r = RayOfPixel(f, i, j, lo, hi);
      if (r.T1 >= r.T0)
      {
        if (dda)
          sampleBound += double(f.Labels.Dims[0]) + f.Labels.Dims[1] + f.Labels.Dims[2] + 3;
        else
          sampleBound += std::min(std::floor(r.T1 / dt) - std::ceil(r.T0 / dt), double(1 << 24)) + 3;
        maxSegment = std::max(maxSegment, dt * glm::length(r.IndexDir));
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
      // The outward normal of a surface the ray enters faces the viewer, up to kGrazing beyond
      // the silhouette (a grazing ray's gradient error).
      if (!(glm::dot(nn, r.Dir) <= avol::detail::kGrazing + 1e-6) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): normal faces away (n.d = " << glm::dot(nn, r.Dir) << ")";
      // Lit from both sides with the reported normal: a pixel whose first surface is opaque shows
      // that surface alone, shaded with the normal turned toward the viewer (a turned normal was
      // once turned back: ambient light only). Not with shadows or a colour volume, which
      // change the light and the colour.
      if (!s.Shadows && !f.ColorData && std::fabs(glm::dot(nn, r.Dir)) > 1e-6)
      {
        const RayCaster::Object* obj = nullptr;
        int owners = 0;
        for (const RayCaster::Object& o : rc.Objects)
        {
          if (o.Drawn && o.Label == label)
          {
            obj = &o;
            ++owners;
          }
        }
        if (owners == 1 && obj->Opacity >= 1.f)
        {
          const vec3 facing = glm::dot(nn, r.Dir) > 0 ? -vec3(nn) : vec3(nn);
          const vec3 c = avol::detail::Shade(rc, *obj, obj->Color, pos, facing, r.Dir, nullptr);
          for (int k = 0; k < 3; ++k)
          {
            const int expected = avol::detail::PixelResult::Byte(c[k]), got = img.Color[4 * p + k];
            if (std::abs(expected - got) > 1 && fail())
              ADD_FAILURE() << "pixel (" << i << ", " << j << "): colour " << got << " in channel " << k
                            << ", shading with its normal (n.d = " << glm::dot(nn, r.Dir) << ") gives " << expected;
          }
        }
      }
      if (!(r.T1 >= r.T0))
      {
        if (fail())
          ADD_FAILURE() << "pixel (" << i << ", " << j << "): a hit on a ray that misses the volume";
        continue;
      }
      const double t = glm::dot(pos - r.Origin, r.Dir);
      const double off = glm::length(pos - (r.Origin + t * r.Dir));
      const double scale = glm::length(pos) + glm::length(r.Origin) + std::fabs(r.T1);
      const double eps = 1e-10 * scale + 1e-13;
      if (!(off <= eps) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): the hit is " << off << " off its ray";
      if (!(t >= r.T0 - eps && t <= r.T1 + eps) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): hit at t = " << t << " outside [" << r.T0 << ", "
                      << r.T1 << "]";
      if (!(std::fabs(depth - DepthOf(f, pos)) <= 1e-6) && fail())
        ADD_FAILURE() << "pixel (" << i << ", " << j << "): depth " << depth << " is not the depth of the hit "
                      << DepthOf(f, pos);
      bool cut = false;
      if (std::fabs(t - r.T0) <= eps)
      {
        for (int k = 0; k < r.NumberOfEntryNormals; ++k)
          cut = cut || glm::length(nn - dvec3(r.EntryNormals[k])) <= 1e-5;
      }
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
    EXPECT_LE(st.RefinementSteps, st.Hits * StepBound(f, maxSegment)) << "unbounded refinement";
  }
  else
  {
    EXPECT_EQ(st.RefinementSteps, 0u);
  }
  return sum;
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

/// Renders f with and without empty-space skipping (both checked), expects them bit for bit
/// equal, and returns the image without skipping (the reference).
Image ExpectSkippingChangesNothing(RayCaster& rc, Frame f)
{
  f.Settings.EmptySpaceSkipping = true;
  const Image skipped = PrepareAndCast(rc, f);
  CheckImage(rc, skipped);
  f.Settings.EmptySpaceSkipping = false;
  Image full = PrepareAndCast(rc, f);
  CheckImage(rc, full);
  ExpectBitIdentical(skipped, full, "skipping changes nothing");
  return full;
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

TEST(Watchdog, ReportsItsTimeout)
{
  EXPECT_GT(WatchdogSeconds(), 0.0);
}

std::string Name(SurfaceLocator l)
{
  static const char* n[] = { "None", "Linear", "Bisection", "Illinois" };
  return n[int(l)];
}
std::string Name(Reconstruction k)
{
  return k == Reconstruction::Trilinear ? "Trilinear" : "BSpline";
}

// =============================================================================================
// Plateaus: g_i == g_{i-1}, gray exactly equal to a threshold (at a sample, at a voxel, along a
// whole face), lower == upper.

TEST(Plateau, ConstantGrayPutsTheSurfaceOnTheIndicatorLevelAtEverySamplePhase)
{
  // Gray 100 everywhere (every pair of samples is a plateau), label 1 for x >= 12. The object's
  // class starts where label 1 enters the 2x2x2 neighbourhood, x = 11; no threshold separates,
  // so the surface is the indicator's 0.5 level, x = 11.5: between the two samples where they
  // bracket it, beyond the first sample inside where that lies in [11, 11.5) (until
  // 2026-12-17 the surface was that sample, anywhere in the band as the phase moved). The
  // normal is the indicator gradient (-1, 0, 0).
  Data d(24, 8, 8, ScalarType::UInt8);
  d.FillIndex([](int, int, int) { return 100; }, [](int i, int, int) { return i >= 12 ? 1 : 0; });
  for (const ObjectDesc& o : { Threshold(1, 50, 150), Threshold(1, 100, 100) })
  {
    for (double dt : { 0.5, 0.37, 0.1 })
    {
      SCOPED_TRACE("range [" + std::to_string(o.Lower) + ", " + std::to_string(o.Upper) + "], dt " + std::to_string(dt));
      Frame f = d.MakeFrame();
      f.Objects = { o };
      f.Settings.SampleDistance = dt;
      f.Settings.Tolerance = 1e-6;
      Parallel(f, dvec3(-3.13, 3.5, 3.5), dvec3(30, 3.5, 3.5), 3.4, 3.4, 12, 12);
      RayCaster rc;
      const Image img = PrepareAndCast(rc, f);
      CheckImage(rc, img);
      for (std::size_t p = 0; p < img.Label.size(); ++p)
      {
        ASSERT_EQ(img.Label[p], 1) << "pixel " << p;
        EXPECT_NEAR(img.Position[3 * p], 11.5, 1e-5);
        EXPECT_NEAR(img.Normal[3 * p], -1.f, 1e-5f);
      }
    }
  }
  // The plateau outside the range: nothing, however often the neighbourhood is reclassified.
  Frame f = d.MakeFrame();
  f.Objects = { Threshold(1, 150, 200) };
  Parallel(f, dvec3(-3, 3.5, 3.5), dvec3(30, 3.5, 3.5), 3.4, 3.4, 12, 12);
  RayCaster rc;
  const Image img = PrepareAndCast(rc, f);
  CheckImage(rc, img);
  EXPECT_EQ(std::count(img.Label.begin(), img.Label.end(), 0), 144);
}

TEST(Plateau, LabelsEndingInsideTheRangeGiveOneSurfaceAtEveryPhase)
{
  // A gray ramp g = 4 x; object 2 (range [81.2, 200], reached at x = 20.3) is labelled only for
  // x >= 22, after label 0 (unclassified) or a hidden object 1 whose range touches 2's. No
  // threshold bounds 2 where its label begins: rule 3, the indicator's 0.5 level, x = 21.5. The
  // class begins at x = 21, where label 2 enters the 2x2x2 neighbourhood, so the first sample
  // inside may lie before the level: the surface must not follow it (until 2026-12-17 it was that
  // sample, anywhere in [21, 21.5) as the phase moved).
  Data d(40, 12, 12);
  for (int before : { 0, 1 })
  {
    d.FillIndex([](int i, int, int) { return 4.0 * i; }, [before](int i, int, int) { return i >= 22 ? 2 : before; });
    for (SurfaceLocator l : { SurfaceLocator::Bisection, SurfaceLocator::Illinois })
    {
      for (double dt : { 0.5, 0.37, 0.25, 0.1 })
      {
        for (double phase : { 0.0, 0.13, 0.29, 0.41 })
        {
          SCOPED_TRACE(std::string(before ? "after a hidden object" : "after label 0") + ", " + Name(l) + ", dt " +
            std::to_string(dt) + ", eye at x = " + std::to_string(-3 - phase));
          Frame f = d.MakeFrame();
          ObjectDesc hidden = Threshold(1, 40, 81.19);
          hidden.Visible = false;
          f.Objects = { hidden, Threshold(2, 81.2, 200) };
          f.Settings.SampleDistance = dt;
          f.Settings.Locator = l;
          Parallel(f, dvec3(-3 - phase, 5.5, 5.5), dvec3(30, 5.6, 5.45), 4, 4, 8, 8);
          RayCaster rc;
          const Image img = ExpectSkippingChangesNothing(rc, f);
          EXPECT_EQ(img.Stats.UnbracketedRoots, 0u);
          for (std::size_t p = 0; p < img.Label.size(); ++p)
          {
            ASSERT_EQ(img.Label[p], 2) << "pixel " << p;
            // Bisection stops where the indicator is within 1e-3 of 0.5; it has slope 1 here.
            EXPECT_NEAR(img.Position[3 * p], 21.5, 1.1e-3) << "pixel " << p;
            EXPECT_NEAR(img.Normal[3 * p], -1.f, 1e-5f);
          }
        }
      }
    }
  }
}

TEST(Plateau, LabelsEndingInsideTheRangeSeenAtGrazingIncidence)
{
  // The scene above (label 2 from x = 22 after label 0, its range holding every value there)
  // seen at 70 and 80 degrees from the plane's normal: the band between the cell face where the
  // class begins and the level, half a voxel deep, is 1.5 and 2.9 voxels long along the ray.
  // The surface is still the level x = 21.5 (a search of one voxel along the ray left half of
  // the hits at 70 degrees on the first sample inside, half a voxel before).
  Data d(40, 40, 12);
  d.FillIndex([](int i, int, int) { return 4.0 * i; }, [](int i, int, int) { return i >= 22 ? 2 : 0; });
  for (double incidence : { 70.0, 80.0 })
  {
    for (double dt : { 0.5, 0.25 })
    {
      SCOPED_TRACE("incidence " + std::to_string(incidence) + ", dt " + std::to_string(dt));
      const double a = glm::radians(incidence);
      const dvec3 dir = glm::normalize(dvec3(std::cos(a), std::sin(a), 0.05));
      const dvec3 target(21.5, 18, 6); // (the level within the volume along every ray)
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(2, 81.2, 200) };
      f.Settings.SampleDistance = dt;
      Parallel(f, target - 40.0 * dir, target, 3, 3, 16, 16, 0.0, 80.0);
      RayCaster rc;
      const Image img = ExpectSkippingChangesNothing(rc, f);
      int hits = 0;
      for (std::size_t p = 0; p < img.Label.size(); ++p)
      {
        const dvec3 x(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]);
        if (img.Label[p] != 2 || x.y < 1 || x.z < 1 || x.z > 10)
          continue; // (a cut face of the volume)
        ++hits;
        EXPECT_NEAR(x.x, 21.5, 1.1e-3) << "pixel " << p << " y " << x.y << " z " << x.z;
      }
      EXPECT_GT(hits, 150);
    }
  }
}

TEST(Plateau, GrayEqualToTheThresholdAtASampleAndAtTheRayStart)
{
  // g = 10 x along x: the ray from x = -5 with dt = 0.5 samples x = 0, 0.5, 1, ... exactly, so
  // the sample at x = 5 has g = 50 = Lower exactly (and g = 100 = Upper coming from above).
  Data up(16, 6, 6), down(16, 6, 6);
  up.FillIndex([](int i, int, int) { return 10.0 * i; }, [](int, int, int) { return 1; });
  down.FillIndex([](int i, int, int) { return 150.0 - 10.0 * i; }, [](int, int, int) { return 1; });
  struct Case
  {
    const Data* D;
    ObjectDesc O;
  };
  for (const Case& c : { Case{ &up, Threshold(1, 50, 1000) }, Case{ &down, Threshold(1, 0, 100) } })
  {
    for (SurfaceLocator l : { SurfaceLocator::None, SurfaceLocator::Linear, SurfaceLocator::Bisection, SurfaceLocator::Illinois })
    {
      for (const dvec3 yz : { dvec3(0, 2.5, 2.5), dvec3(0, 2, 2), dvec3(0, 2, 3.5) })
      {
        SCOPED_TRACE(Name(l) + " y " + std::to_string(yz.y) + " z " + std::to_string(yz.z));
        Frame f = c.D->MakeFrame();
        f.Objects = { c.O };
        f.Settings.Locator = l;
        f.Settings.SampleDistance = 0.5;
        f.Settings.Tolerance = 1e-9;
        SingleRay(f, dvec3(-5, yz.y, yz.z), dvec3(1, 0, 0), 40);
        RayCaster rc;
        const Image img = PrepareAndCast(rc, f);
        CheckImage(rc, img);
        ASSERT_EQ(img.Label[0], 1);
        if (l == SurfaceLocator::None)
          EXPECT_NEAR(img.Position[0], 5.0, 1e-5) << "the first sample inside is the one on the threshold";
        else
          EXPECT_NEAR(img.Position[0], 5.0, 1e-6);
        EXPECT_NEAR(img.Normal[0], -1.f, 1e-5f);
        // The ray starting on the voxel where g equals the threshold: a cut face at its origin.
        SingleRay(f, dvec3(5, yz.y, yz.z), dvec3(1, 0, 0), 40);
        const Image start = PrepareAndCast(rc, f);
        const Summary sum = CheckImage(rc, start);
        ASSERT_EQ(start.Label[0], 1);
        EXPECT_EQ(sum.CutFaces, 1);
        EXPECT_NEAR(start.Position[0], 5.0, 1e-5);
      }
    }
  }
}

TEST(Plateau, ThresholdEqualToAnIsolatedPeakAndTheSymmetricFallbackNormal)
{
  // One voxel of 200 in zeros; range [200, 1000]: only the voxel point itself is inside. A
  // ray whose lattice lands on it hits it (|x - voxel| <= 1e-6 after bisection to the bracket
  // width), any other ray misses. At the voxel the B-spline gradient of the symmetric peak is
  // exactly 0 and the label indicator is constant: the normal falls back to -d.
  Data d(17, 17, 17);
  d.FillIndex([](int i, int j, int k) { return i == 8 && j == 8 && k == 8 ? 200.0 : 0.0; },
    [](int, int, int) { return 1; });
  const dvec3 voxel(8, 8, 8);
  const dvec3 dirs[] = { { 1, 0, 0 }, { -1, 0, 0 }, { 0, 1, 0 }, { 0, 0, -1 }, { 1, 1, 1 }, { -1, 1, 0 } };
  for (SurfaceLocator l : { SurfaceLocator::None, SurfaceLocator::Bisection, SurfaceLocator::Illinois })
  {
    for (dvec3 dir : dirs)
    {
      dir = glm::normalize(dir);
      SCOPED_TRACE(Name(l) + " dir " + std::to_string(dir.x) + " " + std::to_string(dir.y) + " " + std::to_string(dir.z));
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(1, 200, 1000) };
      f.Settings.Locator = l;
      f.Settings.Tolerance = 1e-9;
      f.Settings.SampleDistance = 0.5;
      SingleRay(f, voxel - 6.0 * dir, dir, 30);
      RayCaster rc;
      Image img = PrepareAndCast(rc, f);
      CheckImage(rc, img);
      if (std::fabs(dir.x) == 1 || std::fabs(dir.y) == 1 || std::fabs(dir.z) == 1)
      {
        ASSERT_EQ(img.Label[0], 1) << "an axis ray whose sample lands on the peak";
      }
      if (img.Label[0])
      {
        const dvec3 x(img.Position[0], img.Position[1], img.Position[2]);
        EXPECT_LE(glm::length(x - voxel), 1e-6);
        if (l == SurfaceLocator::None)
        {
          EXPECT_GE(img.Stats.ZeroGradients, 1u);
          EXPECT_NEAR(img.Normal[0], -dir.x, 1e-6);
          EXPECT_NEAR(img.Normal[1], -dir.y, 1e-6);
          EXPECT_NEAR(img.Normal[2], -dir.z, 1e-6);
        }
      }
      // Beside the peak: nothing.
      SingleRay(f, voxel + dvec3(0.0, 0.3, 0.2) - 6.0 * dir, dir, 30);
      img = PrepareAndCast(rc, f);
      CheckImage(rc, img);
      EXPECT_EQ(img.Label[0], 0);
    }
  }
}

TEST(Outlier, OneFarValueChangesNothing)
{
  // A distance-field sphere and one voxel of 1e30 or FLT_MAX (a common "no data" marker) far
  // from its surface: in a corner, of no object, or at the centre, of the sphere's label. The
  // outlier widened the gray range, and the tolerance of the surface location and the
  // flat-gradient bound were fractions of it: every gradient was flat (surfaces unshaded), and
  // bisection stopped at its first midpoint. Now both come from the range where the table's
  // labels are, without an isolated spike's cells: the image is as accurate as without the
  // outlier, and the same bit for bit where the outlier's cells hold no label of the table.
  const dvec3 c(15.3, 15.6, 15.2);
  const double R = 9.0;
  for (const GradientMethod g : { GradientMethod::Analytic, GradientMethod::CentralDifferences, GradientMethod::BSpline })
  {
    for (const SurfaceLocator l : { SurfaceLocator::Bisection, SurfaceLocator::Illinois })
    {
      Image reference;
      struct Spike
      {
        double Value;
        int At[3];
      };
      const Spike spikes[] = { { 0.0, { 0, 0, 0 } }, { 1e30, { 0, 0, 0 } }, { double(kFloatMax), { 0, 0, 0 } },
        { -double(kFloatMax), { 0, 0, 0 } }, { 1e30, { 15, 15, 15 } }, { -double(kFloatMax), { 16, 15, 15 } } };
      for (const Spike& spike : spikes)
      {
        const double outlier = spike.Value;
        SCOPED_TRACE("outlier " + std::to_string(outlier) + " at " + std::to_string(spike.At[0]) + ", gradient " +
          std::to_string(int(g)) + ", " + Name(l));
        Data d = SphereField(32, 32, 32, dmat4(1.0), c, R);
        if (outlier != 0)
          d.SetGray(d.Index(spike.At[0], spike.At[1], spike.At[2]), outlier);
        Frame f = d.MakeFrame();
        f.Objects = { Threshold(1, 100, 1e9) };
        f.Settings.Gradient = g;
        f.Settings.Locator = l;
        Parallel(f, c - dvec3(30, 2, -1), c, 12, 12, 32, 32, 0.0, 100.0);
        RayCaster rc;
        const Image img = PrepareAndCast(rc, f);
        CheckImage(rc, img);
        EXPECT_EQ(img.Stats.ZeroGradients, 0u);
        int hits = 0;
        double worst = 0, farthest = 0; // degrees from the sphere's normal; voxels from the sphere
        for (std::size_t p = 0; p < img.Label.size(); ++p)
        {
          if (!img.Label[p])
            continue;
          ++hits;
          const dvec3 x(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]);
          const dvec3 n(img.Normal[3 * p], img.Normal[3 * p + 1], img.Normal[3 * p + 2]);
          const double cosine = glm::dot(glm::normalize(x - c), n);
          worst = std::max(worst, std::acos(std::min(1.0, cosine)) * 180.0 / 3.14159265358979);
          farthest = std::max(farthest, std::fabs(glm::length(x - c) - R));
        }
        EXPECT_GT(hits, 300);
        EXPECT_LT(worst, 5.0);
        EXPECT_LT(farthest, 0.05);
        if (outlier == 0)
        {
          reference = img;
        }
        else if (spike.At[0] == 0)
        {
          // (Within the sphere's cells the spike's cells are trimmed, and the range's ends
          // are other cells': the same accuracy, not the same bits.)
          EXPECT_EQ(img.Position, reference.Position);
          EXPECT_EQ(img.Normal, reference.Normal);
          EXPECT_EQ(img.Label, reference.Label);
        }
      }
    }
  }
}

TEST(Tolerance, AnotherObjectChangesNothing)
{
  // Each object's tolerance is a fraction of the gray range where its own label is: adding
  // another object, of another contrast, or making it manual, leaves the first's surfaces
  // exactly where they were (with one width for the whole table they moved by 0.07 voxel).
  const dvec3 c1(8.2, 15.6, 15.2), c2(24.4, 15.1, 15.3); // labelled balls 4.7 voxels apart
  Data d(32, 32, 32);
  d.Fill([&](const dvec3& w) {
    return std::max(100.0 + 20.0 * (5.5 - glm::length(w - c1)), 1000.0 + 300.0 * (4.5 - glm::length(w - c2)));
  }, [&](const dvec3& w) { return glm::length(w - c1) < 6.0 ? 1 : (glm::length(w - c2) < 5.5 ? 2 : 0); });
  auto render = [&](const std::vector<ObjectDesc>& objects) {
    Frame f = d.MakeFrame();
    f.Objects = objects;
    Parallel(f, c1 - dvec3(30, 2, -1), c1, 8, 8, 32, 32, 0.0, 100.0);
    RayCaster rc;
    Image img = PrepareAndCast(rc, f);
    CheckImage(rc, img);
    return img;
  };
  const Image alone = render({ Threshold(1, 100, 1e9) });
  ObjectDesc other = Threshold(2, 1000, 1e9);
  const Image both = render({ Threshold(1, 100, 1e9), other });
  other.Manual = true;
  const Image manual = render({ Threshold(1, 100, 1e9), other });
  // (Rays that miss the first sphere may go on to the second: only the first's pixels compare.)
  int hits = 0, moved = 0;
  for (std::size_t p = 0; p < alone.Label.size(); ++p)
  {
    if (alone.Label[p] != 1)
      continue;
    ++hits;
    for (const Image* img : { &both, &manual })
    {
      bool same = img->Label[p] == 1;
      for (int a = 0; a < 3; ++a)
        same = same && img->Position[3 * p + a] == alone.Position[3 * p + a];
      moved += !same;
    }
  }
  EXPECT_GT(hits, 300);
  EXPECT_EQ(moved, 0);
}

TEST(Tolerance, NeitherANeighboursValuesNorALabelOfTheSameHashChangeIt)
{
  // The tolerance of object 1 is a fraction of the gray range of its own voxels. Two things
  // that are not its voxels: label 3 touching the back of its ball with gray values of 1e5
  // (they share 4^3 blocks with it), and far away a label whose signature bit is label 1's
  // (LabelBit) with values of 1e6. Until 2026-12-17 the range was taken over whole blocks and
  // per signature bit: either one widened it and moved the ball's front surface (with fewer
  // refinement steps) although neither object is in the table.
  const dvec3 c1(8.2, 15.6, 15.2);
  std::int64_t same = 2;
  while (LabelBit(same) != LabelBit(1))
    ++same;
  auto ball = [&](const dvec3& w) { return 100.0 + 20.0 * (5.5 - glm::length(w - c1)); };
  Data alone(32, 32, 32), crowded(32, 32, 32);
  alone.Fill(ball, [&](const dvec3& w) { return glm::length(w - c1) < 6.0 ? 1 : 0; });
  crowded.Fill(
    [&](const dvec3& w) { return w.x > c1.x + 4.0 && w.x < c1.x + 9.0 ? 1e5 : (w.x > 26 ? 1e6 : ball(w)); },
    [&](const dvec3& w) -> std::int64_t {
      return glm::length(w - c1) < 6.0 && w.x <= c1.x + 4.0 ? 1 : (w.x > c1.x + 4.0 && w.x < c1.x + 9.0 ? 3 : (w.x > 26 ? same : 0));
    });
  auto render = [&](const Data& d) {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    Parallel(f, c1 - dvec3(30, 2, -1), c1, 4, 4, 32, 32, 0.0, 100.0);
    RayCaster rc;
    Image img = PrepareAndCast(rc, f);
    CheckImage(rc, img);
    return img;
  };
  const Image a = render(alone), b = render(crowded);
  int hits = 0, moved = 0;
  for (std::size_t p = 0; p < a.Label.size(); ++p)
  {
    if (a.Label[p] != 1)
      continue;
    ++hits;
    bool equal = b.Label[p] == 1;
    for (int k = 0; k < 3; ++k)
      equal = equal && a.Position[3 * p + k] == b.Position[3 * p + k];
    moved += !equal;
  }
  EXPECT_GT(hits, 500);
  EXPECT_EQ(moved, 0) << "label " << same << " shares label 1's bit";
}

TEST(Tolerance, ScalingTheDataByAPowerOfTwoChangesNothing)
{
  // Gray values and ranges times 2^-5 or 2^7: every interpolation, threshold and tolerance
  // scales exactly, so the image is the same. A small blob in a constant labelled background
  // (the object's cells trimmed as a spike leave a range of width 0) used to fall back to an
  // absolute tolerance of 1, which is coarse for data below 1: bisection stopped at once.
  const dvec3 c(15.0, 16.0, 15.0); // a peak at a voxel: its blob lies in at most 8 cells
  Image reference;
  for (const double scale : { 1.0, 1.0 / 32, 128.0 })
  {
    SCOPED_TRACE("scale " + std::to_string(scale));
    Data d(32, 32, 32);
    d.Fill([&](const dvec3& w) { return scale * std::max(0.0, 1.0 - 0.8 * glm::length(w - c)); },
      [](const dvec3&) { return 1; });
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 0.5 * scale, 2 * scale) };
    Parallel(f, c - dvec3(30, 2, -1), c, 1.2, 1.2, 32, 32, 0.0, 100.0);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    CheckImage(rc, img);
    int hits = 0;
    for (std::int32_t l : img.Label)
      hits += l == 1;
    EXPECT_GT(hits, 100);
    if (scale == 1.0)
    {
      reference = img;
      EXPECT_GT(img.Stats.RefinementSteps, 4 * std::uint64_t(hits));
    }
    else
    {
      EXPECT_EQ(img.Position, reference.Position);
      EXPECT_EQ(img.Stats.RefinementSteps, reference.Stats.RefinementSteps);
    }
  }
}

TEST(Plateau, ThresholdAlongAWholeFaceAndADegenerateRange)
{
  // g = 0 (x < 8), 100 (x = 8), 200 (x > 8): the level set 100 is exactly the plane x = 8.
  Data d(17, 9, 9, ScalarType::UInt8);
  d.FillIndex([](int i, int, int) { return i < 8 ? 0 : (i == 8 ? 100 : 200); }, [](int, int, int) { return 1; });
  for (Reconstruction k : { Reconstruction::Trilinear, Reconstruction::CubicBSpline })
  {
    SCOPED_TRACE(Name(k));
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 255) };
    f.Settings.Kernel = k;
    f.Settings.Tolerance = 1e-7;
    Parallel(f, dvec3(-3.17, 4, 4), dvec3(20, 4, 4), 4.0, 4.0, 16, 16);
    RayCaster rc;
    Image img = PrepareAndCast(rc, f);
    Expect plane;
    plane.SignedDistance = [](const dvec3& w, int) { return 8.0 - w.x; };
    plane.Bound = 1e-5;
    // The B-spline is not exact next to the grid's border (clamped samples): look inside.
    if (k == Reconstruction::Trilinear)
    {
      const Summary s = CheckImage(rc, img, plane);
      EXPECT_EQ(s.Checked, 256);
    }
    // Rays along y inside the plane x = 8: every sample is exactly on the threshold, so the
    // whole ray is inside: a cut face where it enters (y = 0), with that face's normal.
    for (double z : { 4.0, 4.5, 0.0 })
    {
      SingleRay(f, dvec3(8, -2, z), dvec3(0, 1, 0), 20);
      img = PrepareAndCast(rc, f);
      const Summary s = CheckImage(rc, img);
      ASSERT_EQ(img.Label[0], 1) << "z " << z;
      EXPECT_EQ(s.CutFaces, 1);
      EXPECT_EQ(img.Position[0], 8.0);
      EXPECT_NEAR(img.Position[1], 0.0, 1e-12);
      EXPECT_NEAR(img.Normal[1], -1.f, 1e-6f);
    }
  }
  // lower == upper == 100: the object is the plane itself. An aligned lattice samples it
  // exactly (every ray hits x = 8); an unaligned one may miss it, but never hits elsewhere.
  for (double eyeX : { -3.0, -3.123 })
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 100) };
    f.Settings.Tolerance = 1e-7;
    Parallel(f, dvec3(eyeX, 4, 4), dvec3(20, 4, 4), 4.0, 4.0, 16, 16);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    Expect plane;
    plane.SignedDistance = [](const dvec3& w, int) { return 8.0 - w.x; };
    plane.Bound = 1e-6;
    const Summary s = CheckImage(rc, img, plane);
    if (eyeX == -3.0)
    {
      EXPECT_EQ(s.Hits, 256);
    }
  }
}

// =============================================================================================
// Rays along the axes, face and body diagonals, through voxel corners, edges and faces,
// starting exactly on a voxel face and on the volume's boundary.

TEST(Rays, AxesDiagonalsCornersEdgesAndFaces)
{
  // Linear fields: every reconstruction is exact on them (inside the B-spline's unclamped
  // region), so each hit must be on the plane within the locator's tolerance: |sd| <= 1e-5.
  struct Plane
  {
    dvec3 N; // unit normal: the object is dot(N, x - X0) >= 0
    dvec3 X0;
    std::vector<dvec3> Points; // points on the plane the rays go through
  };
  const dvec3 diag = glm::normalize(dvec3(1, 1, 1));
  const Plane planes[] = {
    { dvec3(1, 0, 0), dvec3(8, 8, 8), { { 8, 8, 8 }, { 8, 8, 8.5 }, { 8, 8.5, 8.5 }, { 8, 8.3, 7.9 } } },
    { diag, dvec3(8, 8, 8), { { 8, 8, 8 }, { 7.5, 8.5, 8 }, { 8.25, 7.5, 8.25 } } },
  };
  std::vector<dvec3> dirs;
  for (int x = -1; x <= 1; ++x)
    for (int y = -1; y <= 1; ++y)
      for (int z = -1; z <= 1; ++z)
        if (x || y || z)
          dirs.push_back(glm::normalize(dvec3(x, y, z)));
  dirs.push_back(glm::normalize(dvec3(0.3, -0.7, 0.2)));
  int rays = 0, hits = 0;
  for (const Plane& pl : planes)
  {
    Data d(17, 17, 17);
    d.Fill([&](const dvec3& w) { return 100.0 + 20.0 * glm::dot(pl.N, w - pl.X0); }, [](const dvec3&) { return 1; });
    Expect truth;
    truth.SignedDistance = [&](const dvec3& w, int) { return -glm::dot(pl.N, w - pl.X0); };
    truth.Bound = 1e-5;
    RayCaster rc;
    for (Reconstruction k : { Reconstruction::Trilinear, Reconstruction::CubicBSpline })
      for (SurfaceLocator l : { SurfaceLocator::Linear, SurfaceLocator::Bisection, SurfaceLocator::Illinois })
        for (const dvec3& point : pl.Points)
          for (const dvec3& dir : dirs)
            for (double back : { 20.0, 3.0, 0.0 }) // from outside, from inside, from the point itself
            {
              Frame f = d.MakeFrame();
              f.Objects = { Threshold(1, 100, 1e9) };
              f.Settings.Kernel = k;
              f.Settings.Locator = l;
              f.Settings.Tolerance = 1e-8;
              SingleRay(f, point - back * dir, dir, 40);
              const Image img = PrepareAndCast(rc, f);
              std::ostringstream what;
              what << Name(k) << " " << Name(l) << " through (" << point.x << ", " << point.y << ", " << point.z
                   << ") along (" << dir.x << ", " << dir.y << ", " << dir.z << ") from " << back;
              // B-spline: only hits away from the clamped border are exact.
              Expect e = truth;
              if (k == Reconstruction::CubicBSpline)
              {
                const dvec3 x(img.Position[0], img.Position[1], img.Position[2]);
                if (img.Label[0] && (glm::length(x - dvec3(8.0)) > 5.0))
                  e.Bound = kInf;
              }
              CheckImage(rc, img, e, what.str());
              ++rays;
              hits += img.Label[0] != 0;
              // A ray that starts outside the object and points into it must hit (the plane
              // crosses the whole volume within it).
              if (back > 0 && glm::dot(dir, pl.N) > 0)
              {
                EXPECT_EQ(img.Label[0], 1) << what.str();
              }
            }
  }
  EXPECT_GT(hits, rays / 3);
  // Starting exactly on a voxel face inside the volume (x = 4), and on the volume's face x = 0.
  Data d(17, 17, 17);
  d.FillIndex([](int i, int, int) { return 100.0 + 20.0 * (i - 8); }, [](int, int, int) { return 1; });
  for (double x0 : { 4.0, 0.0, -0.0 })
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    f.Settings.Tolerance = 1e-8;
    SingleRay(f, dvec3(x0, 8.5, 8), dvec3(1, 0, 0), 40);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    CheckImage(rc, img);
    ASSERT_EQ(img.Label[0], 1);
    EXPECT_NEAR(img.Position[0], 8.0, 1e-6);
  }
}

TEST(Rays, SubnormalDirectionComponentsLeapNoOccluder)
{
  // A light direction with a subnormal component (a user's (1e-310, 0, 1) light position
  // normalizes to one) gave its shadow rays an infinite reciprocal on that axis; where the
  // ray starts exactly on a macro-cell face of that axis, the face's ray parameter was
  // 0 * inf = NaN, and the walk over leapable cells chose the wrong face and leapt the rest
  // of the ray: no shadow. The plane x + z = 30 (or x + y) faces the light from -x; a slab at x in
  // [2, 4] stands between them, out of the camera's sight. Camera rows lie on integers, so
  // shadow rays start on the faces 8, 16 and 24 of the row axis; with a central-difference
  // normal (exactly 0 along that axis) they start there exactly. The plane must be black in
  // every pixel, with and without skipping, for every sign and size of the tiny component
  // (-1e-310 and -4.9e-324 failed before).
  for (int axis : { 1, 2 })
  {
    // The camera looks along the third axis, over which the plane rises: x + z or x + y = 30.
    const int depth = 3 - axis;
    Data d(34, 34, 34);
    d.FillIndex([&](int i, int j, int k) { return (i >= 2 && i <= 4) ? 400.0 : 10.0 * (i + (depth == 2 ? k : j)); },
      [&](int i, int, int) -> std::int64_t { return i >= 1 && i <= 5 ? 2 : (i >= 8 ? 1 : 0); });
    for (const double tiny : { -1e-310, 1e-310, -4.9e-324, -1e-300 })
    {
      std::ostringstream trace;
      trace << "component " << tiny << " on axis " << axis;
      SCOPED_TRACE(trace.str());
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(1, 300, 380), Threshold(2, 350, 1e9) };
      f.Objects[0].Ambient = 0;
      f.Objects[0].Specular = 0;
      f.Settings.Gradient = GradientMethod::CentralDifferences;
      dvec3 view(0.0), up(0.0);
      view[depth] = 1;
      up[axis] = 1;
      const dvec3 target(18, 16.5, 16.5);
      // The image spans x in [10, 26] and 16 rows on the integers 9 ... 24 of the other axis.
      Parallel(f, target - 40.0 * view, target, 8, 8, 16, 16, 0.0, 80.0, up);
      f.Lights.clear();
      LightDesc light;
      light.Direction = dvec3(-1, 0, 0);
      light.Direction[axis] = tiny;
      light.SpecularColor = vec3(0.f);
      f.Lights.push_back(light);
      f.Settings.Shadows = true;
      RayCaster rc;
      const Image full = ExpectSkippingChangesNothing(rc, f);
      int plane = 0, bright = 0;
      for (std::size_t p = 0; p < full.Label.size(); ++p)
      {
        plane += full.Label[p] == 1;
        bright += full.Label[p] == 1 && full.Color[4 * p] > 0;
      }
      EXPECT_GT(plane, 200);
      EXPECT_EQ(bright, 0);
    }
  }
}

// =============================================================================================
// Grazing rays.

TEST(Grazing, TangentRaysToASphere)
{
  // Rays along +x whose distance b from the centre sweeps the tangent, R - 0.6 .. R + 0.3.
  // What is guaranteed (with delta the reconstruction error bound of the sphere):
  //  - b > R + delta: no hit (nothing is invented outside the reconstructed object);
  //  - the chord of the ray through the sphere of radius R - delta is longer than the sample
  //    distance: a hit (some sample lies inside, so the object cannot be missed);
  //  - in between, hit or miss (a chord shorter than dt may fall between two samples);
  //  - every hit, however grazing, is on the reconstructed surface: |r - R| <= delta + tol.
  const dvec3 c(15.3, 15.6, 15.45);
  const double R = 10;
  Data d = SphereField(32, 32, 32, dmat4(1.0), c, R);
  const double delta = SphereInterpolationBound(d, R);
  int mustHit = 0, mustMiss = 0, free = 0;
  for (Reconstruction k : { Reconstruction::Trilinear, Reconstruction::CubicBSpline })
    for (SurfaceLocator l : { SurfaceLocator::Bisection, SurfaceLocator::Illinois, SurfaceLocator::Linear })
      for (double dt : { 0.5, 0.1 })
        for (int orient = 0; orient < 2; ++orient)
        {
          SCOPED_TRACE(Name(k) + " " + Name(l) + " dt " + std::to_string(dt) + " orientation " + std::to_string(orient));
          // orient 0: the offset along +y; 1: along an oblique direction, rays along (1, 0, 1)/sqrt 2.
          const dvec3 dir = orient ? glm::normalize(dvec3(1, 0, 1)) : dvec3(1, 0, 0);
          const dvec3 off = orient ? glm::normalize(dvec3(-1, 1, 1)) : dvec3(0, 1, 0);
          const dvec3 side = glm::cross(dir, off);
          Frame f = d.MakeFrame();
          f.Objects = { Threshold(1, 100, 1e9) };
          f.Settings.Kernel = k;
          f.Settings.Locator = l;
          f.Settings.SampleDistance = dt;
          f.Settings.Tolerance = 1e-7;
          const int n = 181;
          const dvec3 mid = c + (R - 0.15) * off;
          Parallel(f, mid - 30.0 * dir, mid + 30.0 * dir, 1e-3, 0.45, 1, n, 0.0, 60.0, off);
          (void)side;
          RayCaster rc;
          const Image img = PrepareAndCast(rc, f);
          Expect e;
          e.SignedDistance = SphereTruth(c, R);
          // Linear interpolation between the two samples only guarantees the bracket.
          e.Bound = l == SurfaceLocator::Linear ? delta + dt : delta + 1e-4;
          CheckImage(rc, img, e);
          for (int j = 0; j < n; ++j)
          {
            const double ndcY = 2.0 * (j + 0.5) / n - 1.0;
            const double b = glm::length(dvec3(UnprojectNdc(f.Camera.NdcToWorld, 0.0, ndcY, -1.0)) - c -
              glm::dot(UnprojectNdc(f.Camera.NdcToWorld, 0.0, ndcY, -1.0) - c, dir) * dir);
            const double rIn = R - delta;
            const double chord = b < rIn ? 2.0 * std::sqrt(rIn * rIn - b * b) : 0.0;
            if (b > R + delta)
            {
              ++mustMiss;
              EXPECT_EQ(img.Label[j], 0) << "b - R = " << b - R;
            }
            else if (chord > dt * 1.0001)
            {
              ++mustHit;
              EXPECT_EQ(img.Label[j], 1) << "b - R = " << b - R << ", chord " << chord;
            }
            else
            {
              ++free;
            }
          }
        }
  EXPECT_GT(mustHit, 0);
  EXPECT_GT(mustMiss, 0);
  EXPECT_GT(free, 0);
}

// =============================================================================================
// Cameras: inside an object, inside the unclassified gap of nested shells, exactly on the
// volume's boundary, near plane cutting through a surface, near plane just before the volume.

TEST(Camera, InsideAnObject)
{
  const dvec3 c(15.3, 15.6, 15.45);
  Data d = SphereField(32, 32, 32, dmat4(1.0), c, 10);
  for (const dvec3 look : { dvec3(1, 0, 0), dvec3(-0.3, 0.8, 0.5), dvec3(0, 0, -1) })
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    Perspective(f, c + dvec3(0.4, -0.3, 0.2), c + 10.0 * look, 70, 0.5, 100, 24, 18);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    const Summary s = CheckImage(rc, img);
    // Every ray starts inside: all cut faces at the near plane, at depth 0.
    EXPECT_EQ(s.Hits, 24 * 18);
    EXPECT_EQ(s.CutFaces, 24 * 18);
    for (float z : img.Depth)
      EXPECT_LE(z, 1e-6f);
  }
}

TEST(Camera, InsideTheUnclassifiedGapOfNestedShells)
{
  // g = 10 (30 - r); labels 1 (16 < r <= 24), 2 (8 < r <= 16), 3 (r <= 8). Ranges with gaps:
  // object 1 [60, 120] is 18 <= r <= 24, object 2 [150, 200] is 10 <= r <= 15; between them
  // (15 < r < 18) nothing is classified. The camera sits at r = 16.5 in that gap: a ray hits the
  // sphere r = 15 (object 2) if it enters it, else object 1's inner surface r = 18 (reached
  // from above its range: its Upper bound is the threshold).
  const dvec3 c(31.7, 32.2, 31.9);
  Data d(64, 64, 64);
  d.Fill([&](const dvec3& w) { return 10.0 * (30.0 - glm::length(w - c)); },
    [&](const dvec3& w) {
      const double r = glm::length(w - c);
      return r <= 8 ? 3 : (r <= 16 ? 2 : (r <= 24 ? 1 : 0));
    });
  const double delta = 2.0 / 6.0 * 3.0 / 15.0; // SphereInterpolationBound at r = 15
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1, 1);
  int checked = 0;
  for (int view = 0; view < 6; ++view)
  {
    const dvec3 eye = c + 16.5 * glm::normalize(dvec3(u(rng), u(rng), u(rng)));
    const dvec3 look = glm::normalize(dvec3(u(rng), u(rng), u(rng)));
    for (Reconstruction k : { Reconstruction::Trilinear, Reconstruction::CubicBSpline })
    {
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(1, 60, 120), Threshold(2, 150, 200), Threshold(3, 230, 1000) };
      f.Settings.Kernel = k;
      f.Settings.Tolerance = 1e-7;
      Perspective(f, eye, eye + look, 90, 0.01, 200, 24, 24);
      RayCaster rc;
      const Image img = PrepareAndCast(rc, f);
      Expect e;
      e.SignedDistance = [&](const dvec3& w, int label) {
        const double r = glm::length(w - c);
        return label == 2 ? r - 15.0 : (label == 1 ? 18.0 - r : kNaN);
      };
      e.Bound = delta + 1e-4;
      const Summary s = CheckImage(rc, img, e, "view " + std::to_string(view));
      EXPECT_EQ(s.CutFaces, 0) << "the camera is in unclassified space";
      // The label of each pixel, from the exact field (except within 0.2 of tangency).
      const double lo[3] = { 0, 0, 0 }, hi[3] = { 63, 63, 63 };
      for (int j = 0; j < 24; ++j)
        for (int i = 0; i < 24; ++i)
        {
          const PixelRay r = RayOfPixel(f, i, j, lo, hi);
          const dvec3 m = r.Origin - c;
          const double closest = glm::length(m - glm::dot(m, r.Dir) * r.Dir);
          if (std::fabs(closest - 15.0) < 0.2)
            continue;
          const bool inner = closest < 15.0 && glm::dot(m, r.Dir) < 0;
          EXPECT_EQ(img.Label[std::size_t(j) * 24 + i], inner ? 2 : 1) << "pixel " << i << ", " << j;
          ++checked;
        }
    }
  }
  EXPECT_GT(checked, 3000);
}

TEST(Camera, ExactlyOnTheVolumeBoundary)
{
  // A slab object x <= 5 (g = 100 + 20 (5 - x)) in 17 x 9 x 9.
  Data d(17, 9, 9);
  d.FillIndex([](int i, int, int) { return 100.0 + 20.0 * (5 - i); }, [](int, int, int) { return 1; });
  // Eye on the face x = 0, looking in: every ray starts inside, cut faces exactly at x = 0.
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    Parallel(f, dvec3(0, 4, 4), dvec3(10, 4, 4), 4, 4, 16, 16);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    const Summary s = CheckImage(rc, img);
    EXPECT_EQ(s.CutFaces, 256);
    for (std::size_t p = 0; p < 256; ++p)
      EXPECT_EQ(img.Position[3 * p], 0.0);
  }
  // Eye on a corner, perspective into the volume; eye on an edge.
  for (const dvec3 eye : { dvec3(0, 0, 0), dvec3(0, 0, 4), dvec3(16, 8, 8) })
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    Perspective(f, eye, dvec3(8, 4, 4), 100, 1e-9, 50, 16, 16);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    Expect e;
    e.SignedDistance = [](const dvec3& w, int) { return w.x - 5.0; };
    e.Bound = 1e-3 * 20; // tolerance 1e-3 of the range (~320) over the slope 20
    CheckImage(rc, img, e);
  }
  // Eye on the far face looking out: the ray's interval in the volume is one point.
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, -1e9, 1e9) };
    SingleRay(f, dvec3(16, 4, 4), dvec3(1, 0, 0), 10);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    CheckImage(rc, img);
    EXPECT_EQ(img.Label[0], 1); // the single point is inside: a cut face there
    EXPECT_EQ(img.Position[0], 16.0);
  }
}

TEST(Camera, NearPlaneCutsThroughASurface)
{
  const dvec3 c(15.3, 15.6, 15.45);
  const double R = 10;
  Data d = SphereField(32, 32, 32, dmat4(1.0), c, R);
  const double delta = SphereInterpolationBound(d, R);
  for (int persp = 0; persp < 2; ++persp)
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    f.Settings.Tolerance = 1e-7;
    const dvec3 eye = c - dvec3(30, 2, -1);
    if (persp)
      Perspective(f, eye, c, 30, 26, 100, 32, 32);
    else
      Parallel(f, eye, c, 12, 12, 32, 32, 26, 100);
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    Expect e;
    e.SignedDistance = SphereTruth(c, R);
    e.Bound = delta + 1e-4;
    const Summary s = CheckImage(rc, img, e);
    const double lo[3] = { 0, 0, 0 }, hi[3] = { 31, 31, 31 };
    int inside = 0, nearSurface = 0;
    for (int j = 0; j < 32; ++j)
      for (int i = 0; i < 32; ++i)
      {
        const std::size_t p = std::size_t(j) * 32 + i;
        const PixelRay r = RayOfPixel(f, i, j, lo, hi);
        const double rn = glm::length(r.Origin - c);
        nearSurface += rn < R + delta;
        if (rn < R - delta)
        {
          // The near plane is inside the sphere: the cut face at the near plane, depth 0.
          ++inside;
          ASSERT_EQ(img.Label[p], 1);
          EXPECT_LE(glm::length(dvec3(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]) - r.Origin), 1e-9);
          EXPECT_LE(img.Depth[p], 1e-6f);
        }
      }
    EXPECT_GT(inside, 100);
    // Where the near plane is within the interpolation error of the surface, either may happen.
    EXPECT_GE(s.CutFaces, inside);
    EXPECT_LE(s.CutFaces, nearSurface);
  }
}

TEST(Camera, NearPlaneWithinOneSampleBeforeTheVolume)
{
  // A small object in the first macro-cell of a 20^3 volume (3 cells per axis): rays that miss
  // it skip the empty cells, and those along the axes end in the last (or, going -x, the
  // first) cell, which reaches to infinity. With the near plane less than one sample before
  // the volume (first lattice index k0 = 1) and after it (k0 = 0, 3) every render must end,
  // with the samples bounded and the image equal to the one without skipping.
  const dvec3 c(4.2, 4.1, 4.3);
  Data d = SphereField(20, 20, 20, dmat4(1.0), c, 2.5);
  for (const dvec3 dir : { dvec3(1, 0, 0), dvec3(-1, 0, 0), dvec3(0, 0, 1), dvec3(0, 1, 0) })
  {
    for (double gap : { 0.3, 0.5, 0.0, 1.3 })
    {
      SCOPED_TRACE("dir " + std::to_string(dir.x) + " " + std::to_string(dir.y) + " " + std::to_string(dir.z) +
        ", near plane " + std::to_string(gap) + " before the volume");
      // The volume spans [0, 19] on each axis; the eye is `gap` before its entry face.
      const dvec3 centre(9.5, 9.5, 9.5);
      const dvec3 entry = centre - 9.5 * dir;
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(1, 100, 1e9) };
      f.Settings.SampleDistance = 0.5;
      Parallel(f, entry - gap * dir, entry + 30.0 * dir, 9.6, 9.6, 20, 20, 0.0, 40.0);
      RayCaster rc;
      const Image skipped = PrepareAndCast(rc, f);
      CheckImage(rc, skipped);
      EXPECT_GT(skipped.Stats.SkippedCells, 0u);
      f.Settings.EmptySpaceSkipping = false;
      const Image full = PrepareAndCast(rc, f);
      CheckImage(rc, full);
      ExpectBitIdentical(skipped, full, "skipping changes nothing");
    }
  }
}

TEST(Skipping, LongLeapsAndSamplesOnCellFacesChangeNothing)
{
  // Eight one-voxel objects scattered in a 97^3 volume (24 macro-cells per axis): rays leap
  // over blocks of up to ~20 cells at once. Rays along the axes with the origin on the grid and
  // dt = 0.5 put lattice samples exactly on macro-cell faces (a face sample belongs to the
  // next cell; the leap may pass it only because the block's margins cover its neighbourhood);
  // oblique and perspective rays too. Every image equals the one without skipping, bit for
  // bit, and the leaps are few (an overstated distance or none at all fails here).
  Data d(97, 97, 97);
  const int dots[8][3] = { { 8, 8, 8 }, { 88, 12, 40 }, { 48, 48, 48 }, { 20, 80, 70 }, { 72, 72, 9 },
    { 4, 60, 92 }, { 64, 24, 80 }, { 92, 92, 92 } };
  d.FillIndex([&](int i, int j, int k) {
    for (const auto& q : dots)
      if (i == q[0] && j == q[1] && k == q[2])
        return 200.0;
    return 0.0;
  },
    [&](int i, int j, int k) -> std::int64_t {
      for (int n = 0; n < 8; ++n)
        if (std::abs(i - dots[n][0]) <= 1 && std::abs(j - dots[n][1]) <= 1 && std::abs(k - dots[n][2]) <= 1)
          return 1 + n % 3;
      return 0;
    });
  for (int view = 0; view < 5; ++view)
  {
    SCOPED_TRACE("view " + std::to_string(view));
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9), Threshold(2, 100, 1e9), Threshold(3, 50, 1e9) };
    f.Settings.SampleDistance = 0.5;
    const dvec3 centre(48, 48, 48);
    if (view < 3)
    {
      dvec3 dir(0.0);
      dir[view] = view == 1 ? -1.0 : 1.0;
      // 97 x 97 pixels of 1 voxel: each ray runs along a grid line of voxels.
      Parallel(f, centre - 60.0 * dir, centre, 48.5, 48.5, 97, 97, 0.0, 120.0);
    }
    else if (view == 3)
    {
      Parallel(f, centre + dvec3(-70, -50, -40), centre, 60, 60, 120, 120);
    }
    else
    {
      Perspective(f, centre + dvec3(60, -80, 70), centre, 40, 1.0, 400.0, 120, 120);
    }
    RayCaster rc;
    const Image skipped = PrepareAndCast(rc, f);
    CheckImage(rc, skipped);
    f.Settings.EmptySpaceSkipping = false;
    const Image full = PrepareAndCast(rc, f);
    CheckImage(rc, full);
    ExpectBitIdentical(skipped, full, "skipping changes nothing");
    EXPECT_GT(full.Stats.Hits, 0u);
    // Without the distance field a ray would stop in each of the ~24+ cells it crosses.
    EXPECT_LT(double(skipped.Stats.SkippedCells) / double(skipped.Stats.Rays), 8.0);
    EXPECT_LT(skipped.Stats.Samples * 10, full.Stats.Samples);
    // The oracle (rays start at the macro-cell of their known first hit): the same image with
    // less work.
    f.Settings.EmptySpaceSkipping = true;
    f.OraclePosition = full.Position.data();
    f.OracleDepth = full.Depth.data();
    const Image oracle = PrepareAndCast(rc, f);
    ExpectBitIdentical(oracle, full, "the oracle changes nothing");
    EXPECT_LT(oracle.Stats.SkippedCells, skipped.Stats.SkippedCells);
    EXPECT_LE(oracle.Stats.Samples + oracle.Stats.EmptySamples, skipped.Stats.Samples + skipped.Stats.EmptySamples);
  }
}

TEST(Skipping, SamplesOnTheFaceOfAnActiveCellWithNothingClassifiable)
{
  // Gray 200 everywhere, in the object's range; the object's label fills the half-space
  // beyond a plane x_a = b. The macro-cells just before the plane hold the label in their
  // margin (active) but no interpolation cell of theirs has it at a corner (no classifiable
  // bit), so rays leap them. A lattice sample exactly on such a cell's far face lies in the
  // next cell, where its corners reach the label: the surface is there, and it must not be
  // leapt (the review found holes there before). Rays along the six axis directions, on the
  // grid lines, at sample distances that put samples on the faces, with the plane at every
  // offset within a macro-cell.
  for (int a = 0; a < 3; ++a)
  {
    for (int sign : { 1, -1 })
    {
      for (int b = 1; b <= 9; ++b)
      {
        for (double dt : { 0.25, 0.5, 1.0 })
        {
          SCOPED_TRACE("axis " + std::to_string(a) + (sign > 0 ? " +" : " -") + ", plane " + std::to_string(b) +
            ", dt " + std::to_string(dt));
          Data d(18, 18, 18);
          // Seen along +a the object starts at b; along -a it starts at 17 - b.
          d.FillIndex([](int, int, int) { return 200.0; },
            [&](int i, int j, int k) -> std::int64_t {
              const int x[3] = { i, j, k };
              return (sign > 0 ? x[a] >= b : x[a] <= 17 - b) ? 1 : 0;
            });
          Frame f = d.MakeFrame();
          f.Objects = { Threshold(1, 100, 1000) };
          f.Settings.SampleDistance = dt;
          const dvec3 centre(8.5, 8.5, 8.5);
          dvec3 dir(0.0);
          dir[a] = sign;
          // 16 x 16 pixels of 1 voxel, centred on the inner voxel rows: each ray runs along one.
          Parallel(f, centre - 30.0 * dir, centre, 8, 8, 16, 16, 0.0, 60.0);
          RayCaster rc;
          const Image skipped = PrepareAndCast(rc, f);
          f.Settings.EmptySpaceSkipping = false;
          const Image full = PrepareAndCast(rc, f);
          EXPECT_EQ(full.Stats.Hits, 16u * 16u);
          ExpectBitIdentical(skipped, full, "skipping changes nothing");
        }
      }
    }
  }
}

TEST(Skipping, ImageFootprintCullsBackgroundRaysAndChangesNothing)
{
  // A sphere off-centre in a sheared, anisotropic grid: the rays that no active macro-cell
  // projects onto are not cast, and every ray starts where its tile's nearest active box can
  // begin. Outside, inside the volume, inside the sphere, an off-axis frustum, a clipping plane
  // through the sphere, a near plane cutting it: the image equals the full march's, bit for
  // bit, and no ray meets an active cell before its start (checked along every ray).
  dmat4 i2w = glm::translate(dmat4(1.0), dvec3(-3, 2, 5)) *
    glm::rotate(dmat4(1.0), 0.4, glm::normalize(dvec3(1, 2, 0.5))) * glm::scale(dmat4(1.0), dvec3(0.8, 1.0, 1.3));
  i2w[1][0] = 0.15; // a shear: the index axes are not orthogonal in the world
  const dvec3 c = dvec3(i2w * glm::dvec4(40, 22, 30, 1));
  Data d = SphereField(64, 56, 48, i2w, c, 9.0);
  const dvec3 centre = dvec3(i2w * glm::dvec4(31.5, 27.5, 23.5, 1));
  for (int view = 0; view < 8; ++view)
  {
    SCOPED_TRACE("view " + std::to_string(view));
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    f.Settings.SampleDistance = 0.5;
    const dvec3 away = glm::normalize(dvec3(0.3, -1, 0.4));
    switch (view)
    {
      case 0:
        Parallel(f, centre + 120.0 * away, centre, 45, 40, 90, 80);
        break;
      case 1:
        Perspective(f, centre + 150.0 * away, centre, 30, 1.0, 400, 96, 80);
        break;
      case 2: // the eye inside the volume, outside the sphere (boxes around the eye)
        Perspective(f, c + 3.0 * (centre - c), c, 80, 0.5, 200, 80, 64);
        break;
      case 7: // the eye just outside the sphere: boxes straddle the near plane and the eye
        Perspective(f, c + 11.0 * away, c, 110, 0.5, 200, 80, 64);
        break;
      case 3: // the eye inside the sphere
        Perspective(f, c + 2.0 * away, c - away, 90, 0.5, 200, 64, 64);
        break;
      case 4: // an off-axis frustum
      {
        Perspective(f, centre + 150.0 * away, centre, 30, 1.0, 400, 96, 80);
        const dmat4 view4 = glm::lookAt(centre + 150.0 * away, centre, UpFor(-away));
        f.Camera.WorldToNdc = glm::frustum(-0.1, 0.5, -0.35, 0.2, 1.0, 400.0) * view4;
        f.Camera.NdcToWorld = glm::inverse(f.Camera.WorldToNdc);
        break;
      }
      case 5: // a clipping plane through the sphere: rays start inside the object
        Parallel(f, centre + 120.0 * away, centre, 45, 40, 90, 80);
        f.ClippingPlanes.push_back(ClipPlane{ -away, glm::dot(away, c) + 1.5 });
        break;
      case 6: // the near plane cuts the sphere
        Perspective(f, c + 30.0 * away, c, 90, 27.0, 200, 80, 80);
        break;
    }
    RayCaster rc;
    const Image culled = PrepareAndCast(rc, f);
    CheckImage(rc, culled);
    // The bound itself: along every pixel's ray, no point before it (points 0.1 apart) lies in
    // an active macro-cell, and none at all where the tile is culled.
    double slack = kInf;
    int cellHi[3];
    for (int a = 0; a < 3; ++a)
      cellHi[a] = std::max(d.Dims[a] - 2, 0);
    for (int j = 0; j < f.Height; ++j)
    {
      for (int i = 0; i < f.Width; ++i)
      {
        const PixelRay r = RayOfPixel(f, i, j, rc.DomainLo, rc.DomainHi);
        const double depth = rc.FootprintDepth(i, j);
        const double bound = rc.FootprintStartOf(depth, r.Dir);
        for (double t = r.T0; t <= r.T1; t += 0.1)
        {
          int cell[3];
          const avol::Cell c = avol::LocateCellInside(r.IndexOrigin + t * r.IndexDir, cellHi);
          for (int a = 0; a < 3; ++a)
            cell[a] = c.Base[a] / avol::MacroCells::Size;
          if (rc.Cells.Leap(rc.Cells.Index(cell)) == 0)
          {
            ASSERT_GE(t, bound) << "pixel " << i << ", " << j;
            slack = std::min(slack, t - bound);
            break;
          }
        }
      }
    }
    // Not far either (world units: a box's nearest corner is a few voxels before the entry of
    // most rays).
    EXPECT_LT(slack, 8.0);
    f.Settings.EmptySpaceSkipping = false;
    const Image full = PrepareAndCast(rc, f);
    ExpectBitIdentical(culled, full, "the footprint changes nothing");
    EXPECT_GT(full.Stats.Hits, 50u);
    EXPECT_EQ(full.Stats.CulledRays, 0u);
    if (view != 3 && view != 7)
    {
      // The sphere covers a small part of each image (the eye inside it or at it sees it all).
      EXPECT_GT(culled.Stats.CulledRays * 4, culled.Stats.Rays);
    }
  }
}

TEST(Skipping, TwoDimensionalImagesWithCubicValues)
{
  // A 2D image (one sample along z) seen obliquely, cubic B-spline gray values, coarse
  // samples: the samples a march re-creates after a leap must be located as the march
  // locates its own (on the single-sample axis the fraction is the clamped coordinate, not 0),
  // or the B-spline value of the re-created sample differs by a rounding (the review found
  // the located surface moved by 4e-8 voxel in one pixel).
  int scenes = 0;
  for (double dt : { 2.0, 1.7 })
  {
    for (int scene = 0; scene < 20; ++scene)
    {
      SCOPED_TRACE("dt " + std::to_string(dt) + ", scene " + std::to_string(scene));
      std::mt19937 rng(scene);
      std::uniform_real_distribution<double> u(0, 1);
      Data d(48, 48, 1);
      const dvec3 c0(24 + 3 * u(rng), 24 + 3 * u(rng), 0);
      const double R = 4 + 8 * u(rng);
      d.FillIndex(
        [&](int i, int j, int k) {
          return glm::length(dvec3(i, j, k) - c0) < R ? 200.0 : 20.0 + (i * 7 + j * 13) % 5;
        },
        [&](int i, int j, int k) -> std::int64_t { return glm::length(dvec3(i, j, k) - c0) < R + 1 ? 1 : 0; });
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(1, 100, 1e9) };
      f.Settings.Kernel = Reconstruction::CubicBSpline;
      f.Settings.Locator = scene % 2 ? SurfaceLocator::Linear : SurfaceLocator::Illinois;
      f.Settings.SampleDistance = dt;
      const dvec3 dir =
        glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, dt == 2.0 ? 0.03 + 0.1 * u(rng) : 0.2 + 0.5 * u(rng)));
      const dvec3 centre(23.5, 23.5, 0);
      Parallel(f, centre - 60.0 * dir, centre, 30, 30, 96, 96, 0.0, 120.0);
      RayCaster rc;
      const Image skipped = PrepareAndCast(rc, f);
      f.Settings.EmptySpaceSkipping = false;
      const Image full = PrepareAndCast(rc, f);
      ExpectBitIdentical(skipped, full, "skipping changes nothing");
      scenes += full.Stats.Hits > 0;
    }
  }
  EXPECT_EQ(scenes, 40);
}

TEST(Skipping, ThinHelixIsNeverMissed)
{
  // A one-voxel-thin 26-connected helix (the paper's fig. 16) in a 64^3 volume, by threshold and
  // as a manual object, trilinear and B-spline, seen from several sides: skipping (leaps,
  // uniform cells, cell bits) gives the image of the full march, bit for bit, so it never
  // misses a voxel of it.
  Data d(64, 64, 64);
  std::set<std::array<int, 3>> path;
  for (double s = 0; s < 1; s += 1e-5)
  {
    const double a = 6.2832 * 3.0 * s;
    path.insert({ int(std::lround(32 + 18 * std::cos(a))), int(std::lround(32 + 18 * std::sin(a))),
      int(std::lround(8 + 48 * s)) });
  }
  d.FillIndex([&](int i, int j, int k) { return path.count({ i, j, k }) ? 200.0 : 0.0; },
    [&](int i, int j, int k) -> std::int64_t { return path.count({ i, j, k }) ? 1 : 0; });
  int views = 0;
  for (int manual = 0; manual < 2; ++manual)
  {
    for (Reconstruction k : { Reconstruction::Trilinear, Reconstruction::CubicBSpline })
    {
      for (const dvec3 dir : { dvec3(1, 0.2, 0.1), dvec3(0, 0, -1), dvec3(-0.3, 1, 0.5) })
      {
        SCOPED_TRACE("manual " + std::to_string(manual) + ", view " + std::to_string(views));
        Frame f = d.MakeFrame();
        f.Objects = { manual ? Manual(1) : Threshold(1, 60, 1e9) };
        f.Settings.Kernel = k;
        f.Settings.SampleDistance = 0.5;
        const dvec3 centre(32, 32, 32);
        Parallel(f, centre - 80.0 * glm::normalize(dir), centre, 34, 34, 96, 96);
        RayCaster rc;
        const Image skipped = PrepareAndCast(rc, f);
        CheckImage(rc, skipped);
        f.Settings.EmptySpaceSkipping = false;
        const Image full = PrepareAndCast(rc, f);
        ExpectBitIdentical(skipped, full, "skipping changes nothing");
        EXPECT_GT(full.Stats.Hits, 200u); // (the 4^3 indicator at 0.5 thins a one-voxel line)
        EXPECT_GT(skipped.Stats.SkippedCells, 0u);
        ++views;
      }
    }
  }
}

/// The randomized skipping scenes' blobs: gray values a sum of Gaussians (up to 1000), labels
/// 1..5 (the first blob within 1.3 radii of the voxel; 0 elsewhere). `u()` draws from [0, 1),
/// `pick(n)` from 0..n-1.
struct RandomBlobs
{
  struct Blob
  {
    dvec3 C;
    double R, Amp;
    int Label;
  };
  std::vector<Blob> List;
  template <class U, class Pick>
  RandomBlobs(const int n[3], U& u, Pick& pick)
  {
    for (int b = 0, nb = 3 + pick(6); b < nb; ++b)
      List.push_back(Blob{ dvec3(u() * n[0], u() * n[1], u() * n[2]), 1.5 + 6 * u(), 200 + 800 * u(), 1 + pick(5) });
  }
  double Gray(int i, int j, int k) const
  {
    double g = 0;
    for (const Blob& b : List)
      { const dvec3 q = dvec3(i, j, k) - b.C; g += b.Amp * std::exp(-glm::dot(q, q) / (b.R * b.R)); }
    return std::min(g, 1000.0);
  }
  int Label(int i, int j, int k) const
  {
    for (const Blob& b : List)
      if (glm::length(dvec3(i, j, k) - b.C) < 1.3 * b.R)
        return b.Label;
    return 0;
  }
};

/// A random object of those scenes' tables: a threshold range that touches, overlaps or leaves
/// a gap to the previous object's (`lower` moves on), open above in one of 5, or a manual
/// object (15 %); visible in 4 of 5.
template <class U, class Pick>
ObjectDesc RandomObject(std::int64_t label, double& lower, U& u, Pick& pick)
{
  const double width = 50 + 400 * u();
  ObjectDesc o = u() < 0.15 ? Manual(label) : Threshold(label, lower, u() < 0.2 ? 1e9 : lower + width);
  const int relation = pick(3);
  lower = relation == 0 ? lower + width : (relation == 1 ? lower + 0.5 * width : lower + width + 60);
  lower = std::fmod(lower, 700.0);
  o.Visible = u() < 0.8;
  return o;
}

TEST(Randomized, SkippingNeverChangesAnImage)
{
  // Scenes with several labelled blobs whose gray values overlap, touch and leave gaps between
  // the objects' ranges, hidden, transparent and manual objects, a threshold object on label 0
  // (like the head's skin), random cameras and settings: the image with empty-space skipping
  // (leaps over inactive macro-cells, uniform-label cells, cells where nothing can classify)
  // equals the image without it, bit for bit, and the reference kernel's. Transparency makes
  // rays cross many boundaries, where the previous sample's class (rule 2) and values (rule 1)
  // matter.
  const int iterations = StressIterations(60);
  std::mt19937_64 rng(4711);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto pick = [&](int n) { return int(u(rng) * n) % n; };
  auto uni = [&] { return u(rng); };
  std::uint64_t leaps = 0, empty = 0, hits = 0;
  for (int iter = 0; iter < iterations; ++iter)
  {
    const int n[3] = { 20 + pick(28), 20 + pick(28), 20 + pick(28) };
    const ScalarType types[] = { ScalarType::Float32, ScalarType::UInt16, ScalarType::Int16 };
    Data d(n[0], n[1], n[2], types[pick(3)]);
    const RandomBlobs blobs(n, uni, pick);
    d.FillIndex([&](int i, int j, int k) { return blobs.Gray(i, j, k); },
      [&](int i, int j, int k) -> std::int64_t { return blobs.Label(i, j, k); });
    Frame f = d.MakeFrame();
    double lower = 50 + 300 * u(rng);
    for (int label = 0; label <= 5; ++label)
    {
      if (label == 0 && u(rng) < 0.5)
        continue; // label 0 is unclassified in half the scenes
      ObjectDesc o = RandomObject(label, lower, uni, pick);
      o.Opacity = u(rng) < 0.5 ? 1.f : float(0.3 + 0.5 * u(rng));
      f.Objects.push_back(o);
    }
    f.Settings.SampleDistance = 0.3 + 0.8 * u(rng);
    f.Settings.Locator = pick(2) ? SurfaceLocator::Bisection : SurfaceLocator::Linear;
    f.Settings.Kernel = pick(4) ? Reconstruction::Trilinear : Reconstruction::CubicBSpline;
    if (pick(3) == 0)
    {
      // The B-spline indicator, also below 0.42 where manual objects' candidates come from
      // the whole 4x4x4 (WideIndicator): more cells can classify.
      f.Settings.Attributes = AttributeKernel::CubicBSpline;
      f.Settings.AttributeThreshold = pick(2) ? 0.5 : 0.05 + 0.35 * u(rng);
    }
    const dvec3 centre(0.5 * (n[0] - 1), 0.5 * (n[1] - 1), 0.5 * (n[2] - 1));
    dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    if (pick(4) == 0)
    {
      dir = dvec3(0.0);
      dir[pick(3)] = pick(2) ? 1.0 : -1.0; // along an axis: samples on cell faces
    }
    const double radius = 0.5 * glm::length(dvec3(n[0], n[1], n[2]));
    if (pick(2))
      Parallel(f, centre - 2.0 * radius * dir, centre, 0.7 * radius, 0.7 * radius, 64, 64);
    else
      Perspective(f, centre - (pick(3) ? 2.0 * radius : 0.2 * radius) * dir, centre, 40, 0.5, 6 * radius, 64, 64);
    SCOPED_TRACE("scene " + std::to_string(iter));
    RayCaster rc;
    const Image skipped = PrepareAndCast(rc, f);
    if (f.Objects[0].Label != 0)
      CheckImage(rc, skipped); // (it takes label 0 in the output for "no hit")
    // The reference kernel (every feature decided at run time, each empty sample taken in
    // turn, the cell bits one interpolation cell at a time): the same image and the same
    // work, sample for sample (the specialized kernels take runs of empty samples at once).
    f.Settings.ReferenceKernel = true;
    RayCaster ref;
    const Image reference = PrepareAndCast(ref, f);
    f.Settings.ReferenceKernel = false;
    EXPECT_NE(std::string(rc.GetKernelName()), std::string(ref.GetKernelName()));
    ExpectBitIdentical(skipped, reference, "the reference kernel");
    EXPECT_EQ(skipped.Stats.Samples, reference.Stats.Samples);
    EXPECT_EQ(skipped.Stats.EmptySamples, reference.Stats.EmptySamples);
    EXPECT_EQ(skipped.Stats.SkippedCells, reference.Stats.SkippedCells);
    EXPECT_EQ(skipped.Stats.Hits, reference.Stats.Hits);
    EXPECT_EQ(skipped.Stats.RefinementSteps, reference.Stats.RefinementSteps);
    f.Settings.EmptySpaceSkipping = false;
    const Image full = PrepareAndCast(rc, f);
    ExpectBitIdentical(skipped, full, "skipping changes nothing");
    leaps += skipped.Stats.SkippedCells;
    empty += skipped.Stats.EmptySamples;
    hits += full.Stats.Hits;
  }
  std::printf("%llu leaps, %llu empty samples, %llu hits\n", (unsigned long long)leaps,
    (unsigned long long)empty, (unsigned long long)hits);
  EXPECT_GT(leaps, 1000u);
  EXPECT_GT(empty, 10000u);
  EXPECT_GT(hits, 20000u);
}

TEST(Randomized, FastCellBitsEqualTheReference)
{
  // The fast kernels compute a macro-cell's classifiable bits from its 5^3 corner voxels, each
  // read once (separable corner ranges, no label read in a cell of one label); the reference
  // kernel computes each interpolation cell from its own 8 corners. Over random scenes (blobs
  // of several labels whose ranges touch, overlap and leave gaps, manual objects with the
  // wide B-spline indicator, NaN and infinite gray values, axes of one or two samples, grid
  // sizes that cut the last macro-cells, labels from 100 up, gray values interleaved with a
  // second component, a second classification volume), every macro-cell both kernels
  // computed has the same bits.
  const int iterations = StressIterations(40);
  std::mt19937_64 rng(2718);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto pick = [&](int n) { return int(u(rng) * n) % n; };
  auto uni = [&] { return u(rng); };
  std::uint64_t compared = 0, cleared = 0, kept = 0;
  for (int iter = 0; iter < iterations; ++iter)
  {
    int n[3] = { 5 + pick(36), 5 + pick(36), 5 + pick(36) };
    if (pick(4) == 0)
      n[pick(3)] = 1 + pick(2);
    const bool floats = pick(2);
    Data d(n[0], n[1], n[2], floats ? ScalarType::Float32 : ScalarType::Int16);
    const RandomBlobs blobs(n, uni, pick);
    const double nanShare = floats && pick(2) ? 0.03 : 0.0;
    d.FillIndex(
      [&](int i, int j, int k) {
        const double r = u(rng);
        if (r < nanShare)
          return r < 0.5 * nanShare ? std::nan("") : (r < 0.75 * nanShare ? 1e300 : -1e300); // (stored as +-Inf)
        return blobs.Gray(i, j, k);
      },
      // (the label lookup starts at the least label, 100)
      [&](int i, int j, int k) -> std::int64_t { return 100 + blobs.Label(i, j, k); });
    Frame f = d.MakeFrame();
    // Float gray values as the first of two components: increments other than the labels'.
    std::vector<float> interleaved;
    if (floats && pick(2))
    {
      interleaved.assign(2 * d.Count(), 5e3f);
      const float* g = reinterpret_cast<const float*>(d.Gray.data());
      for (std::size_t v = 0; v < d.Count(); ++v)
        interleaved[2 * v] = g[v];
      f.Gray[0].Data = interleaved.data();
      for (int a = 0; a < 3; ++a)
        f.Gray[0].Inc[a] *= 2;
    }
    // A second volume: the first's values turned upside down, for some of the objects.
    std::vector<float> second;
    if (floats && pick(3) == 0) // (the volumes of a frame have one scalar type)
    {
      second.resize(d.Count());
      for (int k = 0; k < n[2]; ++k)
        for (int j = 0; j < n[1]; ++j)
          for (int i = 0; i < n[0]; ++i)
            second[d.Index(i, j, k)] = float(1000.0 - blobs.Gray(i, j, k));
      f.NumberOfVolumes = 2;
      f.Gray[1] = f.Gray[0];
      f.Gray[1].Type = ScalarType::Float32;
      f.Gray[1].Data = second.data();
      f.Gray[1].Inc[0] = 1;
      f.Gray[1].Inc[1] = n[0];
      f.Gray[1].Inc[2] = index_t(n[0]) * n[1];
      f.Gray[1].Range[0] = *std::min_element(second.begin(), second.end());
      f.Gray[1].Range[1] = *std::max_element(second.begin(), second.end());
    }
    double lower = 50 + 300 * u(rng);
    for (int label = 100; label <= 105; ++label)
    {
      if (label == 100 && u(rng) < 0.5)
        continue;
      ObjectDesc o = RandomObject(label, lower, uni, pick);
      o.Volume = f.NumberOfVolumes > 1 ? pick(2) : 0;
      f.Objects.push_back(o);
    }
    f.Settings.SampleDistance = 0.3 + 0.6 * u(rng);
    if (pick(3) == 0)
    {
      f.Settings.Attributes = AttributeKernel::CubicBSpline;
      f.Settings.AttributeThreshold = pick(2) ? 0.5 : 0.05 + 0.35 * u(rng); // below 0.42: wide
    }
    const dvec3 centre(0.5 * (n[0] - 1), 0.5 * (n[1] - 1), 0.5 * (n[2] - 1));
    const dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    const double radius = 0.5 * glm::length(dvec3(n[0], n[1], n[2]));
    Parallel(f, centre - 2.0 * radius * dir, centre, 0.7 * radius, 0.7 * radius, 48, 48);
    SCOPED_TRACE("scene " + std::to_string(iter));
    RayCaster fast, reference;
    PrepareAndCast(fast, f);
    f.Settings.ReferenceKernel = true;
    PrepareAndCast(reference, f);
    EXPECT_NE(fast.GetKernelName(), reference.GetKernelName());
    const int* cd = fast.Cells.CellDims();
    const std::size_t cells = std::size_t(cd[0]) * cd[1] * cd[2];
    for (std::size_t c = 0; c < cells; ++c)
    {
      std::uint64_t a = 0, b = 0;
      if (fast.Cells.KnownCellBits(c, a) && reference.Cells.KnownCellBits(c, b))
      {
        EXPECT_EQ(a, b) << "macro-cell " << c;
        ++compared;
        const int set = __builtin_popcountll(b);
        kept += std::uint64_t(set);
        cleared += std::uint64_t(64 - set);
      }
    }
  }
  std::printf("%llu macro-cells compared: %llu bits set, %llu clear\n", (unsigned long long)compared,
    (unsigned long long)kept, (unsigned long long)cleared);
  EXPECT_GT(compared, 2000u);
  EXPECT_GT(cleared, 20000u);
  EXPECT_GT(kept, 20000u);
}

/// Prepare's divisions: tasks run on threads of their own, in reverse order, cut into
/// `workers` pieces.
Parallelism ReversedThreads(int workers)
{
  Parallelism p;
  p.Workers = workers;
  p.Run = [](int count, const std::function<void(int)>& task) {
    std::vector<std::thread> threads;
    for (int i = count - 1; i >= 0; --i)
      threads.emplace_back([&task, i] { task(i); });
    for (std::thread& t : threads)
      t.join();
  };
  return p;
}

/// What Prepare builds, compared between two casters: the macro-cells (their labels' signatures
/// and gray ranges, leaps, uniform labels, active boxes and their order, the classifiable bits
/// both computed), every pixel's footprint bound, the objects' own gray ranges; and the images
/// they render.
void ExpectSamePreparation(const RayCaster& a, const RayCaster& b, const Image& ia, const Image& ib)
{
  ExpectBitIdentical(ia, ib, "the same image");
  const int* cd = a.Cells.CellDims();
  ASSERT_TRUE(std::equal(cd, cd + 3, b.Cells.CellDims()));
  int leaps = 0, uniform = 0, bits = 0, summaries = 0;
  for (std::size_t c = 0; c < a.Cells.NumberOfCells(); ++c)
  {
    leaps += a.Cells.Leap(c) != b.Cells.Leap(c);
    uniform += a.Cells.UniformLabel(c) != b.Cells.UniformLabel(c);
    summaries += a.Cells.LabelSignature(c) != b.Cells.LabelSignature(c);
    for (int v = 0; v < a.GetFrame().NumberOfVolumes; ++v)
    {
      float lo[2], hi[2];
      a.Cells.GrayRange(c, v, lo[0], hi[0]);
      b.Cells.GrayRange(c, v, lo[1], hi[1]);
      summaries += std::memcmp(&lo[0], &lo[1], sizeof(float)) != 0 || std::memcmp(&hi[0], &hi[1], sizeof(float)) != 0;
    }
    std::uint64_t x = 0, y = 0;
    if (a.Cells.KnownCellBits(c, x) && b.Cells.KnownCellBits(c, y))
      bits += x != y;
  }
  EXPECT_EQ(summaries, 0);
  EXPECT_EQ(leaps, 0);
  EXPECT_EQ(uniform, 0);
  EXPECT_EQ(bits, 0);
  const std::vector<MacroCells::Box>& ba = a.Cells.ActiveBoxes();
  const std::vector<MacroCells::Box>& bb = b.Cells.ActiveBoxes();
  EXPECT_TRUE(ba.size() == bb.size() && std::memcmp(ba.data(), bb.data(), ba.size() * sizeof(MacroCells::Box)) == 0)
    << "active boxes differ";
  int footprint = 0;
  const Frame& f = a.GetFrame();
  for (int j = 0; j < f.Height; ++j)
    for (int i = 0; i < f.Width; ++i)
    {
      const double x = a.FootprintDepth(i, j), y = b.FootprintDepth(i, j);
      footprint += std::memcmp(&x, &y, sizeof x) != 0;
    }
  EXPECT_EQ(footprint, 0);
  // The objects' gray ranges where their labels are (NaN for none), bit for bit.
  EXPECT_TRUE(a.OwnRanges.size() == b.OwnRanges.size() &&
    std::memcmp(a.OwnRanges.data(), b.OwnRanges.data(), a.OwnRanges.size() * sizeof(a.OwnRanges[0])) == 0)
    << "the objects' own gray ranges differ";
}

/// The objects' own gray ranges (RayCaster::OwnRanges) against their definition (the caster's
/// ObjectGrayRanges), computed directly: per aligned block of 4^3 voxels the least and the
/// greatest finite value of each object's voxels in its classification volume, and of those
/// the k-th lowest minimum and highest maximum, k = min(8 + m / 1000, m / 8) of m blocks; NaN
/// for an object with none, and for manual and colour objects.
void ExpectOwnRangesOfTheirDefinition(const RayCaster& rc, const Frame& f, const Data& d)
{
  ASSERT_EQ(d.LabelKind, LabelType::UInt8);
  const std::size_t objects = f.Objects.size() + 1;
  std::vector<int> objectOf(256, 0); // label -> object index (the table's last of that label)
  for (std::size_t o = 0; o < f.Objects.size(); ++o)
    if (f.Objects[o].Label >= 0 && f.Objects[o].Label < 256)
      objectOf[std::size_t(f.Objects[o].Label)] = int(o + 1);
  std::vector<std::vector<float>> lows(objects), highs(objects);
  const int* n = d.Dims;
  for (int v = 0; v < f.NumberOfVolumes; ++v)
  {
    const VolumeView& g = f.Gray[v];
    auto gray = [&g](std::size_t i) {
      return g.Type == ScalarType::UInt8 ? float(static_cast<const std::uint8_t*>(g.Data)[i])
                                         : static_cast<const float*>(g.Data)[i];
    };
    for (int bz = 0; bz < n[2]; bz += 4)
      for (int by = 0; by < n[1]; by += 4)
        for (int bx = 0; bx < n[0]; bx += 4)
        {
          std::vector<std::array<float, 2>> extremes(objects, { std::numeric_limits<float>::infinity(),
                                                                -std::numeric_limits<float>::infinity() });
          for (int z = bz; z < std::min(bz + 4, n[2]); ++z)
            for (int y = by; y < std::min(by + 4, n[1]); ++y)
              for (int x = bx; x < std::min(bx + 4, n[0]); ++x)
              {
                const std::size_t i = d.Index(x, y, z);
                const int o = objectOf[d.Labels[i]];
                const ObjectDesc* desc = o ? &f.Objects[std::size_t(o - 1)] : nullptr;
                const float value = gray(i);
                if (desc && !desc->Manual && !desc->ColorClass && desc->Volume == v && std::isfinite(value))
                {
                  extremes[std::size_t(o)][0] = std::min(extremes[std::size_t(o)][0], value);
                  extremes[std::size_t(o)][1] = std::max(extremes[std::size_t(o)][1], value);
                }
              }
          for (std::size_t o = 1; o < objects; ++o)
            if (extremes[o][0] <= extremes[o][1])
            {
              lows[o].push_back(extremes[o][0]);
              highs[o].push_back(extremes[o][1]);
            }
        }
  }
  ASSERT_EQ(rc.OwnRanges.size(), objects);
  int wrong = 0;
  for (std::size_t o = 1; o < objects; ++o)
  {
    std::array<double, 2> expected = { std::nan(""), std::nan("") };
    const std::size_t m = lows[o].size();
    if (m)
    {
      const std::size_t k = std::min(8 + m / 1000, m / 8);
      std::sort(lows[o].begin(), lows[o].end());
      std::sort(highs[o].begin(), highs[o].end(), std::greater<float>());
      expected = { double(lows[o][k]), double(highs[o][k]) };
    }
    const std::array<double, 2>& got = rc.OwnRanges[o];
    wrong += !(got[0] == expected[0] || (std::isnan(got[0]) && std::isnan(expected[0]))) ||
      !(got[1] == expected[1] || (std::isnan(got[1]) && std::isnan(expected[1])));
  }
  EXPECT_EQ(wrong, 0) << "objects whose own gray range is not its definition's";
}

TEST(Randomized, PreparationIsTheSameForAnyDivision)
{
  // Prepare divides the macro-cells' scan of the data, their activation, the objects' gray
  // ranges and the image footprint among the caller's threads. Random blob scenes (objects on
  // label 0 and manual ones, two classification volumes in some, thin along z in some: fewer
  // slabs of cells than pieces), and one of 150^3 voxels
  // whose 6859 active boxes are projected in pieces: the casters prepared serially and in 2,
  // 3 and 7 pieces (tasks on threads, in reverse order) build the same and render the same
  // image, also after a change of the table; the objects' own gray ranges are their
  // definition's.
  const int iterations = StressIterations(12);
  std::mt19937_64 rng(1618);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto pick = [&](int n) { return int(u(rng) * n) % n; };
  auto uni = [&] { return u(rng); };
  std::size_t boxes = 0;
  for (int iter = 0; iter <= iterations; ++iter)
  {
    const bool large = iter == iterations; // (last: every cell active)
    int n[3] = { 20 + pick(40), 20 + pick(40), 20 + pick(40) };
    if (pick(3) == 0)
      n[2] = 1 + pick(12); // fewer slabs of cells than pieces
    if (large)
      n[0] = n[1] = n[2] = 150;
    Data d(n[0], n[1], n[2], large ? ScalarType::UInt8 : ScalarType::Float32);
    const RandomBlobs blobs(n, uni, pick);
    d.FillIndex([&](int i, int j, int k) { return large ? 40.0 + 200.0 * u(rng) : blobs.Gray(i, j, k); },
      [&](int i, int j, int k) -> std::int64_t { return large ? (i / 7 + j / 5 + k / 3) % 6 : blobs.Label(i, j, k); });
    Frame f = d.MakeFrame();
    std::vector<float> second;
    if (!large && pick(2))
    {
      second.resize(d.Count());
      for (std::size_t v = 0; v < d.Count(); ++v)
        second[v] = 1000.f - reinterpret_cast<const float*>(d.Gray.data())[v];
      f.NumberOfVolumes = 2;
      f.Gray[1] = f.Gray[0];
      f.Gray[1].Data = second.data();
      f.Gray[1].Range[0] = *std::min_element(second.begin(), second.end());
      f.Gray[1].Range[1] = *std::max_element(second.begin(), second.end());
    }
    double lower = 50 + 300 * u(rng);
    for (int label = 0; label <= 5; ++label)
    {
      ObjectDesc o = RandomObject(label, lower, uni, pick);
      o.Volume = f.NumberOfVolumes > 1 ? pick(2) : 0;
      if (large)
        o = Threshold(label, 100 + 20 * label, 255);
      f.Objects.push_back(o);
    }
    const dvec3 centre(0.5 * (n[0] - 1), 0.5 * (n[1] - 1), 0.5 * (n[2] - 1));
    const dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    const double radius = 0.5 * glm::length(dvec3(n[0], n[1], n[2]));
    if (pick(2))
      Parallel(f, centre - 2.0 * radius * dir, centre, 0.7 * radius, 0.7 * radius, 64, 64);
    else
      Perspective(f, centre - 2.0 * radius * dir, centre, 40, 0.5, 6 * radius, 64, 64);
    SCOPED_TRACE("scene " + std::to_string(iter));
    RayCaster serial;
    Image reference = PrepareAndCast(serial, f);
    ExpectOwnRangesOfTheirDefinition(serial, f, d);
    boxes = std::max(boxes, serial.Cells.ActiveBoxes().size());
    for (int workers : { 2, 3, 7 })
    {
      SCOPED_TRACE("pieces " + std::to_string(workers));
      RayCaster divided;
      divided.SetParallelism(ReversedThreads(workers));
      ExpectSamePreparation(serial, divided, reference, PrepareAndCast(divided, f));
      // A change of the table: an object hidden (re-activation), a range moved (the bits).
      Frame g = f;
      g.Objects[std::size_t(pick(int(g.Objects.size())))].Visible ^= true;
      g.Objects[0].Lower += 7;
      RayCaster again;
      const Image changed = PrepareAndCast(again, g);
      ExpectSamePreparation(again, divided, changed, PrepareAndCast(divided, g));
    }
  }
  std::printf("the largest scene: %zu active boxes\n", boxes);
  EXPECT_GT(boxes, 3u * 2048u); // the footprint of 3 and 7 pieces is cut in 3
}

TEST(Randomized, SkippingNeverChangesAnImageOfASmallOrThinGrid)
{
  // Grids of 1 to 20 samples per axis, often with an axis of one sample (a 2D image: its
  // domain is the slab [-0.5, 0.5], whose lower half lies below the first macro-cell's voxels)
  // or two; rotated, anisotropic and sheared voxels; cameras edge-on, face-on and oblique,
  // zoomed far in, images of 1 to 3 pixels, clipping planes. The image with skipping (the
  // footprint's culling and late start included) equals the image without it, bit for bit.
  // A footprint whose boxes ignored the slab below 0 failed 40 checks at 150 scenes.
  const int iterations = StressIterations(150);
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto pick = [&](int n) { return int(u(rng) * n) % n; };
  std::uint64_t hits = 0, culled = 0;
  for (int iter = 0; iter < iterations; ++iter)
  {
    int n[3] = { 1 + pick(20), 1 + pick(20), 1 + pick(20) };
    if (pick(2) == 0)
      n[pick(3)] = 1;
    if (pick(4) == 0)
      n[pick(3)] = 2;
    dmat4 i2w = glm::rotate(dmat4(1.0), 6.3 * u(rng), glm::normalize(dvec3(u(rng), u(rng), u(rng)) + 0.01)) *
      glm::scale(dmat4(1.0), dvec3(0.3 + 2 * u(rng), 0.3 + 2 * u(rng), 0.3 + 2 * u(rng)));
    if (pick(3) == 0)
      i2w[1][0] += 0.3 * (u(rng) - 0.5); // sheared
    Data d(n[0], n[1], n[2], ScalarType::Float32, LabelType::UInt8, i2w);
    const dvec3 c0(u(rng) * n[0], u(rng) * n[1], u(rng) * n[2]);
    const double r0 = 1 + 5 * u(rng);
    d.FillIndex([&](int i, int j, int k) { return glm::length(dvec3(i, j, k) - c0) < r0 ? 200.0 : 20.0; },
      [&](int i, int j, int k) -> std::int64_t { return glm::length(dvec3(i, j, k) - c0) < r0 + 1 ? 1 : 0; });
    Frame f = d.MakeFrame();
    f.Objects = { pick(4) ? Threshold(1, 100, 1e9) : Manual(1) };
    f.Settings.SampleDistance = (0.05 + 0.6 * u(rng)) * d.MinSpacing();
    f.Settings.Kernel = pick(4) ? Reconstruction::Trilinear : Reconstruction::CubicBSpline;
    const dvec3 centre = d.World(0.5 * (n[0] - 1), 0.5 * (n[1] - 1), 0.5 * (n[2] - 1));
    double radius = 0;
    for (int a = 0; a < 3; ++a)
      radius = std::max(radius, 0.5 * (n[a] + 1) * d.Spacing(a));
    dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    if (pick(3) == 0)
    {
      dvec3 e(0.0);
      e[pick(3)] = pick(2) ? 1 : -1; // along a grid axis: edge-on or face-on to a slab
      dir = glm::normalize(dvec3(i2w * glm::dvec4(e, 0.0)));
    }
    const int w = pick(5) == 0 ? 1 + pick(3) : 16 + pick(60), h = pick(5) == 0 ? 1 + pick(3) : 16 + pick(60);
    const double zoom = pick(3) == 0 ? 0.02 + 0.2 * u(rng) : 0.5 + u(rng);
    const dvec3 target = centre + radius * dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5);
    if (pick(2))
      Parallel(f, target - 2.0 * radius * dir, target, zoom * radius, zoom * radius * h / w, w, h,
        pick(2) ? 0.0 : 2.0 * radius * u(rng), 4.0 * radius);
    else
      Perspective(f, target - (pick(2) ? 2.5 : 0.4 * u(rng)) * radius * dir, target, zoom * 60,
        pick(2) ? 1e-3 * radius : radius * u(rng), 6 * radius, w, h);
    if (pick(5) == 0)
      AddRandomClipPlane(f, centre, radius, [&] { return u(rng); });
    SCOPED_TRACE("scene " + std::to_string(iter));
    RayCaster rc;
    const Image skipped = PrepareAndCast(rc, f);
    f.Settings.EmptySpaceSkipping = false;
    const Image full = PrepareAndCast(rc, f);
    ExpectBitIdentical(skipped, full, "skipping changes nothing");
    hits += full.Stats.Hits;
    culled += skipped.Stats.CulledRays;
  }
  EXPECT_GT(hits, 20000u);
  EXPECT_GT(culled, 20000u);
}

TEST(Randomized, OracleNeverChangesAnImage)
{
  // The oracle of the performance benchmark (every ray starts a sample before the macro-cell
  // of its first hit in the same view) must not change the image. Hard cases: hits that are a
  // sample itself (unbracketed roots, which the linear and bisection locators keep at the
  // sample, and every hit of the None locator), whose ray parameter comes back through world
  // coordinates, far from the origin too; cut faces where the near plane, a clipping plane or
  // the face of a single-sample axis starts a segment inside an object; hits on the far plane
  // (window depth 1, the background's); rays ended by opaque geometry.
  const int iterations = StressIterations(150);
  std::mt19937_64 rng(1729);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  auto pick = [&](int n) { return int(u(rng) * n) % n; };
  std::uint64_t hits = 0, oracleSamples = 0, fullSamples = 0;
  for (int iter = 0; iter < iterations; ++iter)
  {
    int n[3] = { 8 + pick(33), 8 + pick(33), 8 + pick(33) };
    if (pick(5) == 0)
    {
      // A single-sample axis: its domain is [-0.5, 0.5], wider than its macro-cells, so a ray
      // entering through that face inside an object starts with a cut face the cell's entry
      // comes after.
      n[pick(3)] = 1;
    }
    const ScalarType types[] = { ScalarType::UInt8, ScalarType::Float32, ScalarType::UInt16, ScalarType::Int16 };
    dmat4 i2w = glm::rotate(dmat4(1.0), 6.3 * u(rng), glm::normalize(dvec3(u(rng), u(rng), u(rng)) + 0.01));
    const double far = pick(3) == 0 ? 1e4 : 10.0;
    i2w = glm::translate(dmat4(1.0), far * dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5)) * i2w *
      glm::scale(dmat4(1.0), dvec3(0.4 + u(rng), 0.4 + u(rng), 0.4 + u(rng)));
    Data d(n[0], n[1], n[2], types[pick(4)], LabelType::UInt8, i2w);
    std::vector<dvec3> c(2 + pick(4));
    std::vector<double> r(c.size());
    for (std::size_t b = 0; b < c.size(); ++b)
    {
      c[b] = dvec3(u(rng) * n[0], u(rng) * n[1], u(rng) * n[2]);
      r[b] = 2 + 8 * u(rng);
    }
    d.FillIndex(
      [&](int i, int j, int k) {
        double g = 20;
        for (std::size_t b = 0; b < c.size(); ++b)
          { const dvec3 q = dvec3(i, j, k) - c[b]; g += 200 * std::exp(-glm::dot(q, q) / (r[b] * r[b])); }
        return std::min(g, 250.0);
      },
      [&](int i, int j, int k) -> std::int64_t {
        for (std::size_t b = 0; b < c.size(); ++b)
          if (glm::length(dvec3(i, j, k) - c[b]) < 1.2 * r[b])
            return 1 + int(b % 3);
        return 0;
      });
    Frame f = d.MakeFrame();
    for (int label = 0; label <= 3; ++label)
    {
      ObjectDesc o = u(rng) < 0.15 ? Manual(label) : Threshold(label, 40 + 100 * u(rng), 1e9);
      o.Opacity = u(rng) < 0.7 ? 1.f : float(0.3 + 0.5 * u(rng));
      o.Visible = u(rng) < 0.85;
      f.Objects.push_back(o);
    }
    double voxel = 1e300;
    for (int a = 0; a < 3; ++a)
      voxel = std::min(voxel, glm::length(dvec3(i2w[a])));
    f.Settings.SampleDistance = (0.2 + 0.9 * u(rng)) * voxel;
    // Every locator: with None every hit is a sample itself, the case a rounding of the hit's
    // ray parameter beyond that sample would break.
    const SurfaceLocator locators[] = { SurfaceLocator::None, SurfaceLocator::Linear,
      SurfaceLocator::Bisection, SurfaceLocator::Illinois };
    f.Settings.Locator = locators[pick(4)];
    f.Settings.Kernel = pick(4) ? Reconstruction::Trilinear : Reconstruction::CubicBSpline;
    const dvec3 centre = d.World(0.5 * (n[0] - 1), 0.5 * (n[1] - 1), 0.5 * (n[2] - 1));
    double radius = 0;
    for (int a = 0; a < 3; ++a)
      radius = std::max(radius, 0.5 * n[a] * glm::length(dvec3(i2w[a])));
    const dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
    // Near and far planes through the volume, or around it; the eye inside it or outside.
    const double nearD = pick(2) ? 0.2 * radius * u(rng) : (1.0 + u(rng)) * radius;
    const double farD = pick(3) ? 6 * radius : (2.0 + u(rng)) * radius;
    if (pick(2))
      Parallel(f, centre - 2.0 * radius * dir, centre, 0.8 * radius, 0.8 * radius, 48, 40, nearD, farD);
    else
      Perspective(f, centre - (pick(3) ? 2.5 : 0.3) * radius * dir, centre, 50, std::max(nearD, 1e-3 * radius), farD, 48, 40);
    std::vector<float> geometry;
    if (pick(4) == 0)
    {
      geometry.resize(std::size_t(f.Width) * f.Height);
      for (float& z : geometry)
        z = float(0.3 + 0.7 * u(rng));
      f.DepthLimit = geometry.data();
    }
    if (pick(4) == 0)
      AddRandomClipPlane(f, centre, radius, [&] { return u(rng); });
    SCOPED_TRACE("scene " + std::to_string(iter));
    RayCaster rc;
    const Image full = PrepareAndCast(rc, f);
    f.OraclePosition = full.Position.data();
    f.OracleDepth = full.Depth.data();
    const Image oracle = PrepareAndCast(rc, f);
    ExpectBitIdentical(oracle, full, "the oracle changes nothing");
    hits += full.Stats.Hits;
    fullSamples += full.Stats.Samples + full.Stats.EmptySamples;
    oracleSamples += oracle.Stats.Samples + oracle.Stats.EmptySamples;
  }
  std::printf("%llu hits; samples %llu with the oracle, %llu without\n", (unsigned long long)hits,
    (unsigned long long)oracleSamples, (unsigned long long)fullSamples);
  EXPECT_GT(hits, 20000u);
  EXPECT_LT(oracleSamples, fullSamples);
}

// =============================================================================================
// Bounds of every loop.

TEST(Bounds, TinySampleDistanceIsRefusedNotCutShort)
{
  // Every march is capped at MaxSamplesPerRay (2^24) samples; a sample distance that would need
  // more along the volume's longest diagonal (15 sqrt 3 = 26 voxels here) is refused instead of
  // cutting rays short (dt = 1e-9 voxel: 1.6e10 lattice points; the image silently lost its
  // far part). Just above the limit, a ray along x takes every sample of its 15 voxels.
  Data d(16, 16, 16);
  d.FillIndex([](int, int, int) { return 0; }, [](int, int, int) { return 0; });
  Frame f = d.MakeFrame();
  f.Objects = { Threshold(1, 100, 1e9) };
  f.Settings.SampleDistance = 1e-9;
  f.Settings.EmptySpaceSkipping = false;
  SingleRay(f, dvec3(-1, 7.5, 7.5), dvec3(1, 0, 0), 40);
  RayCaster rc;
  EXPECT_NE(rc.Prepare(f).find("too small for the volume"), std::string::npos);
  f.Settings.SampleDistance = 15 * std::sqrt(3.0) / double(MaxSamplesPerRay) * 1.01;
  const Image img = PrepareAndCast(rc, f);
  CheckImage(rc, img);
  EXPECT_LE(img.Stats.Samples, std::uint64_t(MaxSamplesPerRay) + 3);
  EXPECT_GE(double(img.Stats.Samples), 15.0 / f.Settings.SampleDistance);
}

// =============================================================================================
// Complementary manual objects (paper §2.5, fig. 5): two labels filling a 2x2x2 block in all
// 256 configurations never overlap and leave no crack. Every ray starts inside the block (the
// near plane cuts it at a random depth), so its first point is an arbitrary point of the cell:
// with both objects drawn it always hits there (no crack); with one of them hidden, exactly
// one of the two single-object images hits there (no overlap), and it is the one drawn.

/// Renders f under one white directional light toward `toLight` without and with shadows (the
/// latter also without skipping, expected equal); returns { unshadowed, shadowed }.
std::pair<Image, Image> LitAndShadowed(Frame f, const dvec3& toLight)
{
  f.Lights.clear();
  LightDesc light;
  light.Direction = toLight;
  light.SpecularColor = vec3(0.f);
  f.Lights.push_back(light);
  RayCaster rc;
  Image lit = PrepareAndCast(rc, f);
  f.Settings.Shadows = true;
  return { std::move(lit), ExpectSkippingChangesNothing(rc, f) };
}

TEST(Bounds, AShadowStartsAtItsSurface)
{
  // A plane (gray 4 x >= 81.2: x = 20.3, facing -x) and in front of it a manual ridge one voxel
  // thick (x in [18.5, 19.5], 0.8 to 1.8 voxel off the plane, y in [9.5, 14.5]), lit from 10
  // degrees above the plane: the ridge's shadow on the plane covers y from 9.5 + 0.8 / tan 10
  // to 14.5 + 1.8 / tan 10 = 24.7 (less the rounded corners of its indicator). Until 2026-12-17
  // shadow rays left the surface by a voxel and passed over most of the ridge: the shadow
  // ended at 14.5 + 0.8 / tan 10 = 19.0.
  Data d(40, 40, 12);
  d.FillIndex([](int i, int, int) { return 4.0 * i; },
    [](int i, int j, int) -> std::int64_t { return i == 19 && j >= 10 && j <= 14 ? 2 : 1; });
  Frame f = d.MakeFrame();
  f.Objects = { Threshold(1, 81.2, 1e9), Manual(2) };
  Parallel(f, dvec3(-10, 20, 6), dvec3(30, 20, 6), 13, 6, 104, 48, 0.0, 60.0);
  const double e = glm::radians(10.0);
  const auto [lit, shadowed] = LitAndShadowed(f, dvec3(-std::sin(e), -std::cos(e), 0.0));
  int inside = 0, outside = 0, wrongInside = 0, wrongOutside = 0;
  for (std::size_t p = 0; p < lit.Label.size(); ++p)
  {
    if (lit.Label[p] != 1 || shadowed.Label[p] != 1)
      continue;
    const double y = lit.Position[3 * p + 1];
    const bool dark = shadowed.Color[4 * p] < lit.Color[4 * p];
    if (y > 15.5 && y < 23.5)
    {
      ++inside;
      wrongInside += !dark;
    }
    else if (y < 9.0 || y > 25.5)
    {
      ++outside;
      wrongOutside += dark;
    }
  }
  EXPECT_GT(inside, 1000);
  EXPECT_GT(outside, 1000);
  EXPECT_EQ(wrongInside, 0) << "lit points of the plane in the ridge's shadow";
  EXPECT_EQ(wrongOutside, 0) << "shadowed points of the plane outside it";
}

TEST(Bounds, AnObjectDoesNotShadowItselfFromItsBumpyClassRegion)
{
  // A half-space of label 2 tilted by 20 degrees, gray 100 everywhere: as a threshold object
  // (range [50, 150]) its surface is rule 3's indicator level and its class region the
  // staircase of cells holding the label; as a manual object, its trilinear level set. Lit
  // from 10 to 40 degrees above its own plane it casts no shadow on itself from those bumps
  // (shadow rays that started a tenth of a voxel off the surface ran into the next one: up to
  // 700 of 1024 pixels shadowed when only a start inside the object itself was ignored).
  const dvec3 n(std::cos(glm::radians(20.0)), std::sin(glm::radians(20.0)), 0.0), c(20.2, 20.3, 6.1);
  const dvec3 tangent(-n.y, n.x, 0.0);
  Data d(40, 40, 12);
  d.FillIndex([](int, int, int) { return 100.0; },
    [&](int i, int j, int k) -> std::int64_t { return glm::dot(dvec3(i, j, k) - c, n) > 0 ? 2 : 0; });
  for (bool manual : { false, true })
  {
    for (double elevation : { 10.0, 20.0, 40.0 })
    {
      SCOPED_TRACE(std::string(manual ? "manual" : "rule 3") + ", light " + std::to_string(elevation) + " degrees above");
      Frame f = d.MakeFrame();
      f.Objects = { manual ? Manual(2) : Threshold(2, 50, 150) };
      Parallel(f, c - 30.0 * n, c, 6, 3, 32, 16, 0.0, 60.0);
      const double e = glm::radians(elevation);
      const auto [lit, shadowed] = LitAndShadowed(f, glm::normalize(-std::sin(e) * n + std::cos(e) * tangent));
      int hits = 0, dark = 0;
      for (std::size_t p = 0; p < lit.Label.size(); ++p)
      {
        if (lit.Label[p] != 2)
          continue;
        ++hits;
        dark += shadowed.Color[4 * p] < lit.Color[4 * p];
      }
      EXPECT_GT(hits, 400);
      if (!manual && elevation < 30)
      {
        // Rule 3's surface here is the indicator's level over a voxel staircase: beveled
        // steps, whose risers (a voxel high every 2.7 voxels) do shadow the treads' far ends at
        // a grazing light, as the drawn geometry should (4 columns of 32 at 10 degrees).
        EXPECT_LE(dark, hits / 6);
      }
      else
      {
        EXPECT_EQ(dark, 0);
      }
    }
  }
}

TEST(Bounds, ShadowsOfManyLights)
{
  // Forty directional lights, dark but the last, which lights the sphere from -x, where a
  // slab stands between it and the sphere: with shadows the sphere is black, without them
  // its -x half is lit. Every light's shadow counts, however many there are (the kernel once
  // kept the first 16 lights' shadows in a fixed array and read past it for the others).
  const dvec3 c0(16.5, 16.5, 16.5);
  Data d(34, 34, 34);
  d.FillIndex([&](int i, int j, int k) { return glm::length(dvec3(i, j, k) - c0) < 7 || (i >= 2 && i <= 4) ? 200.0 : 0.0; },
    [&](int i, int j, int k) -> std::int64_t {
      return glm::length(dvec3(i, j, k) - c0) < 8 ? 1 : (i >= 1 && i <= 5 ? 2 : 0);
    });
  Frame f = d.MakeFrame();
  f.Objects = { Threshold(1, 100, 1e9), Threshold(2, 100, 1e9) };
  f.Objects[0].Ambient = 0;
  f.Objects[0].Specular = 0;
  const dvec3 view(0, 0, 1);
  // The image spans x in [7.5, 25.5]: the slab is out of sight.
  Parallel(f, c0 - 40.0 * view, c0, 9, 9, 36, 36, 0.0, 80.0);
  f.Lights.clear();
  for (int l = 0; l < 40; ++l)
  {
    LightDesc light;
    light.Direction = l < 39 ? -view : dvec3(-1, 0, 0);
    light.Color = vec3(l < 39 ? 0.f : 1.f);
    light.SpecularColor = vec3(0.f);
    f.Lights.push_back(light);
  }
  RayCaster rc;
  const Image lit = PrepareAndCast(rc, f);
  f.Settings.Shadows = true;
  const Image shadowed = PrepareAndCast(rc, f);
  int brightLit = 0, brightShadowed = 0, sphere = 0;
  for (std::size_t p = 0; p < lit.Label.size(); ++p)
  {
    if (lit.Label[p] != 1)
    {
      continue;
    }
    ++sphere;
    brightLit += lit.Color[4 * p] > 30;
    brightShadowed += shadowed.Color[4 * p] > 0;
  }
  EXPECT_GT(sphere, 300);
  EXPECT_GT(brightLit, sphere / 4);
  EXPECT_EQ(brightShadowed, 0);
  EXPECT_GT(shadowed.Stats.ShadowRays, 0u);
  // Without the slab (hidden objects cast no shadow) nothing is in shadow: the image with
  // shadows is the image without them, for the last light as for the first.
  f.Objects[1].Visible = false;
  f.Settings.Shadows = false;
  const Image open = PrepareAndCast(rc, f);
  f.Settings.Shadows = true;
  const Image unshadowed = PrepareAndCast(rc, f);
  EXPECT_GT(unshadowed.Stats.ShadowRays, 0u);
  ExpectBitIdentical(unshadowed, open, "no occluder, no shadow");
}

TEST(Manual, ComplementaryObjectsNeitherOverlapNorCrackInAll256Configurations)
{
  std::mt19937_64 rng(20261216);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (AttributeKernel kernel : { AttributeKernel::Trilinear, AttributeKernel::CubicBSpline })
  {
    int tested = 0, cracks = 0, overlaps = 0, mismatches = 0;
    for (int config = 0; config < 256; ++config)
    {
      Data d(2, 2, 2);
      d.FillIndex([](int, int, int) { return 0.0; },
        [config](int i, int j, int k) { return (config >> (i + 2 * j + 4 * k)) & 1 ? 1 : 2; });
      for (int view = 0; view < 3; ++view)
      {
        const dvec3 target(0.2 + 0.6 * u(rng), 0.2 + 0.6 * u(rng), 0.2 + 0.6 * u(rng));
        const dvec3 dir = glm::normalize(dvec3(u(rng) - 0.5, u(rng) - 0.5, u(rng) - 0.5));
        const double back = 0.3 * u(rng);
        Frame f = d.MakeFrame();
        f.Settings.Attributes = kernel;
        Parallel(f, target - 3.0 * dir, target, 0.25, 0.25, 6, 6, 3.0 - back, 8.0);
        Image img[3]; // both drawn, only 1, only 2
        for (int which = 0; which < 3; ++which)
        {
          f.Objects = { Manual(1), Manual(2) };
          f.Objects[0].Visible = which != 2;
          f.Objects[1].Visible = which != 1;
          RayCaster rc;
          img[which] = PrepareAndCast(rc, f);
          CheckImage(rc, img[which]);
        }
        const double lo[3] = { 0, 0, 0 }, hi[3] = { 1, 1, 1 };
        for (int j = 0; j < 6; ++j)
          for (int i = 0; i < 6; ++i)
          {
            const PixelRay r = RayOfPixel(f, i, j, lo, hi);
            if (!(r.T1 > r.T0 + 1e-6))
              continue;
            const dvec3 start = r.Origin + r.T0 * r.Dir;
            const std::size_t p = std::size_t(j) * 6 + i;
            auto at = [&](const Image& im) {
              const dvec3 x(im.Position[3 * p], im.Position[3 * p + 1], im.Position[3 * p + 2]);
              return im.Label[p] != 0 && glm::length(x - start) <= 1e-6;
            };
            ++tested;
            cracks += !at(img[0]);
            const bool one = at(img[1]), two = at(img[2]);
            overlaps += one && two;
            mismatches += one == two || (one ? 1 : 2) != img[0].Label[p];
          }
      }
    }
    SCOPED_TRACE(kernel == AttributeKernel::Trilinear ? "2^3 trilinear" : "4^3 B-spline");
    EXPECT_GT(tested, 256 * 3 * 20);
    EXPECT_EQ(cracks, 0) << "points of the block claimed by neither object";
    EXPECT_EQ(overlaps, 0) << "points claimed by both";
    EXPECT_EQ(mismatches, 0) << "points whose single-object images disagree with the full one";
  }
}

TEST(Manual, BSplineIndicatorMeetsItsLevelAtEveryThreshold)
{
  // An oblique wall of labels (1 beyond a plane through the grid) seen from the label-0 side.
  // With the B-spline indicator the surface is its level set at the threshold, wherever that
  // lies: below 1 - (5/6)^3 = 0.42 it lies in interpolation cells none of whose 8 corners hold
  // the label (at 0.05 about a voxel before the first labelled voxel), where the object's only
  // labels are in the outer ring of the 4x4x4. Every hit must lie on the level set (the test
  // evaluates the indicator from the labels itself), and no point of the ray before it may be
  // much inside; skipping and the reference kernel change nothing.
  const int N = 24;
  const dvec3 n = glm::normalize(dvec3(1.0, 0.6, 0.35)), c(11.3, 11.7, 12.1);
  Data d(N, N, N);
  d.FillIndex([](int, int, int) { return 0.0; },
    [&](int i, int j, int k) -> std::int64_t { return glm::dot(dvec3(i, j, k) - c, n) > 0 ? 1 : 0; });
  auto indicator = [&](const dvec3& x) {
    const Cell cell = LocateCell(x, d.Dims);
    float block[64];
    int m = 0;
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
        {
          const int v[3] = { cell.Base[0] - 1 + i, cell.Base[1] - 1 + j, cell.Base[2] - 1 + k };
          int w[3];
          for (int a = 0; a < 3; ++a)
            w[a] = std::min(std::max(v[a], 0), N - 1);
          block[m++] = d.Labels[d.Index(w[0], w[1], w[2])] == 1 ? 1.f : 0.f;
        }
    return double(avol::BSpline(block, cell.Frac, nullptr));
  };
  const dvec3 dir = glm::normalize(n + dvec3(0.15, -0.25, 0.1));
  RayCaster reused; // renders every threshold in turn: its cell bits must follow
  for (double level : { 0.5, 0.42, 0.3, 0.2, 0.1, 0.05 })
  {
    for (double dt : { 0.5, 0.23 })
    {
      SCOPED_TRACE("threshold " + std::to_string(level) + ", sample distance " + std::to_string(dt));
      Frame f = d.MakeFrame();
      f.Objects = { Manual(1) };
      f.Settings.Attributes = AttributeKernel::CubicBSpline;
      f.Settings.AttributeThreshold = level;
      f.Settings.SampleDistance = dt;
      Parallel(f, c - 30.0 * dir, c, 6, 6, 24, 24);
      RayCaster rc;
      const Image img = ExpectSkippingChangesNothing(rc, f);
      f.Settings.ReferenceKernel = true;
      RayCaster ref;
      ExpectBitIdentical(img, PrepareAndCast(ref, f), "the reference kernel");
      f.Settings.ReferenceKernel = false;
      ExpectBitIdentical(img, PrepareAndCast(reused, f), "a caster that rendered the thresholds before");
      const double lo[3] = { 0, 0, 0 }, hi[3] = { N - 1.0, N - 1.0, N - 1.0 };
      int hits = 0;
      double offLevel = 0, inside = -1;
      for (int j = 0; j < f.Height; ++j)
        for (int i = 0; i < f.Width; ++i)
        {
          const std::size_t p = std::size_t(j) * f.Width + i;
          const PixelRay r = RayOfPixel(f, i, j, lo, hi);
          if (img.Label[p] != 1 || !(r.T1 > r.T0))
            continue;
          const dvec3 x(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]);
          const double t = glm::dot(x - r.Origin, r.Dir);
          if (t <= r.T0 + 1e-9)
            continue; // a cut face (none is expected: the wall is far from the grid's faces here)
          ++hits;
          offLevel = std::max(offLevel, std::fabs(indicator(x) - level));
          for (double u = r.T0; u < t - 0.05; u += 0.01)
            inside = std::max(inside, indicator(r.Origin + u * r.Dir) - level);
        }
      EXPECT_GT(hits, 300);
      // Bisection stops at |indicator - level| < the tolerance, 1e-3.
      EXPECT_LT(offLevel, 1.5e-3) << "a hit off the level set";
      // Between samples, the march may miss where the ray dips just inside and out again.
      EXPECT_LT(inside, 0.02) << "a point before the hit well inside the object";
      std::printf("threshold %.2f, dt %.2f: %d hits, |I - t| <= %.2g, before the hits I - t <= %.3g\n",
        level, dt, hits, offLevel, inside);
    }
  }
}

// =============================================================================================
// Properties across runs: determinism (tile size and order, which is what threads change) and
// continuity (moving the camera by 1e-3 voxel moves no hit by more than a small bound).

TEST(AcrossRuns, BitIdenticalForAnyTileSizeAndOrder)
{
  const dvec3 c(15.3, 15.6, 15.45);
  Data d = SphereField(32, 32, 32, dmat4(1.0), c, 10);
  for (SurfaceLocator l : { SurfaceLocator::Bisection, SurfaceLocator::Illinois })
  {
    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    f.Settings.Locator = l;
    Perspective(f, c - dvec3(30, 12, -9), c, 40, 5, 100, 48, 40);
    RayCaster rc;
    const Image a = PrepareAndCast(rc, f, 16);
    CheckImage(rc, a);
    ExpectBitIdentical(a, avol::test::Render(rc, 7), Name(l) + ": tiles of 7");
    ExpectBitIdentical(a, avol::test::Render(rc, 16, true), Name(l) + ": tiles in reverse order");
    ExpectBitIdentical(a, PrepareAndCast(rc, f, 16), Name(l) + ": a second run");
  }
}

TEST(AcrossRuns, NoPoppingWhenTheCameraMovesByAThousandthOfAVoxel)
{
  // Random cameras around the sphere; the eye and target move by 1e-3 voxel. A hit's ray moves
  // by 1e-3, so where the surface faces the ray (|n . d| >= 0.25) the hit moves by at most
  // 1e-3 (1 + 1 / |n . d|) (times 1.5 for the trilinear level set) plus the root tolerance. What is guaranteed beyond that: where the ray
  // crosses the (trilinear, kinked) level set more than once within one sample distance, the
  // root found is one of those crossings, so a hit may jump, by less than the sample distance.
  // Such jumps must stay rare (< 1% of the hits).
  const dvec3 c(15.3, 15.6, 15.45);
  const double R = 10;
  Data d = SphereField(32, 32, 32, dmat4(1.0), c, R);
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  double worstRatio = 0, worstMove = 0;
  int compared = 0, jumps = 0;
  for (int cam = 0; cam < 12; ++cam)
  {
    const dvec3 dir = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    const dvec3 shift = 1e-3 * glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    Image img[2];
    for (int k = 0; k < 2; ++k)
    {
      Frame f = d.MakeFrame();
      f.Objects = { Threshold(1, 100, 1e9) };
      f.Settings.Tolerance = 1e-7;
      const dvec3 eye = c - 40.0 * dir + (k ? shift : dvec3(0.0));
      if (cam % 2)
        Perspective(f, eye, c + (k ? shift : dvec3(0.0)), 35, 1, 100, 40, 40);
      else
        Parallel(f, eye, c + (k ? shift : dvec3(0.0)), 12, 12, 40, 40, 1, 100);
      RayCaster rc;
      img[k] = PrepareAndCast(rc, f);
      CheckImage(rc, img[k]);
    }
    for (std::size_t p = 0; p < img[0].Label.size(); ++p)
    {
      if (!img[0].Label[p] || !img[1].Label[p])
        continue;
      const dvec3 x0(img[0].Position[3 * p], img[0].Position[3 * p + 1], img[0].Position[3 * p + 2]);
      const dvec3 x1(img[1].Position[3 * p], img[1].Position[3 * p + 1], img[1].Position[3 * p + 2]);
      const dvec3 n = glm::normalize(x0 - c);
      const double facing = std::fabs(glm::dot(n, dir));
      if (facing < 0.25)
        continue;
      ++compared;
      // A plane: the hit moves by |shift| (1 + 1 / |n . d|) at most; 1.5x for the kinks of
      // the trilinear level set, whose normal is not the sphere's.
      const double move = glm::length(x1 - x0), ratio = move / (1.5e-3 * (1 + 1 / facing) + 1e-5);
      jumps += ratio > 1.0;
      worstRatio = std::max(worstRatio, ratio);
      worstMove = std::max(worstMove, move);
    }
  }
  std::printf("compared %d hits: %d beyond the bound (largest %.1f x, %.3g voxel)\n", compared, jumps,
    worstRatio, worstMove);
  EXPECT_GT(compared, 3000);
  EXPECT_LT(jumps, compared / 100) << "jumps between crossings within one sample distance";
  EXPECT_LT(worstMove, 0.5) << "no jump reaches the sample distance (0.5 voxel)";
}

// =============================================================================================
// A seeded randomized property test over grids (anisotropic, rotated, shifted), gray types,
// spheres, cameras (outside, inside, parallel, perspective) and settings (locator, tolerance,
// reconstruction, gradient, sample distance, skipping): every image passes CheckImage, and
// every surface hit lies within the bound the settings imply. AVOL_STRESS_ITERATIONS (default
// 40) and AVOL_STRESS_SEED run it longer or elsewhere.

TEST(Randomized, EveryImageIsFiniteAndOnTheSphere)
{
  const char* sd = std::getenv("AVOL_STRESS_SEED");
  const int iterations = StressIterations(40);
  std::mt19937_64 rng(sd ? std::strtoull(sd, nullptr, 10) : 1216);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> g(0.0, 1.0);
  auto pick = [&](int n) { return int(u(rng) * n) % n; };
  int hits = 0, checked = 0;
  for (int iter = 0; iter < iterations; ++iter)
  {
    // The grid: spacing 0.3..3 per axis, a random rotation, a random origin.
    const dvec3 spacing(0.3 + 2.7 * u(rng), 0.3 + 2.7 * u(rng), 0.3 + 2.7 * u(rng));
    const dvec3 axis = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    dmat4 i2w = glm::rotate(dmat4(1.0), 6.283 * u(rng), axis);
    i2w = glm::translate(dmat4(1.0), dvec3(200 * g(rng), 200 * g(rng), 200 * g(rng))) * i2w;
    i2w = i2w * glm::scale(dmat4(1.0), spacing);
    const int n[3] = { 12 + pick(20), 12 + pick(20), 12 + pick(20) };
    const ScalarType types[] = { ScalarType::Float32, ScalarType::UInt16, ScalarType::Int16 };
    const ScalarType type = types[pick(3)];
    const dvec3 centreIndex(0.5 * (n[0] - 1) + g(rng), 0.5 * (n[1] - 1) + g(rng), 0.5 * (n[2] - 1) + g(rng));
    const dvec3 c = dvec3(i2w * glm::dvec4(centreIndex, 1.0));
    const double minExtent = std::min({ n[0] * spacing.x, n[1] * spacing.y, n[2] * spacing.z });
    const double R = (0.15 + 0.2 * u(rng)) * minExtent;
    const double slope = 20.0 / std::min({ spacing.x, spacing.y, spacing.z }); // per world unit
    Data d = SphereField(n[0], n[1], n[2], i2w, c, R, slope, 100.0, type);

    Frame f = d.MakeFrame();
    f.Objects = { Threshold(1, 100, 1e9) };
    RenderSettings& set = f.Settings;
    const SurfaceLocator locators[] = { SurfaceLocator::None, SurfaceLocator::Linear, SurfaceLocator::Bisection,
      SurfaceLocator::Illinois };
    set.Locator = locators[pick(4)];
    set.Tolerance = std::pow(10.0, -2.0 - 5.0 * u(rng));
    set.Kernel = pick(3) == 0 ? Reconstruction::CubicBSpline : Reconstruction::Trilinear;
    const GradientMethod gradients[] = { GradientMethod::Analytic, GradientMethod::CentralDifferences,
      GradientMethod::BSpline };
    set.Gradient = gradients[pick(3)];
    const double voxel = d.MinSpacing();
    set.SampleDistance = (0.1 + 0.9 * u(rng)) * voxel;
    set.EmptySpaceSkipping = pick(4) != 0;
    // The camera: outside (most), or inside the sphere (cut faces at the near plane).
    const dvec3 dir = glm::normalize(dvec3(g(rng), g(rng), g(rng)));
    const bool inside = pick(8) == 0;
    const double dist = inside ? 0.3 * R : R + (1 + 2 * u(rng)) * minExtent;
    const dvec3 eye = c - dist * dir;
    if (pick(2))
      Perspective(f, eye, c, 20 + 40 * u(rng), 0.05 * voxel, dist + 4 * minExtent, 24, 24);
    else
      Parallel(f, eye, c, 1.2 * R, 1.2 * R, 24, 24, 0.0, dist + 4 * minExtent);
    SCOPED_TRACE("iteration " + std::to_string(iter) + ": " + Name(set.Locator) + ", " + Name(set.Kernel) +
      ", tolerance " + std::to_string(set.Tolerance) + ", dt " + std::to_string(set.SampleDistance / voxel) +
      " voxel, skipping " + std::to_string(set.EmptySpaceSkipping) + (inside ? ", camera inside" : ""));

    // What the settings guarantee (world units): the reconstruction's error, plus the locator's
    // (None: up to one sample distance; Linear: the chord of the interpolant, a fraction of a
    // voxel; root finders: the tolerance in gray over the slope), plus integer rounding.
    const double range = f.Gray[0].Range[1] - f.Gray[0].Range[0];
    double bound = SphereInterpolationBound(d, R) + 1e-6 * voxel;
    if (set.Locator == SurfaceLocator::None)
      bound += set.SampleDistance;
    else if (set.Locator == SurfaceLocator::Linear)
      bound += 0.1 * voxel;
    else
      bound += set.Tolerance * range / slope;
    if (type != ScalarType::Float32)
      bound += 0.5 / slope;
    RayCaster rc;
    const Image img = PrepareAndCast(rc, f);
    Expect e;
    e.SignedDistance = SphereTruth(c, R);
    e.Bound = bound;
    const Summary sum = CheckImage(rc, img, e);
    hits += sum.Hits;
    checked += sum.Checked;
  }
  std::printf("%d iterations: %d hits, %d checked against the exact sphere\n", iterations, hits, checked);
  EXPECT_GT(hits, iterations * 50) << "the cameras see the spheres";
  EXPECT_GT(checked, iterations * 40) << "hits checked against the truth";
}

TEST(RootFind, EpsilonFarBelowFloatPrecisionTerminatesInTheBracket)
{
  // f evaluated in float, like the kernels' interpolation: piecewise constant near its root.
  auto f = [](double s) { return double(0.3f + float(s) * 0.4f) - 0.5; };
  // The float root: the first s where f >= 0.
  for (double minWidth : { 1e-7, 0.0 })
  {
    SCOPED_TRACE("minWidth " + std::to_string(minWidth));
    const int maxSteps = minWidth > 0 ? 1000000 : 2000;
    const RootResult b = Bisect(f, 1e-30, maxSteps, minWidth);
    const RootResult il = Illinois(f, f(0), f(1), 1e-30, maxSteps, minWidth);
    for (const RootResult& r : { b, il })
    {
      EXPECT_GE(r.S, 0.0);
      EXPECT_LE(r.S, 1.0);
      EXPECT_LE(r.Steps, maxSteps);
      // The result is in a sign-change bracket of the float function, at most a bracket
      // width (or, for minWidth 0, one double step of the float jump) from the jump.
      const double w = std::max(minWidth, 1e-12);
      // (f is exactly 0 on a plateau of one float step around its root: <= 0, not < 0.)
      EXPECT_LE(f(r.S - 2 * w), 0.0);
      EXPECT_GE(f(r.S + 2 * w), 0.0);
    }
    if (minWidth > 0)
    {
      EXPECT_LE(b.Steps, 25) << "bisection ends at the bracket width";
      EXPECT_LE(il.Steps, 200) << "Illinois ends at the bracket width";
    }
  }
  // In the kernel: epsilon 1e-300 (0 in float) and 1e-30, a million steps allowed.
  const dvec3 c(15.3, 15.6, 15.45);
  Data d = SphereField(32, 32, 32, dmat4(1.0), c, 10);
  for (SurfaceLocator l : { SurfaceLocator::Bisection, SurfaceLocator::Illinois })
    for (double eps : { 1e-300, 1e-30 })
    {
      SCOPED_TRACE(Name(l) + " eps " + std::to_string(eps));
      Frame fr = d.MakeFrame();
      fr.Objects = { Threshold(1, 100, 1e9) };
      fr.Settings.Locator = l;
      fr.Settings.Tolerance = eps;
      fr.Settings.MaxRefinementSteps = 1000000;
      Parallel(fr, c - dvec3(30, 7, 3), c, 11, 11, 24, 24);
      RayCaster rc;
      const Image img = PrepareAndCast(rc, fr);
      Expect e;
      e.SignedDistance = SphereTruth(c, 10);
      e.Bound = SphereInterpolationBound(d, 10) + 1e-5;
      const Summary s = CheckImage(rc, img, e);
      ASSERT_GT(s.Hits, 100);
      EXPECT_LE(double(img.Stats.RefinementSteps), 64.0 * img.Stats.Hits) << "steps per surface";
    }
}


} // namespace
