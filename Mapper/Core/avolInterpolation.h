// avolInterpolation.h: reconstruction of a sampled field at a subvoxel point.
//
// Fetching the corner values is kept apart from the weights, so the same 2x2x2 (trilinear) or
// 4x4x4 (cubic B-spline) block serves the value, the gradient and the label indicator.
//
// @code
//   Cell c = LocateCell(p, dims);             // base voxel, fractions, per-axis steps
//   float v[8]; Gather8(view, c, v);          // corner values, x fastest
//   float g = Trilinear(v, c.Frac);           // value
//   vec3 d = TrilinearGradient(v, c.Frac);    // d/d(index) of the interpolant
// @endcode
//
// A grid axis with a single sample is treated as constant along that axis (its step is 0), so
// single-slice volumes need no special case in the callers.
#ifndef avolInterpolation_h
#define avolInterpolation_h

#include "avolCore.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <type_traits>
#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace avol
{

/// The interpolation cell of a point in index space.
struct Cell
{
  int Base[3];   ///< lower corner voxel, in [0, dims-2] (0 on a single-sample axis)
  float Frac[3]; ///< position inside the cell, in [0, 1]
};

AVOL_INLINE Cell LocateCell(const dvec3& p, const int dims[3])
{
  Cell c;
  for (int a = 0; a < 3; ++a)
  {
    const int hi = std::max(dims[a] - 2, 0);
    // Clamp in double first: p may be far outside (or NaN) before the caller clipped it.
    double f = std::floor(p[a]);
    f = std::isfinite(f) ? std::min(std::max(f, 0.0), double(hi)) : 0.0;
    c.Base[a] = int(f);
    const double fr = dims[a] > 1 ? p[a] - f : 0.0;
    c.Frac[a] = std::isfinite(fr) ? float(std::min(std::max(fr, 0.0), 1.0)) : 0.f;
  }
  return c;
}

/// The two halves of LocateCellInside (below): the base voxel, which is all the empty-space
/// tests need, and the fractions, for a sample that is interpolated. Both see p clamped below
/// at 0 (rounding may put a clipped ray's point a little outside).
AVOL_INLINE double ClampedInside(double x)
{
  return x > 0 ? x : 0.0;
}

AVOL_INLINE void LocateBaseInside(const dvec3& p, const int hi[3], int base[3])
{
  for (int a = 0; a < 3; ++a)
  {
    const int b = int(ClampedInside(p[a]));
    base[a] = b < hi[a] ? b : hi[a];
  }
}

/// c.Base must be LocateBaseInside's for the same p: the fractions are relative to it.
AVOL_INLINE void LocateFractionsInside(const dvec3& p, Cell& c)
{
  for (int a = 0; a < 3; ++a)
  {
    const float fr = float(ClampedInside(p[a]) - c.Base[a]);
    c.Frac[a] = fr < 1.f ? fr : 1.f;
  }
}

/// LocateCell for a point known to be finite and inside [0, dims-1] up to rounding (the march
/// clips its rays to that box): truncation instead of floor, fewer checks.
AVOL_INLINE Cell LocateCellInside(const dvec3& p, const int hi[3])
{
  Cell c;
  LocateBaseInside(p, hi, c.Base);
  LocateFractionsInside(p, c);
  return c;
}

/// Offsets of the 8 corners of a cell for a grid with increments inc (x fastest: bit 0 = +x,
/// bit 1 = +y, bit 2 = +z). A single-sample axis has step 0.
struct CornerSteps
{
  index_t Step[3];
  index_t Inc[3];
  void Set(const int dims[3], const index_t inc[3])
  {
    for (int a = 0; a < 3; ++a)
    {
      Inc[a] = inc[a];
      Step[a] = dims[a] > 1 ? inc[a] : 0;
    }
  }
  AVOL_INLINE index_t Offset(const int base[3]) const
  {
    return base[0] * Inc[0] + base[1] * Inc[1] + base[2] * Inc[2];
  }
};

template <class T>
AVOL_INLINE void Gather8(const T* data, const CornerSteps& s, index_t o, float v[8])
{
  const index_t x = s.Step[0], y = s.Step[1], z = s.Step[2];
  v[0] = float(data[o]);
  v[1] = float(data[o + x]);
  v[2] = float(data[o + y]);
  v[3] = float(data[o + x + y]);
  v[4] = float(data[o + z]);
  v[5] = float(data[o + x + z]);
  v[6] = float(data[o + y + z]);
  v[7] = float(data[o + x + y + z]);
}

AVOL_INLINE float Lerp(float a, float b, float t)
{
  return a + t * (b - a);
}

AVOL_INLINE float Trilinear(const float v[8], const float f[3])
{
  const float x0 = Lerp(v[0], v[1], f[0]), x1 = Lerp(v[2], v[3], f[0]);
  const float x2 = Lerp(v[4], v[5], f[0]), x3 = Lerp(v[6], v[7], f[0]);
  return Lerp(Lerp(x0, x1, f[1]), Lerp(x2, x3, f[1]), f[2]);
}

/// Gradient of the trilinear interpolant with respect to the index coordinates.
inline vec3 TrilinearGradient(const float v[8], const float f[3])
{
  const float gx = Lerp(Lerp(v[1] - v[0], v[3] - v[2], f[1]), Lerp(v[5] - v[4], v[7] - v[6], f[1]), f[2]);
  const float gy = Lerp(Lerp(v[2] - v[0], v[3] - v[1], f[0]), Lerp(v[6] - v[4], v[7] - v[5], f[0]), f[2]);
  const float gz = Lerp(Lerp(v[4] - v[0], v[5] - v[1], f[0]), Lerp(v[6] - v[2], v[7] - v[3], f[0]), f[1]);
  return vec3(gx, gy, gz);
}

/// Uniform cubic B-spline weights and their derivatives at t in [0,1], for the samples at
/// offsets -1, 0, 1, 2 from the cell's base. The weights are non-negative and sum to 1, so the
/// B-spline value lies within the range of its 64 samples (the macro-cells rely on this).
inline void BSplineWeights(float t, float w[4], float dw[4])
{
  const float t2 = t * t, t3 = t2 * t, u = 1.f - t, sixth = 1.f / 6.f;
  w[0] = u * u * u * sixth;
  w[1] = (3.f * t3 - 6.f * t2 + 4.f) * sixth;
  w[2] = (-3.f * t3 + 3.f * t2 + 3.f * t + 1.f) * sixth;
  w[3] = t3 * sixth;
  dw[0] = -0.5f * u * u;
  dw[1] = 0.5f * (3.f * t2 - 4.f * t);
  dw[2] = 0.5f * (-3.f * t2 + 2.f * t + 1.f);
  dw[3] = 0.5f * t2;
}

/// The 4x4x4 block around a cell, indices clamped to the grid (edge values repeat), x fastest.
/// Also returns the clamped per-axis indices, for one-sided differences at the border.
template <class T>
inline void Gather64(const T* data, const int dims[3], const index_t inc[3], const int base[3],
  float v[64], int idx[3][4])
{
  index_t off[3][4];
  for (int a = 0; a < 3; ++a)
  {
    for (int i = 0; i < 4; ++i)
    {
      idx[a][i] = std::min(std::max(base[a] - 1 + i, 0), dims[a] - 1);
      off[a][i] = idx[a][i] * inc[a];
    }
  }
  // Away from the grid's x ends with contiguous rows (the rule): rows of 4 in a row.
  const bool contiguous = inc[0] == 1 && idx[0][0] + 3 == idx[0][3];
#if defined(__SSE2__)
  // 8- and 16-bit rows: one load and one 4-wide conversion per row, exact as the scalar
  // conversions (1.5-1.9 % of a head frame, A/B).
  if (contiguous)
  {
    if constexpr (std::is_same<T, std::uint8_t>::value || std::is_same<T, std::uint16_t>::value ||
      std::is_same<T, std::int16_t>::value)
    {
      const __m128i zero = _mm_setzero_si128();
      int n = 0;
      for (int k = 0; k < 4; ++k)
      {
        for (int j = 0; j < 4; ++j, n += 4)
        {
          const T* row = data + off[2][k] + off[1][j] + idx[0][0];
          __m128i x;
          if constexpr (sizeof(T) == 1)
          {
            std::int32_t bytes;
            std::memcpy(&bytes, row, 4);
            x = _mm_unpacklo_epi16(_mm_unpacklo_epi8(_mm_cvtsi32_si128(bytes), zero), zero);
          }
          else
          {
            const __m128i w = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row));
            x = std::is_signed<T>::value ? _mm_srai_epi32(_mm_unpacklo_epi16(w, w), 16) : _mm_unpacklo_epi16(w, zero);
          }
          _mm_storeu_ps(v + n, _mm_cvtepi32_ps(x));
        }
      }
      return;
    }
  }
