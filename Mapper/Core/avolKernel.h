// avolKernel.h: the per-ray machinery shared by the kernels of avolRayCaster.cxx.
//
// Internal header: included by avolRayCaster.cxx (and unit tests), not installed.
#ifndef avolKernel_h
#define avolKernel_h

#include "avolInterpolation.h"
#include "avolRayCaster.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace avol
{
namespace detail
{

/// A viewing ray: world origin (on the near plane) and unit direction, the same ray in index
/// space (Dir in index units per world unit, so t is a world distance in both), and the
/// interval [T0, T1] of it inside the volume's domain, the frustum and the depth limit.
struct Ray
{
  dvec3 WorldOrigin, WorldDir;
  dvec3 Origin, Dir;
  double T0 = 0, T1 = -1;
  double WindowNdc[2];
};

inline dvec3 Unproject(const dmat4& m, double x, double y, double z)
{
  const glm::dvec4 h = m * glm::dvec4(x, y, z, 1.0);
  return dvec3(h) / h.w;
}

/// Clips [t0, t1] to the box lo <= origin + t*dir <= hi. Returns false if empty.
inline bool ClipToBox(const dvec3& o, const dvec3& d, const double lo[3], const double hi[3],
  double& t0, double& t1)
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
    double ta = (lo[a] - o[a]) / d[a], tb = (hi[a] - o[a]) / d[a];
    if (ta > tb)
    {
      std::swap(ta, tb);
    }
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return t0 <= t1;
}

/// Builds the ray of pixel (i, j) and clips it; T1 < T0 when it misses the volume.
inline Ray MakeRay(const RayCaster& rc, int i, int j, const double lo[3], const double hi[3])
{
  const Frame& f = rc.F;
  Ray r;
  r.WindowNdc[0] = 2.0 * (i + 0.5) / f.Width - 1.0;
  r.WindowNdc[1] = 2.0 * (j + 0.5) / f.Height - 1.0;
  const dvec3 nearP = Unproject(f.Camera.NdcToWorld, r.WindowNdc[0], r.WindowNdc[1], -1.0);
  const dvec3 farP = Unproject(f.Camera.NdcToWorld, r.WindowNdc[0], r.WindowNdc[1], 1.0);
  const dvec3 span = farP - nearP;
  const double len = glm::length(span);
  r.WorldOrigin = nearP;
  if (!(len > 0) || !std::isfinite(len))
  {
    return r;
  }
  r.WorldDir = span / len;
  double t1 = len;
  if (f.DepthLimit)
  {
    const float z = f.DepthLimit[std::size_t(j) * f.Width + i];
    if (z < 1.f)
    {
      const dvec3 stop = Unproject(f.Camera.NdcToWorld, r.WindowNdc[0], r.WindowNdc[1], 2.0 * z - 1.0);
      t1 = std::min(t1, glm::dot(stop - nearP, r.WorldDir));
    }
  }
  r.Origin = dvec3(f.WorldToIndex * glm::dvec4(nearP, 1.0));
  r.Dir = dmat3(f.WorldToIndex) * r.WorldDir;
  double t0 = 0;
  if (ClipToBox(r.Origin, r.Dir, lo, hi, t0, t1))
  {
    r.T0 = t0;
    r.T1 = t1;
  }
  return r;
}

/// Window depth in [0, 1] of a world point.
inline float WindowDepth(const Frame& f, const dvec3& p)
{
  const glm::dvec4 h = f.Camera.WorldToNdc * glm::dvec4(p, 1.0);
  const double z = 0.5 * (h.z / h.w) + 0.5;
  return float(std::min(std::max(z, 0.0), 1.0));
}

/// Phong shading with the frame's lights; n is the unit world normal facing the viewer.
inline vec3 Shade(const RayCaster& rc, const RayCaster::Object& o, const dvec3& p, const vec3& n,
  const dvec3& viewDir)
{
  const vec3 v = -vec3(viewDir);
  vec3 c = o.Color * (o.Ambient * rc.F.Settings.AmbientLight);
  for (const LightDesc& light : rc.F.Lights)
  {
    const vec3 l = light.Positional ? vec3(glm::normalize(light.Position - p)) : vec3(light.Direction);
    const float diffuse = glm::dot(n, l);
    if (diffuse <= 0.f)
    {
      continue;
    }
    c += (o.Diffuse * diffuse) * o.Color * light.Color;
    if (o.Specular > 0.f)
    {
      const vec3 r = 2.f * diffuse * n - l;
      const float rv = glm::dot(r, v);
      if (rv > 0.f)
      {
        c += (o.Specular * std::pow(rv, o.SpecularPower)) * light.SpecularColor;
      }
    }
  }
  return glm::clamp(c, vec3(0.f), vec3(1.f));
}

/// World normal from an index-space gradient, facing the viewer; false if the gradient
/// vanishes (or is not finite).
inline bool WorldNormal(const RayCaster& rc, const vec3& grad, const dvec3& viewDir, vec3& n)
{
  const dvec3 w = rc.NormalMatrix * dvec3(grad);
  const double len = glm::length(w);
  if (!(len > 1e-12) || !std::isfinite(len))
  {
    return false;
  }
  dvec3 u = w / len;
  if (glm::dot(u, viewDir) > 0)
  {
    u = -u;
  }
  n = vec3(u);
  return true;
}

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

  /// Adds a surface; returns true when the pixel is opaque (the ray may stop).
  bool Add(const RayCaster& rc, const RayCaster::Object& o, const dvec3& p, const vec3& n,
    const Ray& ray)
  {
    const vec3 c = Shade(rc, o, p, n, ray.WorldDir);
    const float a = o.Opacity * (1.f - this->Alpha);
    this->Color += a * c;
    this->Alpha += a;
    if (!this->Hit)
    {
      this->Hit = true;
      this->Position = p;
      this->Normal = n;
      this->Label = o.Label;
      this->Depth = WindowDepth(rc.F, p);
    }
    return this->Alpha >= 0.995f;
  }

  void Write(const Frame& f, const Buffers& out, std::size_t pixel) const
  {
    if (out.Color)
    {
      unsigned char* c = out.Color + 4 * pixel;
      if (this->Alpha > 0.f)
      {
        const vec3 straight = this->Color / this->Alpha;
        for (int k = 0; k < 3; ++k)
        {
          c[k] = (unsigned char)std::lround(255.f * std::min(std::max(straight[k], 0.f), 1.f));
        }
        c[3] = (unsigned char)std::lround(255.f * std::min(this->Alpha, 1.f));
      }
      else
      {
        for (int k = 0; k < 4; ++k)
        {
          c[k] = (unsigned char)std::lround(255.f * std::min(std::max(f.Background[k], 0.f), 1.f));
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
inline std::uint16_t ObjectOf(const RayCaster& rc, L label)
{
  return rc.Lut[std::size_t(std::int64_t(label) - rc.F.Labels.Range[0])];
}

} // namespace detail
} // namespace avol

#endif
