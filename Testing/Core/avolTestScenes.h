// avolTestScenes.h: small scenes for the core unit tests, built without VTK.
//
// Everything is in index space (IndexToWorld = identity) so a test can state exact positions.
#ifndef avolTestScenes_h
#define avolTestScenes_h

#include "avolRayCaster.h"

#include <glm/gtc/matrix_transform.hpp>

#include <cmath>
#include <functional>
#include <vector>

namespace avol
{
namespace test
{

/// A volume owned by the test: gray values of type T and labels of type L.
template <class T, class L = std::uint8_t>
struct Volume
{
  int Dims[3];
  std::vector<T> Gray;
  std::vector<L> Labels;

  Volume(int nx, int ny, int nz)
    : Dims{ nx, ny, nz }
    , Gray(std::size_t(nx) * ny * nz)
    , Labels(std::size_t(nx) * ny * nz)
  {
  }
  std::size_t Index(int i, int j, int k) const { return (std::size_t(k) * Dims[1] + j) * Dims[0] + i; }

  /// Fills gray values from f(i, j, k) and labels from l(i, j, k).
  void Fill(const std::function<double(double, double, double)>& f,
    const std::function<int(int, int, int)>& l)
  {
    for (int k = 0; k < Dims[2]; ++k)
      for (int j = 0; j < Dims[1]; ++j)
        for (int i = 0; i < Dims[0]; ++i)
        {
          Gray[Index(i, j, k)] = T(f(i, j, k));
          Labels[Index(i, j, k)] = L(l(i, j, k));
        }
  }
};

template <class T>
constexpr ScalarType TypeOf();
template <>
constexpr ScalarType TypeOf<std::uint8_t>() { return ScalarType::UInt8; }
template <>
constexpr ScalarType TypeOf<std::int16_t>() { return ScalarType::Int16; }
template <>
constexpr ScalarType TypeOf<std::uint16_t>() { return ScalarType::UInt16; }
template <>
constexpr ScalarType TypeOf<float>() { return ScalarType::Float32; }

template <class L>
constexpr LabelType LabelTypeOf();
template <>
constexpr LabelType LabelTypeOf<std::uint8_t>() { return LabelType::UInt8; }
template <>
constexpr LabelType LabelTypeOf<std::uint16_t>() { return LabelType::UInt16; }
template <>
constexpr LabelType LabelTypeOf<std::int16_t>() { return LabelType::Int16; }
template <>
constexpr LabelType LabelTypeOf<std::int32_t>() { return LabelType::Int32; }

/// A frame looking at the volume with a parallel camera from `eye` toward `target`, covering
/// halfWidth x halfHeight index units, width x height pixels.
template <class T, class L>
Frame MakeFrame(const Volume<T, L>& v, dvec3 eye, dvec3 target, dvec3 up, double halfWidth,
  double halfHeight, int width, int height)
{
  Frame f;
  VolumeView& g = f.Gray[0];
  g.Data = v.Gray.data();
  g.Type = TypeOf<T>();
  for (int a = 0; a < 3; ++a)
  {
    g.Dims[a] = v.Dims[a];
  }
  g.Inc[0] = 1;
  g.Inc[1] = v.Dims[0];
  g.Inc[2] = index_t(v.Dims[0]) * v.Dims[1];
  double lo = 1e300, hi = -1e300;
  for (T x : v.Gray)
  {
    if (std::isfinite(double(x)))
    {
      lo = std::min(lo, double(x));
      hi = std::max(hi, double(x));
    }
  }
  g.Range[0] = lo;
  g.Range[1] = hi;
  LabelView& lv = f.Labels;
  lv.Data = v.Labels.data();
  lv.Type = LabelTypeOf<L>();
  for (int a = 0; a < 3; ++a)
  {
    lv.Dims[a] = v.Dims[a];
    lv.Inc[a] = g.Inc[a];
  }
  std::int64_t llo = INT64_MAX, lhi = INT64_MIN;
  for (L x : v.Labels)
  {
    llo = std::min<std::int64_t>(llo, x);
    lhi = std::max<std::int64_t>(lhi, x);
  }
  lv.Range[0] = llo;
  lv.Range[1] = lhi;
  const double dist = glm::length(target - eye);
  const dmat4 view = glm::lookAt(eye, target, up);
  const dmat4 proj = glm::ortho(-halfWidth, halfWidth, -halfHeight, halfHeight, 0.0, 2.0 * dist);
  f.Camera.WorldToNdc = proj * view;
  f.Camera.NdcToWorld = glm::inverse(f.Camera.WorldToNdc);
  f.Camera.Parallel = true;
  f.Camera.Position = eye;
  f.Width = width;
  f.Height = height;
  LightDesc headlight;
  headlight.Direction = glm::normalize(eye - target);
  f.Lights.push_back(headlight);
  f.Settings.SampleDistance = 0.5;
  return f;
}

/// Every output of a rendered frame.
struct Image
{
  int Width = 0, Height = 0;
  std::vector<unsigned char> Color;
  std::vector<double> Position;
  std::vector<float> Normal;
  std::vector<std::int32_t> Label;
  std::vector<float> Depth;
  Statistics Stats;

  Buffers Bind(int w, int h)
  {
    Width = w;
    Height = h;
    const std::size_t n = std::size_t(w) * h;
    Color.assign(4 * n, 0);
    Position.assign(3 * n, 0);
    Normal.assign(3 * n, 0);
    Label.assign(n, 0);
    Depth.assign(n, 1);
    Buffers b;
    b.Color = Color.data();
    b.Position = Position.data();
    b.Normal = Normal.data();
    b.Label = Label.data();
    b.Depth = Depth.data();
    return b;
  }
};

/// Renders a prepared caster in tiles of `tile` pixels, visiting the tiles in `reverse` order
/// if asked (the image must not depend on either).
inline Image Render(const RayCaster& rc, int tile = 16, bool reverse = false)
{
  Image img;
  const Frame& f = rc.GetFrame();
  const Buffers b = img.Bind(f.Width, f.Height);
  std::vector<Tile> tiles;
  for (int y = 0; y < f.Height; y += tile)
    for (int x = 0; x < f.Width; x += tile)
      tiles.push_back(Tile{ x, y, x + tile, y + tile });
  if (reverse)
  {
    std::reverse(tiles.begin(), tiles.end());
  }
  for (const Tile& t : tiles)
  {
    rc.RenderTile(t, b, img.Stats);
  }
  return img;
}

} // namespace test
} // namespace avol

#endif