#endif
  int n = 0;
  for (int k = 0; k < 4; ++k)
  {
    for (int j = 0; j < 4; ++j)
    {
      const index_t oz = off[2][k] + off[1][j];
      if (contiguous)
      {
        const T* row = data + oz + idx[0][0];
        for (int i = 0; i < 4; ++i)
        {
          v[n++] = float(row[i]);
        }
        continue;
      }
      for (int i = 0; i < 4; ++i)
      {
        v[n++] = float(data[oz + off[0][i]]);
      }
    }
  }
}

/// Four floats, one per x offset of a 4x4x4 block's row: with GCC and Clang a vector register
/// (the sums of BSpline are four independent lanes).
#if defined(__GNUC__)
typedef float Lanes4 __attribute__((vector_size(16)));
#else
struct Lanes4
{
  float L[4];
  float& operator[](int i) { return L[i]; }
  float operator[](int i) const { return L[i]; }
};
inline Lanes4 operator*(float a, const Lanes4& b) { return Lanes4{ { a * b[0], a * b[1], a * b[2], a * b[3] } }; }
inline Lanes4 operator*(const Lanes4& a, const Lanes4& b) { return Lanes4{ { a[0] * b[0], a[1] * b[1], a[2] * b[2], a[3] * b[3] } }; }
inline Lanes4 operator+(const Lanes4& a, const Lanes4& b) { return Lanes4{ { a[0] + b[0], a[1] + b[1], a[2] + b[2], a[3] + b[3] } }; }
#endif

