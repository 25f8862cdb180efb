// avolAccuracy.h: the accuracy metrics of Testing/ACCURACY.md, computed from a rendered image
// (RenderToImage's Position/Normal/Label arrays) against a phantom's exact ground truth.
//
// Shared by the accuracy tests (Testing/Cxx) and the accuracy/time benchmark
// (Testing/Benchmarks). Lengths are reported in voxels (the smallest spacing).
//
// @code
//   avol::accuracy::Camera cam = avol::accuracy::CameraOf(renderer, width, height);
//   avol::accuracy::Report r = avol::accuracy::Measure(*scene, cam, image, voxelSize);
//   r.PositionRms, r.NormalMean, r.CoverageError ...
// @endcode
#ifndef avolAccuracy_h
#define avolAccuracy_h

#include "avolPhantom.h"

#include <glm/glm.hpp>
#include <glm/gtc/constants.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <vector>

namespace avol
{
namespace accuracy
{

/// The pixel rays of an image: NDC -> world of the camera at the image's aspect.
struct Camera
{
  glm::dmat4 NdcToWorld{ 1.0 };
  int Width = 0, Height = 0;

  void Ray(int i, int j, glm::dvec3& origin, glm::dvec3& dir, double& length) const
  {
    const double x = 2.0 * (i + 0.5) / Width - 1.0, y = 2.0 * (j + 0.5) / Height - 1.0;
    auto unproject = [this, x, y](double z) {
      const glm::dvec4 h = this->NdcToWorld * glm::dvec4(x, y, z, 1.0);
      return glm::dvec3(h) / h.w;
    };
    origin = unproject(-1.0);
    const glm::dvec3 span = unproject(1.0) - origin;
    length = glm::length(span);
    dir = span / length;
  }
};

/// What the renderer returned, pixel by pixel (bottom row first).
struct Rendered
{
  int Width = 0, Height = 0;
  const double* Position = nullptr; // 3 per pixel
  const float* Normal = nullptr;    // 3 per pixel
  const int* Label = nullptr;       // 0 = no hit
};

struct Report
{
  int TrueHits = 0;           // pixels whose exact ray hits a visible object
  int Hits = 0;               // pixels the renderer hit
  int CoverageErrors = 0;     // hit/miss differs, or the label is wrong
  double PositionRms = 0, PositionP95 = 0, PositionMax = 0; // voxels
  double NormalMean = 0, NormalP95 = 0;                     // degrees
  double MeanSignedDistance = 0;                            // voxels, > 0 outside
  double CoverageError() const { return TrueHits ? 100.0 * CoverageErrors / TrueHits : 0.0; }
};

inline double Percentile(std::vector<double> v, double q)
{
  if (v.empty())
  {
    return 0;
  }
  const std::size_t k = std::min(v.size() - 1, std::size_t(q * (v.size() - 1) + 0.5));
  std::nth_element(v.begin(), v.begin() + k, v.end());
  return v[k];
}

/// Compares a rendering with the exact scene. `visible(label)` says which labels were drawn;
/// `voxel` is the unit of length (the smallest spacing, world units).
inline Report Measure(const phantom::Scene& scene, const Camera& cam, const Rendered& img,
  double voxel, const std::function<bool(int)>& visible)
{
  Report r;
  std::vector<double> pos, ang;
  double signedSum = 0;
  for (int j = 0; j < img.Height; ++j)
  {
    for (int i = 0; i < img.Width; ++i)
    {
      const std::size_t p = std::size_t(j) * img.Width + i;
      glm::dvec3 o, d;
      double len;
      cam.Ray(i, j, o, d, len);
      phantom::Hit truth;
      const bool trueHit = scene.FirstHit(o, d, 0.0, len, visible, truth);
      const int label = img.Label[p];
      r.TrueHits += trueHit;
      r.Hits += label != 0;
      if (trueHit != (label != 0) || (trueHit && truth.label != label))
      {
        ++r.CoverageErrors;
      }
      if (label == 0)
      {
        continue;
      }
      const glm::dvec3 x(img.Position[3 * p], img.Position[3 * p + 1], img.Position[3 * p + 2]);
      const double sd = scene.SignedDistance(x, label) / voxel;
      if (!std::isfinite(sd))
      {
        continue;
      }
      pos.push_back(std::fabs(sd));
      signedSum += sd;
      const glm::dvec3 n(img.Normal[3 * p], img.Normal[3 * p + 1], img.Normal[3 * p + 2]);
      const glm::dvec3 t = scene.Normal(x, label);
      const double c = glm::dot(glm::normalize(n), glm::normalize(t));
      ang.push_back(std::acos(std::min(1.0, std::max(-1.0, c))) * 180.0 / glm::pi<double>());
    }
  }
  if (!pos.empty())
  {
    double s2 = 0, sa = 0;
    for (std::size_t k = 0; k < pos.size(); ++k)
    {
      s2 += pos[k] * pos[k];
      sa += ang[k];
    }
    r.PositionRms = std::sqrt(s2 / pos.size());
    r.PositionMax = *std::max_element(pos.begin(), pos.end());
    r.PositionP95 = Percentile(pos, 0.95);
    r.NormalMean = sa / ang.size();
    r.NormalP95 = Percentile(ang, 0.95);
    r.MeanSignedDistance = signedSum / pos.size();
  }
  return r;
}

inline Report Measure(const phantom::Scene& scene, const Camera& cam, const Rendered& img, double voxel)
{
  return Measure(scene, cam, img, voxel, [](int label) { return label != 0; });
}

} // namespace accuracy
} // namespace avol

#endif
