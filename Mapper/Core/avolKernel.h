// avolKernel.h: the per-ray machinery shared by the kernels of avolKernels.h: rays and their
// segments (clipping, cropping), lights and shading, stage clocks, the pixel accumulator.
//
// Internal header, not installed.
#ifndef avolKernel_h
#define avolKernel_h

#include "avolInterpolation.h"
#include "avolRayCaster.h"

#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace avol
{
namespace detail
{

/// A piece of a ray that is rendered: inside the volume's domain, the frustum, the depth limit,
/// the clipping planes and the visible cropping regions. EntryNormal is the world normal of
/// the boundary the segment starts on, facing the viewer: the shading normal of a cut face.
struct Segment
{
  double T0, T1;
  vec3 EntryNormal;
};

/// A viewing (or shadow) ray: world origin and unit direction, the same ray in index space (Dir
/// in index units per world unit, so t is a world distance in both), and its segments.
struct Ray
{
  static constexpr int MaxSegments = 8;
  dvec3 WorldOrigin{ 0.0 }, WorldDir{ 0.0, 0.0, 1.0 };
  dvec3 Origin{ 0.0 }, Dir{ 0.0, 0.0, 1.0 };
  dvec3 InvDir{ std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(), 1.0 }; // 1 / Dir
  Segment Segments[MaxSegments];
  int NumberOfSegments = 0;
  bool Clipped = false; // a clipping plane or cropping changed the interval
};

/// Row r of m (x, y, z, 1): glm's 4x4 product in its order of operations, so the same bits,
/// for one row (glm's was not inlined: with the hit's world point and window depth it took
/// 2.6 % of a head frame, and a depth needs two of its four rows).
AVOL_INLINE double ApplyRow(const dmat4& m, int r, const dvec3& p)
{
  return (m[0][r] * p.x + m[1][r] * p.y) + (m[2][r] * p.z + m[3][r]);
}

/// m (p, 1) without its w: an affine transform of a point (index to world).
AVOL_INLINE dvec3 TransformPoint(const dmat4& m, const dvec3& p)
{
  return dvec3(ApplyRow(m, 0, p), ApplyRow(m, 1, p), ApplyRow(m, 2, p));
}

inline dvec3 Unproject(const dmat4& m, double x, double y, double z)
{
  const glm::dvec4 h = m * glm::dvec4(x, y, z, 1.0);
  return dvec3(h) / h.w;
}

/// Clips [t0, t1] to the box lo <= origin + t*dir <= hi. Returns false if empty. `entryAxis`
/// (optional) receives the axis whose slab gave t0 (-1: none).
inline bool ClipToBox(const dvec3& o, const dvec3& d, const dvec3& invDir, const double lo[3],
  const double hi[3], double& t0, double& t1, int* entryAxis = nullptr)
{
  for (int a = 0; a < 3; ++a)
  {
    if (d[a] == 0)
    {
      if (o[a] < lo[a] || o[a] > hi[a])
      {
        return false;
      }
      continue;
    }
    double ta = (lo[a] - o[a]) * invDir[a], tb = (hi[a] - o[a]) * invDir[a];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    if (ta > t0)
    {
      t0 = ta;
      if (entryAxis)
      {
        *entryAxis = a;
      }
    }
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

/// Fills the ray's segments for world parameters [t0, t1]: the index-space box [lo, hi], then
/// the frame's clipping planes and cropping regions. `startNormal` shades a cut face at t0
/// when nothing else bounds the start (the near plane: -view direction).
inline void BuildSegments(const RayCaster& rc, const double lo[3], const double hi[3], double t0,
  double t1, const vec3& startNormal, Ray& r)
{
  const Frame& f = rc.F;
  r.NumberOfSegments = 0;
  for (int a = 0; a < 3; ++a)
  {
    // A subnormal component (a light direction the user gave one) has an infinite
    // reciprocal: a cell face through the origin would be at 0 * inf = NaN. Along that axis
    // the ray moves by a vanishing fraction of a voxel: it does not move.
    if (std::fabs(r.Dir[a]) < std::numeric_limits<double>::min())
    {
      r.Dir[a] = 0;
    }
  }
  r.InvDir = dvec3(1.0 / r.Dir.x, 1.0 / r.Dir.y, 1.0 / r.Dir.z);
  vec3 entry = startNormal;
  int axis = -1;
  if (!ClipToBox(r.Origin, r.Dir, r.InvDir, lo, hi, t0, t1, &axis))
  {
    return;
  }
  if (axis >= 0)
  {
    const dvec3& u = rc.FaceNormal[axis]; // the volume's face
    entry = vec3(glm::dot(u, r.WorldDir) > 0 ? -u : u);
  }
  const double span0 = t0, span1 = t1;
  for (const ClipPlane& p : f.ClippingPlanes)
  {
    const double a = glm::dot(p.Normal, r.WorldDir), b = glm::dot(p.Normal, r.WorldOrigin) + p.Offset;
    if (a == 0)
    {
      if (b < 0)
      {
        t1 = -1, t0 = 0; // entirely on the clipped side
      }
      continue;
    }
    const double t = -b / a;
    if (a > 0 && t > t0)
    {
      t0 = t; // entering the kept side: the cut face looks against the plane's normal
      entry = vec3(-glm::normalize(p.Normal));
    }
    else if (a < 0)
    {
      t1 = std::min(t1, t);
    }
  }
  r.Clipped = t0 != span0 || t1 != span1;
  if (!(t0 <= t1))
  {
    return;
  }
  if (!f.Cropping)
  {
    r.Segments[0] = Segment{ t0, t1, entry };
    r.NumberOfSegments = 1;
    return;
  }
  // Cropping: cut [t0, t1] at the six planes (in data coordinates), keep the pieces whose
  // region is visible, merge neighbours.
  const dvec3 o = dvec3(f.WorldToData * glm::dvec4(r.WorldOrigin, 1.0));
  const dvec3 d = dmat3(f.WorldToData) * r.WorldDir;
  double cuts[8];
  int axes[8];
  int n = 0;
  cuts[n] = t0;
  axes[n++] = -1;
  for (int k = 0; k < 6; ++k)
  {
    const int a = k / 2;
    if (d[a] != 0)
    {
      const double t = (f.CroppingPlanes[k] - o[a]) / d[a];
      if (t > t0 && t < t1)
      {
        cuts[n] = t;
        axes[n++] = a;
      }
    }
  }
  for (int i = 1; i < n; ++i) // insertion sort of at most 7 cuts
  {
    for (int k = i; k > 0 && cuts[k] < cuts[k - 1]; --k)
    {
      std::swap(cuts[k], cuts[k - 1]);
      std::swap(axes[k], axes[k - 1]);
    }
  }
  cuts[n] = t1;
  for (int i = 0; i < n; ++i)
  {
    const dvec3 mid = o + 0.5 * (cuts[i] + cuts[i + 1]) * d;
    int region = 0, scale = 1;
    for (int a = 0; a < 3; ++a, scale *= 3)
    {
      region += scale * (mid[a] < f.CroppingPlanes[2 * a] ? 0 : (mid[a] > f.CroppingPlanes[2 * a + 1] ? 2 : 1));
    }
    if (!(f.CroppingRegionFlags & (1 << region)))
    {
      r.Clipped = true;
      continue;
    }
    Segment& last = r.Segments[r.NumberOfSegments > 0 ? r.NumberOfSegments - 1 : 0];
    if (r.NumberOfSegments > 0 && last.T1 == cuts[i])
    {
      last.T1 = cuts[i + 1];
      continue;
    }
    vec3 e = entry;
    if (axes[i] >= 0)
    {
      dvec3 u(0.0);
      u[axes[i]] = 1.0;
      u = glm::normalize(glm::transpose(dmat3(f.WorldToData)) * u);
      e = vec3(glm::dot(u, r.WorldDir) > 0 ? -u : u);
      r.Clipped = true;
    }
    r.Segments[r.NumberOfSegments++] = Segment{ cuts[i], cuts[i + 1], e };
  }
}

/// Builds the viewing ray of pixel (i, j) and its segments inside the box [lo, hi] (index space).
inline Ray MakeRay(const RayCaster& rc, int i, int j, const double lo[3], const double hi[3])
{
  const Frame& f = rc.F;
  Ray r;
  // (i + 0.5) 2 / Width - 1 with the frame's 2 / Width: no division per ray, and the same bits
  // for a power-of-two size (the scale is exact).
  const double x = (i + 0.5) * rc.PixelToNdc[0] - 1.0, y = (j + 0.5) * rc.PixelToNdc[1] - 1.0;
  // The near and far points from the frame's precomputed columns (RayCaster::RayW, RayI).
  const glm::dvec4 w = x * rc.RayW[0] + y * rc.RayW[1];
  const glm::dvec4 hn = w + rc.RayW[2], hf = w + rc.RayW[3];
  const double wn = 1.0 / hn.w, wf = 1.0 / hf.w;
  const dvec3 nearP = dvec3(hn) * wn;
  const dvec3 span = dvec3(hf) * wf - nearP;
  const double len = glm::length(span);
  r.WorldOrigin = nearP;
  if (!(len > 0) || !std::isfinite(len))
  {
    return r;
  }
  const double invLen = 1.0 / len;
  r.WorldDir = span * invLen;
  double t1 = len;
  if (f.DepthLimit)
  {
    const float z = f.DepthLimit[std::size_t(j) * f.Width + i];
    if (z < 1.f)
    {
      const dvec3 stop = Unproject(f.Camera.NdcToWorld, x, y, 2.0 * z - 1.0);
      t1 = std::min(t1, glm::dot(stop - nearP, r.WorldDir));
    }
  }
  const glm::dvec4 v = x * rc.RayI[0] + y * rc.RayI[1];
  r.Origin = dvec3(v + rc.RayI[2]) * wn;
  r.Dir = (dvec3(v + rc.RayI[3]) * wf - r.Origin) * invLen;
  BuildSegments(rc, lo, hi, 0.0, t1, -vec3(r.WorldDir), r);
  return r;
}

/// A ray from a surface point toward a light, over the world interval [0, length].
inline Ray MakeShadowRay(const RayCaster& rc, const double lo[3], const double hi[3], const dvec3& from,
  const dvec3& dir, double length)
{
  const Frame& f = rc.F;
  Ray r;
  r.WorldOrigin = from;
  r.WorldDir = dir;
  r.Origin = dvec3(f.WorldToIndex * glm::dvec4(from, 1.0));
  r.Dir = dmat3(f.WorldToIndex) * dir;
  BuildSegments(rc, lo, hi, 0.0, length, -vec3(dir), r);
  return r;
}

/// Window depth in [0, 1] of a world point.
inline float WindowDepth(const Frame& f, const dvec3& p)
{
  const dmat4& m = f.Camera.WorldToNdc;
  const double z = 0.5 * (ApplyRow(m, 2, p) / ApplyRow(m, 3, p)) + 0.5;
  return float(std::min(std::max(z, 0.0), 1.0));
}

/// Direction toward a light and its intensity factor at p (spot cone, attenuation).
inline float LightAt(const LightDesc& light, const dvec3& p, dvec3& toLight, double& distance)
{
  if (!light.Positional)
  {
    toLight = light.Direction;
    distance = std::numeric_limits<double>::infinity();
    return 1.f;
  }
  const dvec3 d = light.Position - p;
  distance = glm::length(d);
  toLight = distance > 0 ? d / distance : light.Direction;
  const double* k = light.Attenuation;
  const double att = k[0] + k[1] * distance + k[2] * distance * distance;
  double factor = att > 0 ? 1.0 / att : 1.0;
  if (light.ConeAngle < 90)
  {
    // A spot: cos of the angle between the spot axis and the direction to p.
    const double c = glm::dot(-toLight, -light.Direction);
    const double cutoff = std::cos(light.ConeAngle * glm::pi<double>() / 180.0);
    factor *= c < cutoff ? 0.0 : std::pow(std::max(c, 0.0), light.Exponent);
  }
  return float(factor);
}

/// Phong shading (VTK's model) with the frame's lights; n is the unit world normal facing the
/// viewer, `color` the surface colour, `visibility[l]` the shadow transmittance of light l
/// (nullptr: all lit).
inline vec3 Shade(const RayCaster& rc, const RayCaster::Object& o, const vec3& color, const dvec3& p,
  const vec3& n, const dvec3& viewDir, const float* visibility)
{
  const vec3 v = -vec3(viewDir);
  vec3 c = color * (o.Ambient * rc.F.Settings.AmbientLight);
  for (std::size_t i = 0; i < rc.F.Lights.size(); ++i)
  {
    const LightDesc& light = rc.F.Lights[i];
    dvec3 toLight;
    double distance;
    const float k = LightAt(light, p, toLight, distance) * (visibility ? visibility[i] : 1.f);
    const vec3 l(toLight);
    const float diffuse = glm::dot(n, l);
    if (diffuse <= 0.f || k <= 0.f)
    {
      continue;
    }
    c += (k * o.Diffuse * diffuse) * color * light.Color;
    if (o.Specular > 0.f)
    {
      const vec3 r = 2.f * diffuse * n - l;
      const float rv = glm::dot(r, v);
      if (rv > 0.f)
      {
        c += (k * o.Specular * std::pow(rv, o.SpecularPower)) * light.SpecularColor;
      }
    }
  }
  return glm::clamp(c, vec3(0.f), vec3(1.f));
}

/// How far (the cosine to the viewing ray) a surface's outward normal may point away from the
/// viewer and be reported as it is: sin 15 degrees, a few times the normals' error at a grazing
/// ray. Beyond it the gradient does not describe the crossing (Reclassifier::Surface).
constexpr double kGrazing = 0.2588;

/// LocateSurface's answer for a surface of an RGB-ellipsoid object (its normal comes from the
/// colour field, not from a gray volume or a label indicator).
constexpr int kColorVolume = -2;
/// Rule 3's search for the indicator's level beyond the first sample inside (LocateSurface):
/// evaluations at most (a quarter voxel apart), on top of the locator's own.
constexpr int kLevelProbes = 16;
/// How far (in smallest voxel edges) a shadow ray starts off its surface, along the normal.
constexpr double kShadowOffset = 0.1;
/// How far off its surface (along the normal, in smallest voxel edges) an object casts no
/// shadow on that surface (Reclassifier::Shadows).
constexpr double kShadowOwnBand = 2.0;

/// Whether the colour of voxel v lies in o's RGB ellipsoid (classical modes: the voxel's own
/// colour, no interpolation).
inline bool VoxelColorInside(const RayCaster& rc, const RayCaster::Object& o, const int v[3])
{
  const Frame& f = rc.F;
  const unsigned char* c = f.ColorData + v[0] * f.ColorInc[0] + v[1] * f.ColorInc[1] + v[2] * f.ColorInc[2];
  const vec3 u = o.ColorMetric * (vec3(c[0], c[1], c[2]) - o.ColorCentre);
  return glm::dot(u, u) <= 1.f;
}

/// The flat-gradient bound of a gradient computed from the N gray values v: the volume's
/// (`global`: kFlatGradient times its gray range), or kFlatGradient times the largest magnitude
/// among the values where that is smaller. A gradient's rounding noise is relative to the values
/// it comes from; one outlier voxel anywhere in the data (1e30, or FLT_MAX as "no data")
/// widened the range and made every gradient flat (all surfaces unshaded).
/// (N at compile time, and the lanes' share of it too: with a run-time count, or a tail loop
/// starting where the lanes' loop stopped, GCC's profile-guided build warned of the tail as if
/// it could run past the N values.)
template <int N>
inline float FlatBound(const float* v, float global)
{
  float m = 0;
#if defined(__SSE2__)
  constexpr int Lanes = N / 4 * 4; // the values the four lanes take
  // Four lanes: MAXPS(a, m) is a > m ? a : m, lane by lane (NaN ignored the same way), and the
  // largest of the lanes' maxima is the largest of all, exactly. (The scalar chain of
  // compare-and-select over a gradient's 64 values was 2 % of a head frame.)
  const __m128 magnitude = _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff));
  __m128 lanes = _mm_setzero_ps();
  for (int i = 0; i < Lanes; i += 4)
  {
    lanes = _mm_max_ps(_mm_and_ps(_mm_loadu_ps(v + i), magnitude), lanes);
  }
  float lane[4];
  _mm_storeu_ps(lane, lanes);
  for (float a : lane)
  {
    m = a > m ? a : m;
  }
#else
  constexpr int Lanes = 0;
#endif
  for (int i = Lanes; i < N; ++i)
  {
    const float a = std::fabs(v[i]);
    m = a > m ? a : m; // (NaN ignored)
  }
  const float local = float(kFlatGradient) * m;
  return local < global ? local : global;
}

/// The world unit direction of an index-space gradient (through the normal matrix); false if
/// the gradient is flat (length <= `flat`) or not finite.
inline bool WorldDirection(const RayCaster& rc, const vec3& grad, float flat, dvec3& u)
{
  if (!(glm::length(grad) > flat))
  {
    return false;
  }
  const dvec3 w = rc.NormalMatrix * dvec3(grad);
  const double len = glm::length(w);
  if (!(len > 1e-12) || !std::isfinite(len))
  {
    return false;
  }
  u = w / len;
  return true;
}

/// WorldDirection's unit normal, as it is (`outward`: the caller oriented the gradient) or
/// turned toward the viewer (the classical kernels, which know no orientation).
inline bool WorldNormal(const RayCaster& rc, const vec3& grad, float flat, vec3& outward)
{
  dvec3 u;
  if (!WorldDirection(rc, grad, flat, u))
  {
    return false;
  }
  outward = vec3(u);
  return true;
}

inline bool WorldNormal(const RayCaster& rc, const vec3& grad, float flat, const dvec3& viewDir, vec3& n)
{
  dvec3 u;
  if (!WorldDirection(rc, grad, flat, u))
  {
    return false;
  }
  if (glm::dot(u, viewDir) > 0)
  {
    u = -u;
  }
  n = vec3(u);
  return true;
}

/// Stage clocks for the §3.3 breakdown. NoClock compiles to nothing; CycleClock charges the
/// time between two switches to the stage that was running.
struct NoClock
{
  int Switch(int) { return 0; }
  void Flush(Statistics&) {}
};

struct CycleClock
{
  int Current = StageTraversal;
  std::uint64_t Last = Now();
  std::uint64_t Cycles[NumberOfStages] = {};
  static std::uint64_t Now()
  {
#if defined(__x86_64__) || defined(__i386__)
    return __builtin_ia32_rdtsc();
#else
    return std::uint64_t(std::chrono::steady_clock::now().time_since_epoch().count());
#endif
  }
  /// Starts `stage`; returns the stage that was running (to switch back to).
  int Switch(int stage)
  {
    const std::uint64_t now = Now();
    this->Cycles[this->Current] += now - this->Last;
    this->Last = now;
    const int previous = this->Current;
    this->Current = stage;
    return previous;
  }
  void Flush(Statistics& st)
  {
    this->Switch(this->Current);
    for (int k = 0; k < NumberOfStages; ++k)
    {
      st.StageCycles[k] += this->Cycles[k];
    }
    ++st.ProfiledRays;
  }
};

/// Charges a scope to a stage, then returns to the stage that ran before.
template <class Clock>
struct StageScope
{
  Clock& C;
  int Previous;
  StageScope(Clock& c, int stage)
    : C(c)
    , Previous(c.Switch(stage))
  {
  }
  ~StageScope() { this->C.Switch(this->Previous); }
};

/// Front-to-back accumulation of one pixel, plus the first surface's attributes.
struct PixelResult
{
  vec3 Color{ 0.f };
  float Alpha = 0.f;
  bool Hit = false;
  dvec3 Position{ 0.0 };
  vec3 Normal{ 0.f };
  std::int64_t Label = 0;
  float Depth = 1.f;

  /// Adds a surface shaded with normal n; returns true when the pixel is opaque (the ray may
  /// stop). `reported`: the normal the Normal array gets, if not n (the outward one where n is
  /// turned toward the viewer for two-sided lighting).
  bool Add(const RayCaster& rc, const RayCaster::Object& o, const vec3& color, const dvec3& p,
    const vec3& n, const Ray& ray, const float* visibility, const vec3* reported = nullptr)
  {
    const vec3 c = Shade(rc, o, color, p, n, ray.WorldDir, visibility);
    const float a = o.Opacity * (1.f - this->Alpha);
    this->Color += a * c;
    this->Alpha += a;
    if (!this->Hit)
    {
      this->Hit = true;
      this->Position = p;
      this->Normal = reported ? *reported : n;
      this->Label = o.Label;
      // Below 1, which is the background's depth, even on the far plane: a depth < 1 tells a
      // hit (the oracle relies on it).
      this->Depth = std::min(WindowDepth(rc.F, p), std::nextafter(1.f, 0.f));
    }
    return this->Alpha >= 0.995f;
  }

  /// std::lround(255 v) of v clamped to [0, 1] (NaN: 0), without the library call (1.4 % of a
  /// head frame's instructions): x - int(x) is exact for 0 <= x < 2^23.
  static unsigned char Byte(float v)
  {
    const float x = v > 0.f ? (v < 1.f ? 255.f * v : 255.f) : 0.f;
    const int i = int(x);
    return static_cast<unsigned char>(i + (x - float(i) >= 0.5f));
  }

  void Write(const RayCaster& rc, const Buffers& out, std::size_t pixel) const
  {
    if (out.Color)
    {
      unsigned char* c = out.Color + 4 * pixel;
      if (this->Alpha > 0.f)
      {
        const vec3 straight = this->Color / this->Alpha;
        for (int k = 0; k < 3; ++k)
        {
          c[k] = Byte(straight[k]);
        }
        c[3] = Byte(this->Alpha);
      }
      else
      {
        for (int k = 0; k < 4; ++k)
        {
          c[k] = rc.BackgroundBytes[k];
        }
      }
    }
    if (out.Position)
    {
      double* p = out.Position + 3 * pixel;
      p[0] = this->Position.x;
      p[1] = this->Position.y;
      p[2] = this->Position.z;
    }
    if (out.Normal)
    {
      float* n = out.Normal + 3 * pixel;
      n[0] = this->Normal.x;
      n[1] = this->Normal.y;
      n[2] = this->Normal.z;
    }
    if (out.Label)
    {
      out.Label[pixel] = std::int32_t(this->Label);
    }
    if (out.Depth)
    {
      out.Depth[pixel] = this->Depth;
    }
  }
};

/// The frame's label lookup: object index of a label value.
template <class L>
AVOL_INLINE std::uint16_t ObjectOf(const RayCaster& rc, L label)
{
  return rc.Lut[std::size_t(std::int64_t(label) - rc.F.Labels.Range[0])];
}

} // namespace detail
} // namespace avol

#endif