AVOL_INLINE float Sum(const Lanes4& a)
{
  return (a[0] + a[1]) + (a[2] + a[3]);
}

/// Cubic B-spline value and gradient (index units) from a 4x4x4 block, separably: the four z
/// slices' rows are combined with the z weights (and, for the gradient, the z derivative's),
/// then the four rows along y, four x lanes at a time; the x weights come last. (Once per row
/// instead of three weighted sums per row and slice: 2.6x fewer instructions.)
inline float BSpline(const float v[64], const float f[3], vec3* gradient)
{
  float wx[4], wy[4], wz[4], dx[4], dy[4], dz[4];
  BSplineWeights(f[0], wx, dx);
  BSplineWeights(f[1], wy, dy);
  BSplineWeights(f[2], wz, dz);
  Lanes4 s[4], sd[4]; // per y row: the z-weighted sum, and the z-derivative-weighted one
  for (int j = 0; j < 4; ++j)
  {
    Lanes4 r[4];
    for (int k = 0; k < 4; ++k)
    {
      std::memcpy(&r[k], v + 16 * k + 4 * j, sizeof(Lanes4));
    }
    s[j] = (wz[0] * r[0] + wz[1] * r[1]) + (wz[2] * r[2] + wz[3] * r[3]);
    if (gradient)
    {
      sd[j] = (dz[0] * r[0] + dz[1] * r[1]) + (dz[2] * r[2] + dz[3] * r[3]);
    }
  }
  const Lanes4 sv = (wy[0] * s[0] + wy[1] * s[1]) + (wy[2] * s[2] + wy[3] * s[3]);
  const Lanes4 lx = { wx[0], wx[1], wx[2], wx[3] };
  if (gradient)
  {
    const Lanes4 ldx = { dx[0], dx[1], dx[2], dx[3] };
    const Lanes4 sy = (dy[0] * s[0] + dy[1] * s[1]) + (dy[2] * s[2] + dy[3] * s[3]);
    const Lanes4 sz = (wy[0] * sd[0] + wy[1] * sd[1]) + (wy[2] * sd[2] + wy[3] * sd[3]);
    *gradient = vec3(Sum(ldx * sv), Sum(lx * sy), Sum(lx * sz));
  }
  return Sum(lx * sv);
}

/// Central differences at the 8 inner corners of a 4x4x4 block (one-sided where the grid
/// ends), trilinearly interpolated: the classical gray-level gradient of Hoehne & Bernstein,
/// evaluated at a subvoxel point.
inline vec3 CentralDifferenceGradient(const float v[64], const int idx[3][4], const float f[3])
{
  auto at = [v](int i, int j, int k) { return v[16 * k + 4 * j + i]; };
  auto inv = [](int a, int b) { return b != a ? 1.f / float(b - a) : 0.f; };
  float g[3][8];
  for (int c = 0; c < 8; ++c)
  {
    const int i = 1 + (c & 1), j = 1 + ((c >> 1) & 1), k = 1 + ((c >> 2) & 1);
    g[0][c] = (at(i + 1, j, k) - at(i - 1, j, k)) * inv(idx[0][i - 1], idx[0][i + 1]);
    g[1][c] = (at(i, j + 1, k) - at(i, j - 1, k)) * inv(idx[1][j - 1], idx[1][j + 1]);
    g[2][c] = (at(i, j, k + 1) - at(i, j, k - 1)) * inv(idx[2][k - 1], idx[2][k + 1]);
  }
  return vec3(Trilinear(g[0], f), Trilinear(g[1], f), Trilinear(g[2], f));
}

} // namespace avol

#endif
