// Unit tests of avol::phantom: shapes, ground truth (distance, normal, rays) and voxelization.
#include "avolPhantom.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <random>
#include <set>

using namespace avol;
using namespace avol::phantom;

namespace
{
constexpr double kPi = 3.14159265358979323846;
constexpr double kFar = 1e30;

void ExpectVecNear(dvec3 a, dvec3 b, double tol)
{
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

Scene OneShape(const Shape& s)
{
  Scene scene;
  scene.Add(s);
  return scene;
}

// A grid of n^3 voxels, isotropic unless told, whose index centre sits at `centre`.
Grid GridAround(dvec3 centre, int n, dvec3 spacing = dvec3(1.0), dmat3 direction = dmat3(1.0))
{
  Grid g;
  g.dims = { { n, n, n } };
  g.spacing = spacing;
  g.direction = direction;
  g.origin = centre - direction * (spacing * dvec3(0.5 * (n - 1)));
  return g;
}

// Sum of gray values (float64) times the voxel volume: the partial-volume measure of the scene.
double MeasuredVolume(const Scene& scene, const Grid& grid, int supersampling)
{
  const Extent e = grid.WholeExtent();
  std::vector<double> gray(ExtentSize(e));
  VoxelizeOptions options;
  options.supersampling = supersampling;
  VoxelBuffers buffers;
  buffers.grayType = ScalarType::Float64;
  buffers.gray = gray.data();
  EXPECT_EQ(Voxelize(scene, grid, e, options, buffers), VoxelizeStatus::Ok);
  double sum = 0.0;
  for (double v : gray)
  {
    sum += v;
  }
  return sum * grid.VoxelVolume();
}

std::vector<double> VoxelizeToDouble(const Scene& scene,
  const Grid& grid,
  const Extent& e,
  const VoxelizeOptions& options,
  std::vector<std::uint16_t>* labels = nullptr)
{
  std::vector<double> gray(ExtentSize(e));
  VoxelBuffers buffers;
  buffers.grayType = ScalarType::Float64;
  buffers.gray = gray.data();
  if (labels)
  {
    labels->assign(ExtentSize(e), 0);
    buffers.labelType = ScalarType::UInt16;
    buffers.labels = labels->data();
  }
  EXPECT_EQ(Voxelize(scene, grid, e, options, buffers), VoxelizeStatus::Ok);
  return gray;
}
} // namespace

// ---- Partial-volume coverage
// ---------------------------------------------------------------------

TEST(PhantomCoverage, SphereVolumeIsotropic)
{
  for (double r : { 4.0, 5.5, 8.0, 11.3, 16.0 })
  {
    const dvec3 c(0.31, -0.17, 0.43);
    const Scene scene = OneShape(MakeSphere(1, 1.0, c, r));
    const Grid grid = GridAround(dvec3(0.0), static_cast<int>(2 * r) + 6);
    const double exact = 4.0 / 3.0 * kPi * r * r * r;
    EXPECT_NEAR(MeasuredVolume(scene, grid, 4) / exact, 1.0, 0.005) << "R = " << r;
  }
}

TEST(PhantomCoverage, SphereVolumeAnisotropicWithDirection)
{
  const dmat3 rotation = RotationXYZDegrees(dvec3(20.0, -35.0, 50.0));
  for (double r : { 4.0, 7.0, 16.0 })
  {
    const dvec3 spacing(0.8, 1.0, 1.3);
    const Scene scene = OneShape(MakeSphere(3, 1.0, dvec3(5.0, -2.0, 1.0), r));
    for (const dmat3& direction : { dmat3(1.0), rotation })
    {
      const Grid grid =
        GridAround(dvec3(5.0, -2.0, 1.0), static_cast<int>(2 * r / 0.8) + 6, spacing, direction);
      const double exact = 4.0 / 3.0 * kPi * r * r * r;
      EXPECT_NEAR(MeasuredVolume(scene, grid, 4) / exact, 1.0, 0.005) << "R = " << r;
    }
  }
}

TEST(PhantomCoverage, HalfCoveredVoxelIsExactlyHalf)
{
  // A box face through the centres of voxel column i = 10: those voxels are cut in half.
  Grid grid;
  grid.dims = { { 20, 8, 8 } };
  const Scene scene =
    OneShape(MakeBox(1, 200.0, dvec3(0.0, 3.5, 3.5), dvec3(10.0, 100.0, 100.0), dmat3(1.0)));
  VoxelizeOptions options;
  std::vector<std::uint16_t> labels;
  const std::vector<double> gray =
    VoxelizeToDouble(scene, grid, grid.WholeExtent(), options, &labels);
  const std::size_t row = 4 * 20 + 4 * 20 * 8;
  EXPECT_DOUBLE_EQ(gray[row + 9], 200.0);
  EXPECT_DOUBLE_EQ(gray[row + 10], 100.0);
  EXPECT_DOUBLE_EQ(gray[row + 11], 0.0);
  EXPECT_EQ(labels[row + 9], 1);
  EXPECT_EQ(labels[row + 11], 0);
}

TEST(PhantomCoverage, LabelsAreTheShapeAtTheVoxelCentre)
{
  Scene scene;
  scene.Add(MakeEllipsoid(1,
    50.0,
    dvec3(10.2, 9.7, 10.1),
    dvec3(7.0, 4.0, 3.0),
    RotationXYZDegrees(dvec3(10.0, 20.0, 30.0))));
  scene.Add(MakeTorus(2, 120.0, dvec3(10.0, 10.0, 10.0), dvec3(1.0, 1.0, 0.0), 5.0, 1.5));
  scene.Add(MakeSphere(7, 220.0, dvec3(12.0, 11.0, 9.0), 2.2));
  const Grid grid =
    GridAround(dvec3(10.0), 22, dvec3(1.0, 0.9, 1.1), RotationXYZDegrees(dvec3(0.0, 0.0, 15.0)));
  std::vector<std::uint16_t> labels;
  VoxelizeOptions options;
  const std::vector<double> gray =
    VoxelizeToDouble(scene, grid, grid.WholeExtent(), options, &labels);
  std::size_t index = 0;
  for (int k = 0; k < 22; ++k)
  {
    for (int j = 0; j < 22; ++j)
    {
      for (int i = 0; i < 22; ++i, ++index)
      {
        const dvec3 p = grid.IndexToPhysical(dvec3(i, j, k));
        ASSERT_EQ(labels[index], scene.LabelAt(p));
        EXPECT_GE(gray[index], 0.0);
        EXPECT_LE(gray[index], 220.0);
        // Far from every boundary the voxel is uniform.
        bool far = true;
        for (const Shape& s : scene.Shapes())
        {
          far = far && std::abs(ShapeSignedDistance(s, p)) > 1.0;
        }
        if (far)
        {
          EXPECT_DOUBLE_EQ(gray[index], scene.LevelAt(p));
        }
      }
    }
  }
}

// ---- Rays ------------------------------------------------------------------------------------

TEST(PhantomRay, SphereAlongAxis)
{
  const Scene scene = OneShape(MakeSphere(4, 1.0, dvec3(0.0), 2.0));
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 8.0, 1e-12);
  EXPECT_EQ(hit.label, 4);
  EXPECT_EQ(hit.shape, 0);
  EXPECT_FALSE(hit.startedInside);
  ExpectVecNear(hit.point, dvec3(-2, 0, 0), 1e-12);
  ExpectVecNear(hit.normal, dvec3(-1, 0, 0), 1e-12);
}

TEST(PhantomRay, SphereOblique)
{
  const Scene scene = OneShape(MakeSphere(1, 1.0, dvec3(1.0, 2.0, 3.0), 2.0));
  // Offset 1 from the centre line: enters at x = -sqrt(3) relative to the centre.
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(dvec3(-9.0, 3.0, 3.0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 10.0 - std::sqrt(3.0), 1e-12);
  ExpectVecNear(hit.normal, dvec3(-std::sqrt(3.0) / 2.0, 0.5, 0.0), 1e-12);
  // A diagonal ray through the centre from (c - 10 u): t = 10 - r.
  const dvec3 u = glm::normalize(dvec3(1.0, -2.0, 0.5));
  ASSERT_TRUE(scene.FirstHit(dvec3(1.0, 2.0, 3.0) - 10.0 * u, u, 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 8.0, 1e-12);
  ExpectVecNear(hit.normal, -u, 1e-12);
}

TEST(PhantomRay, SphereGrazingAndMiss)
{
  const Scene scene = OneShape(MakeSphere(1, 1.0, dvec3(0.0), 2.0));
  Hit hit;
  const double y = 2.0 - 1e-9; // 1e-9 inside the silhouette
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, y, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 10.0 - std::sqrt(4.0 - y * y), 1e-9);
  EXPECT_FALSE(scene.FirstHit(dvec3(-10, 2.0 + 1e-9, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_FALSE(scene.FirstHit(dvec3(-10, 5, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  // Pointing away, and tmax short of the sphere.
  EXPECT_FALSE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(-1, 0, 0), 0.0, kFar, hit));
  EXPECT_FALSE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, 7.9, hit));
  // tmin beyond the entry: starts inside.
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(1, 0, 0), 9.0, kFar, hit));
  EXPECT_TRUE(hit.startedInside);
  EXPECT_DOUBLE_EQ(hit.t, 9.0);
}

TEST(PhantomRay, OriginInside)
{
  const Scene scene = OneShape(MakeSphere(2, 1.0, dvec3(0.0), 2.0));
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(dvec3(0.5, 0, 0), dvec3(0, 1, 0), 0.0, kFar, hit));
  EXPECT_TRUE(hit.startedInside);
  EXPECT_EQ(hit.t, 0.0);
  EXPECT_EQ(hit.label, 2);
  // The normal is that of the closest surface point.
  ExpectVecNear(hit.normal, dvec3(1, 0, 0), 1e-12);
}

TEST(PhantomRay, NestedShells)
{
  Scene scene;
  scene.Add(MakeSphere(1, 100.0, dvec3(0.0), 3.0));
  scene.Add(MakeSphere(2, 200.0, dvec3(0.0), 2.0));
  scene.Add(MakeSphere(3, 300.0, dvec3(0.0), 1.0));
  const std::vector<RaySegment> segments =
    scene.Segments(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, 20.0);
  const int labels[] = { 0, 1, 2, 3, 2, 1, 0 };
  const double cuts[] = { 0, 7, 8, 9, 11, 12, 13, 20 };
  ASSERT_EQ(segments.size(), 7u);
  for (int i = 0; i < 7; ++i)
  {
    EXPECT_EQ(segments[i].label, labels[i]);
    EXPECT_NEAR(segments[i].t0, cuts[i], 1e-12);
    EXPECT_NEAR(segments[i].t1, cuts[i + 1], 1e-12);
  }
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 7.0, 1e-12);
  EXPECT_EQ(hit.label, 1);
  const auto only = [](int wanted) { return [wanted](int label) { return label == wanted; }; };
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, kFar, only(3), hit));
  EXPECT_NEAR(hit.t, 9.0, 1e-12);
  EXPECT_EQ(hit.shape, 2);
  ExpectVecNear(hit.normal, dvec3(-1, 0, 0), 1e-12);
  // From the centre outwards, label 1 is entered through the inner surface of its shell:
  // the region's outward normal points back to the centre.
  ASSERT_TRUE(scene.FirstHit(dvec3(0, 0, 0), dvec3(1, 0, 0), 0.0, kFar, only(1), hit));
  EXPECT_NEAR(hit.t, 2.0, 1e-12);
  EXPECT_FALSE(hit.startedInside);
  ExpectVecNear(hit.normal, dvec3(-1, 0, 0), 1e-12);
}

TEST(PhantomRay, Box)
{
  // Half sizes (1, 2, 3) turned 90 degrees about z: its world x half size is 2.
  const Scene turned = OneShape(
    MakeBox(1, 1.0, dvec3(0.0), dvec3(1.0, 2.0, 3.0), RotationXYZDegrees(dvec3(0, 0, 90))));
  Hit hit;
  ASSERT_TRUE(turned.FirstHit(dvec3(-10, 0.5, 0.5), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 8.0, 1e-12);
  ExpectVecNear(hit.normal, dvec3(-1, 0, 0), 1e-12);
  // A unit cube turned 45 degrees about z is a diamond with vertices at +-sqrt(2): the ray at
  // y = 0.5 meets the edge -x + y = sqrt(2).
  const Scene diamond =
    OneShape(MakeBox(1, 1.0, dvec3(0.0), dvec3(1.0), RotationXYZDegrees(dvec3(0, 0, 45))));
  ASSERT_TRUE(diamond.FirstHit(dvec3(-10, 0.5, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 10.0 + 0.5 - std::sqrt(2.0), 1e-12);
  ExpectVecNear(hit.normal, dvec3(-1, 1, 0) / std::sqrt(2.0), 1e-12);
  EXPECT_FALSE(diamond.FirstHit(dvec3(-10, 1.5, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
}

TEST(PhantomRay, HalfSpaceObliquePlane)
{
  const dvec3 n = glm::normalize(dvec3(1.0, 2.0, 3.0));
  const Scene scene = OneShape(MakeHalfSpace(5, 1.0, dvec3(1.0, 1.0, 1.0), n));
  Hit hit;
  // From the outside along -n: the plane is at distance dot(o - p0, n).
  const dvec3 o =
    dvec3(1.0, 1.0, 1.0) + 4.0 * n + dvec3(2.0, -1.0, 0.0) - glm::dot(dvec3(2.0, -1.0, 0.0), n) * n;
  ASSERT_TRUE(scene.FirstHit(o, -n, 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 4.0, 1e-12);
  ExpectVecNear(hit.normal, n, 1e-12);
  EXPECT_FALSE(scene.FirstHit(o, n, 0.0, kFar, hit));
  EXPECT_NEAR(scene.SignedDistance(o, 5), 4.0, 1e-12);
}

TEST(PhantomRay, TorusAlongAxisAndThroughHole)
{
  const Scene scene = OneShape(MakeTorus(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 3.0, 1.0));
  Hit hit;
  // Along the axis direction through the tube's core circle: meets z = -1.
  ASSERT_TRUE(scene.FirstHit(dvec3(3, 0, -10), dvec3(0, 0, 1), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 9.0, 1e-11);
  ExpectVecNear(hit.normal, dvec3(0, 0, -1), 1e-9);
  // Through the hole along the axis: miss.
  EXPECT_FALSE(scene.FirstHit(dvec3(0, 0, -10), dvec3(0, 0, 1), 0.0, kFar, hit));
  // Along a diameter: in at 6, out at 8, in at 12, out at 14.
  const std::vector<RaySegment> s = scene.Segments(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, 20.0);
  ASSERT_EQ(s.size(), 5u);
  const double cuts[] = { 0, 6, 8, 12, 14, 20 };
  for (int i = 0; i < 5; ++i)
  {
    EXPECT_EQ(s[i].label, i % 2);
    EXPECT_NEAR(s[i].t0, cuts[i], 1e-10);
    EXPECT_NEAR(s[i].t1, cuts[i + 1], 1e-10);
  }
  // An oblique line at height z: crossing where (|x| - 3)^2 + z^2 = 1.
  const double z = 0.6;
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, z), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 10.0 - 3.0 - std::sqrt(1.0 - z * z), 1e-10);
}

TEST(PhantomRay, TorusTiltedAxis)
{
  const dvec3 axis = glm::normalize(dvec3(0.0, 1.0, 1.0));
  const dvec3 c(1.0, 2.0, -1.0);
  const Scene scene = OneShape(MakeTorus(1, 1.0, c, axis, 4.0, 1.5));
  // Parallel to the axis through a point of the core circle (c + R x, x perpendicular).
  const dvec3 x(1.0, 0.0, 0.0);
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(c + 4.0 * x - 10.0 * axis, axis, 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 10.0 - 1.5, 1e-10);
  ExpectVecNear(hit.normal, -axis, 1e-9);
}

TEST(PhantomRay, GrazingTorusAndHelixNotMissed)
{
  // Outer equator of the torus has radius 4: a ray 1e-9 inside it must hit.
  const Scene torus = OneShape(MakeTorus(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 3.0, 1.0));
  Hit hit;
  EXPECT_TRUE(torus.FirstHit(dvec3(4.0 - 1e-9, -10, 0), dvec3(0, 1, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 10.0, 1e-4);
  EXPECT_FALSE(torus.FirstHit(dvec3(4.0 + 1e-9, -10, 0), dvec3(0, 1, 0), 0.0, kFar, hit));
  // Top of the tube (z = 1) touched from above by a ray 1e-9 below it.
  EXPECT_TRUE(torus.FirstHit(dvec3(-10, 3.0, 1.0 - 1e-9), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_FALSE(torus.FirstHit(dvec3(-10, 3.0, 1.0 + 1e-9), dvec3(1, 0, 0), 0.0, kFar, hit));

  // Random rays moved sideways so that they dip exactly 1e-9 into a torus or a thin helix tube
  // (radius 0.5): the point of the ray closest to the surface is pushed along the surface normal
  // to signed distance -1e-9. Every one must hit, close to that point.
  const std::vector<Shape> shapes = {
    MakeTorus(1, 1.0, dvec3(0.1, 0.2, 0.3), glm::normalize(dvec3(0.3, 0.1, 1.0)), 3.0, 1.0),
    MakeHelixTube(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 5.0, 4.0, 2.0, 0.5),
  };
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const Shape& shape : shapes)
  {
    const Scene scene = OneShape(shape);
    int tested = 0;
    for (int ray = 0; ray < 40; ++ray)
    {
      const dvec3 dir = glm::normalize(dvec3(uni(rng), uni(rng), uni(rng)));
      const dvec3 o = dvec3(4.0 * uni(rng), 4.0 * uni(rng), 2.0 * uni(rng)) - 15.0 * dir;
      // Closest approach: coarse scan, then golden section.
      double bestT = 0.0;
      double best = 1e30;
      for (double t = 0.0; t < 30.0; t += 1e-3)
      {
        const double d = ShapeSignedDistance(shape, o + t * dir);
        if (d < best)
        {
          best = d;
          bestT = t;
        }
      }
      if (best < 0.01 || best > 1.0)
      {
        continue; // keep rays that pass outside, nearby, with a clean minimum
      }
      double lo = bestT - 1e-3, hi = bestT + 1e-3;
      const double g = 0.5 * (std::sqrt(5.0) - 1.0);
      for (int it = 0; it < 200 && hi - lo > 1e-13; ++it)
      {
        const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
        if (ShapeSignedDistance(shape, o + a * dir) < ShapeSignedDistance(shape, o + b * dir))
        {
          hi = b;
        }
        else
        {
          lo = a;
        }
      }
      const double tStar = 0.5 * (lo + hi);
      const dvec3 pStar = o + tStar * dir;
      const double m = ShapeSignedDistance(shape, pStar);
      const dvec3 n = ShapeNormal(shape, pStar);
      const dvec3 moved = o - (m + 1e-9) * n;
      ASSERT_NEAR(ShapeSignedDistance(shape, moved + tStar * dir), -1e-9, 1e-12);
      ASSERT_TRUE(scene.FirstHit(moved, dir, 0.0, kFar, hit)) << "ray " << ray;
      EXPECT_NEAR(hit.t, tStar, 1e-3);
      ++tested;
    }
    EXPECT_GT(tested, 5);
  }
}

TEST(PhantomRay, HelixTube)
{
  // Curve c(s) = (5 cos s, 5 sin s, b s - 4), b = 4 / 2pi, s in [0, 4 pi]: it passes (-5, 0, -2)
  // at s = pi with tangent (0, -5, b), perpendicular to the x axis, so the ray along x at
  // height -2 enters the tube at x = -5.5 with normal -x and leaves at x = -4.5.
  const Scene scene =
    OneShape(MakeHelixTube(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 5.0, 4.0, 2.0, 0.5));
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, -2), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 4.5, 1e-10);
  ExpectVecNear(hit.normal, dvec3(-1, 0, 0), 1e-8);
  const std::vector<RaySegment> s = scene.Segments(dvec3(-10, 0, -2), dvec3(1, 0, 0), 0.0, 20.0);
  ASSERT_EQ(s.size(), 3u);
  EXPECT_NEAR(s[1].t1, 5.5, 1e-10);
  // Down the axis: inside the helix, never touching the tube.
  EXPECT_FALSE(scene.FirstHit(dvec3(0, 0, -20), dvec3(0, 0, 1), 0.0, kFar, hit));
  // Centred helix: the end caps are round, the tube ends at s = 0 at (5, 0, -4).
  ASSERT_TRUE(scene.FirstHit(dvec3(5, 0, -10), dvec3(0, 0, 1), 0.0, kFar, hit));
  EXPECT_LT(std::abs(scene.SignedDistance(hit.point, 1)), 1e-9);
}

// Dense sampling along random rays must agree with the reported crossings: every cut lies on a
// surface, every sample inside an interval is inside the shape and vice versa.
TEST(PhantomRay, TorusAndHelixIntervalsMatchDenseSampling)
{
  const std::vector<Shape> shapes = {
    MakeTorus(1, 1.0, dvec3(0.3, -0.2, 0.1), glm::normalize(dvec3(0.2, 0.5, 1.0)), 6.0, 1.7),
    MakeHelixTube(
      1, 1.0, dvec3(0.1, 0.2, -0.3), glm::normalize(dvec3(0.3, -0.1, 1.0)), 5.0, 3.5, 2.5, 0.5),
  };
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uni(-1.0, 1.0);
  for (const Shape& shape : shapes)
  {
    int hits = 0;
    for (int ray = 0; ray < 60; ++ray)
    {
      const dvec3 target(4.0 * uni(rng), 4.0 * uni(rng), 4.0 * uni(rng));
      const dvec3 dir = glm::normalize(dvec3(uni(rng), uni(rng), uni(rng)));
      const dvec3 o = target - 15.0 * dir;
      const std::vector<Interval> in = ShapeRayIntervals(shape, o, dir, 0.0, 30.0);
      hits += in.empty() ? 0 : 1;
      for (const Interval& i : in)
      {
        EXPECT_LT(std::abs(ShapeSignedDistance(shape, o + i.t0 * dir)), 1e-9);
        EXPECT_LT(std::abs(ShapeSignedDistance(shape, o + i.t1 * dir)), 1e-9);
      }
      for (double t = 0.0005; t < 30.0; t += 0.001)
      {
        bool inInterval = false;
        for (const Interval& i : in)
        {
          inInterval = inInterval || (t > i.t0 && t < i.t1);
        }
        ASSERT_EQ(inInterval, ShapeContains(shape, o + t * dir)) << "ray " << ray << " t " << t;
      }
    }
    EXPECT_GT(hits, 10);
  }
}

TEST(PhantomRay, EllipsoidRotated)
{
  // Radii (3, 2, 1) turned 90 degrees about z: its world x semi-axis is 2.
  const Shape e =
    MakeEllipsoid(1, 1.0, dvec3(0.0), dvec3(3.0, 2.0, 1.0), RotationXYZDegrees(dvec3(0, 0, 90)));
  const Scene scene = OneShape(e);
  Hit hit;
  ASSERT_TRUE(scene.FirstHit(dvec3(-10, 0, 0), dvec3(1, 0, 0), 0.0, kFar, hit));
  EXPECT_NEAR(hit.t, 8.0, 1e-12);
  ExpectVecNear(hit.normal, dvec3(-1, 0, 0), 1e-12);
  // Oblique: the hit is on the surface and the normal is the normalized implicit gradient.
  const dvec3 dir = glm::normalize(dvec3(8.0, 2.3, 0.7));
  ASSERT_TRUE(scene.FirstHit(dvec3(-8, -2, -1), dir, 0.0, kFar, hit));
  const dvec3 q = glm::transpose(e.rotation) * hit.point;
  EXPECT_NEAR(glm::dot(q / e.radii, q / e.radii), 1.0, 1e-12);
  ExpectVecNear(hit.normal, e.rotation * glm::normalize(q / (e.radii * e.radii)), 1e-9);
}

// ---- Signed distance and normals ---------------------------------------------------------------

TEST(PhantomDistance, SphereBoxTorusHelixKnownPoints)
{
  const Shape sphere = MakeSphere(1, 1.0, dvec3(1, 1, 1), 2.0);
  EXPECT_NEAR(ShapeSignedDistance(sphere, dvec3(4, 1, 1)), 1.0, 1e-15);
  EXPECT_NEAR(ShapeSignedDistance(sphere, dvec3(1, 1, 1)), -2.0, 1e-15);
  ExpectVecNear(ShapeNormal(sphere, dvec3(1, 5, 1)), dvec3(0, 1, 0), 1e-15);

  const Shape box = MakeBox(1, 1.0, dvec3(0.0), dvec3(1.0, 2.0, 3.0), dmat3(1.0));
  EXPECT_NEAR(ShapeSignedDistance(box, dvec3(4, 6, 3)), std::sqrt(9.0 + 16.0), 1e-14);
  EXPECT_NEAR(ShapeSignedDistance(box, dvec3(0.5, 0, 0)), -0.5, 1e-15);
  ExpectVecNear(ShapeNormal(box, dvec3(0.5, 0, 0)), dvec3(1, 0, 0), 1e-15);
  ExpectVecNear(ShapeNormal(box, dvec3(0, 0, -2.9)), dvec3(0, 0, -1), 1e-15);

  const Shape torus = MakeTorus(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 3.0, 1.0);
  EXPECT_NEAR(ShapeSignedDistance(torus, dvec3(0, 0, 0)), 2.0, 1e-15);
  EXPECT_NEAR(ShapeSignedDistance(torus, dvec3(0, 3, 0)), -1.0, 1e-15);
  EXPECT_NEAR(ShapeSignedDistance(torus, dvec3(0, 3, 4)), 3.0, 1e-15);
  ExpectVecNear(ShapeNormal(torus, dvec3(0, 3, 4)), dvec3(0, 0, 1), 1e-15);
  ExpectVecNear(ShapeNormal(torus, dvec3(0, 1, 0)), dvec3(0, -1, 0), 1e-15);

  // Helix of radius 5, pitch 4, 2 turns, centred: it passes (5, 0, 0) at s = 2 pi.
  const Shape helix = MakeHelixTube(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 5.0, 4.0, 2.0, 0.5);
  EXPECT_NEAR(ShapeSignedDistance(helix, dvec3(0, 0, 0)), 4.5, 1e-12);
  EXPECT_NEAR(ShapeSignedDistance(helix, dvec3(5, 0, 0)), -0.5, 1e-12);
  EXPECT_NEAR(ShapeSignedDistance(helix, dvec3(5.3, 0, 0)), -0.2, 1e-12);
  EXPECT_NEAR(ShapeSignedDistance(helix, dvec3(7, 0, 0)), 1.5, 1e-12);
  ExpectVecNear(ShapeNormal(helix, dvec3(7, 0, 0)), dvec3(1, 0, 0), 1e-9);
  // Beyond the end cap at s = 0, point (5, 0, -4): straight below it.
  EXPECT_NEAR(ShapeSignedDistance(helix, dvec3(5, 0, -7)), 2.5, 1e-9);
}

// The ellipsoid's distance is exact: p - d n lies on the surface with normal n, and no point of
// a dense surface sampling is closer.
TEST(PhantomDistance, EllipsoidIsExact)
{
  const Shape e = MakeEllipsoid(1,
    1.0,
    dvec3(0.5, -0.3, 0.2),
    dvec3(6.0, 3.5, 2.0),
    RotationXYZDegrees(dvec3(30.0, 45.0, 60.0)));
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uni(-9.0, 9.0);
  for (int i = 0; i < 200; ++i)
  {
    const dvec3 p(uni(rng), uni(rng), uni(rng));
    const double d = ShapeSignedDistance(e, p);
    const dvec3 n = ShapeNormal(e, p);
    const dvec3 foot = p - d * n;
    const dvec3 q = glm::transpose(e.rotation) * (foot - e.center);
    EXPECT_NEAR(glm::dot(q / e.radii, q / e.radii), 1.0, 1e-9);
    ExpectVecNear(ShapeNormal(e, foot), n, 1e-7);
    EXPECT_EQ(d < 0.0, ShapeContains(e, p));
    if (i < 20)
    {
      double brute = 1e30;
      for (double th = 0.0; th <= kPi; th += kPi / 400.0)
      {
        for (double ph = 0.0; ph < 2.0 * kPi; ph += kPi / 400.0)
        {
          const dvec3 s = e.center +
            e.rotation *
              (e.radii *
                dvec3(std::sin(th) * std::cos(ph), std::sin(th) * std::sin(ph), std::cos(th)));
          brute = std::min(brute, glm::length(p - s));
        }
      }
      EXPECT_LE(std::abs(d), brute + 1e-12);
      EXPECT_NEAR(std::abs(d), brute, 0.03);
    }
  }
  // Centre: the nearest surface point is at the end of the smallest semi-axis.
  EXPECT_NEAR(ShapeSignedDistance(e, e.center), -2.0, 1e-12);
}

TEST(PhantomDistance, HelixMatchesBruteForce)
{
  const Shape h = MakeHelixTube(
    1, 1.0, dvec3(0.2, 0.1, -0.3), glm::normalize(dvec3(0.1, 0.2, 1.0)), 4.0, 2.5, 3.0, 0.6);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uni(-7.0, 7.0);
  const double b = h.pitch / (2.0 * kPi);
  const double length = 2.0 * kPi * h.turns;
  for (int i = 0; i < 100; ++i)
  {
    const dvec3 p(uni(rng), uni(rng), uni(rng));
    double brute = 1e30;
    for (int step = 0; step <= 200000; ++step)
    {
      const double s = length * step / 200000.0; // ends included
      const dvec3 c(4.0 * std::cos(s), 4.0 * std::sin(s), b * s - 0.5 * h.pitch * h.turns);
      brute = std::min(brute, glm::length(p - (h.center + h.rotation * c)));
    }
    EXPECT_NEAR(ShapeSignedDistance(h, p), brute - 0.6, 1e-6);
  }
}

TEST(PhantomDistance, RegionsOfNestedShells)
{
  Scene scene;
  scene.Add(MakeSphere(1, 100.0, dvec3(0.0), 3.0));
  scene.Add(MakeSphere(2, 200.0, dvec3(0.0), 2.0));
  scene.Add(MakeSphere(3, 300.0, dvec3(0.0), 1.0));
  const dvec3 p(2.5, 0, 0);
  EXPECT_EQ(scene.LabelAt(p), 1);
  EXPECT_DOUBLE_EQ(scene.LevelAt(p), 100.0);
  EXPECT_NEAR(scene.SignedDistance(p, 1), -0.5, 1e-15);
  EXPECT_NEAR(scene.SignedDistance(p, 2), 0.5, 1e-15);
  EXPECT_NEAR(scene.SignedDistance(p, 3), 1.5, 1e-15);
  EXPECT_NEAR(scene.SignedDistance(p, 0), 0.5, 1e-15);
  EXPECT_NEAR(scene.SignedDistance(dvec3(0, 1.8, 0), 1), 0.2, 1e-15);
  ExpectVecNear(scene.Normal(dvec3(0, 1.8, 0), 1), dvec3(0, -1, 0), 1e-15);
  ExpectVecNear(scene.Normal(dvec3(0, 2.9, 0), 1), dvec3(0, 1, 0), 1e-15);
  ExpectVecNear(scene.Normal(dvec3(0, 5, 0), 0), dvec3(0, -1, 0), 1e-15);
  EXPECT_EQ(scene.SignedDistance(p, 9), std::numeric_limits<double>::infinity());
  // The sign agrees with LabelAt everywhere.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> uni(-4.0, 4.0);
  for (int i = 0; i < 1000; ++i)
  {
    const dvec3 q(uni(rng), uni(rng), uni(rng));
    for (int label = 0; label <= 3; ++label)
    {
      EXPECT_EQ(scene.SignedDistance(q, label) < 0.0, scene.LabelAt(q) == label);
    }
  }
}

TEST(PhantomDistance, BackgroundLevelAndPainterOrder)
{
  Scene scene;
  scene.SetBackgroundLevel(10.0);
  scene.Add(MakeSphere(1, 100.0, dvec3(0.0), 2.0));
  scene.Add(MakeBox(2, 50.0, dvec3(2.0, 0, 0), dvec3(1.0), dmat3(1.0)));
  EXPECT_DOUBLE_EQ(scene.LevelAt(dvec3(10, 0, 0)), 10.0);
  EXPECT_EQ(scene.LabelAt(dvec3(1.5, 0, 0)), 2); // the later box wins
  EXPECT_EQ(scene.LabelAt(dvec3(-1.5, 0, 0)), 1);
  EXPECT_EQ(scene.ShapeAt(dvec3(10, 0, 0)), -1);
}

// ---- Scalars, noise, PSF
// -------------------------------------------------------------------------

TEST(PhantomScalars, Conversions)
{
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(ConvertScalar<std::uint8_t>(-3.0), 0);
  EXPECT_EQ(ConvertScalar<std::uint8_t>(12.49), 12);
  EXPECT_EQ(ConvertScalar<std::uint8_t>(12.5), 13);
  EXPECT_EQ(ConvertScalar<std::uint8_t>(255.6), 255);
  EXPECT_EQ(ConvertScalar<std::uint8_t>(1e9), 255);
  EXPECT_EQ(ConvertScalar<std::uint8_t>(nan), 0);
  EXPECT_EQ(ConvertScalar<std::uint16_t>(70000.0), 65535);
  EXPECT_EQ(ConvertScalar<std::uint16_t>(1234.5), 1235);
  EXPECT_EQ(ConvertScalar<std::uint16_t>(-0.4), 0);
  EXPECT_EQ(ConvertScalar<std::int16_t>(-40000.0), -32768);
  EXPECT_EQ(ConvertScalar<std::int16_t>(40000.0), 32767);
  EXPECT_EQ(ConvertScalar<std::int16_t>(-2.5), -3);
  EXPECT_EQ(ConvertScalar<std::int16_t>(-2.4), -2);
  EXPECT_EQ(ConvertScalar<float>(0.1), 0.1f);
  EXPECT_EQ(ConvertScalar<float>(1e300), std::numeric_limits<float>::max());
  EXPECT_EQ(ConvertScalar<float>(-1e300), -std::numeric_limits<float>::max());
  EXPECT_TRUE(std::isinf(ConvertScalar<float>(std::numeric_limits<double>::infinity())));
  EXPECT_EQ(ConvertScalar<double>(0.1), 0.1);

  const double values[] = { -5.0, 0.4, 99.5, 300.0, 70000.0, -40000.0 };
  for (ScalarType type : { ScalarType::UInt8,
         ScalarType::UInt16,
         ScalarType::Int16,
         ScalarType::Float32,
         ScalarType::Float64 })
  {
    std::vector<unsigned char> buffer(6 * ScalarSize(type));
    ConvertBuffer(values, 6, type, buffer.data());
    for (int i = 0; i < 6; ++i)
    {
      double expected = values[i];
      switch (type)
      {
        case ScalarType::UInt8:
          expected = ConvertScalar<std::uint8_t>(values[i]);
          break;
        case ScalarType::UInt16:
          expected = ConvertScalar<std::uint16_t>(values[i]);
          break;
        case ScalarType::Int16:
          expected = ConvertScalar<std::int16_t>(values[i]);
          break;
        case ScalarType::Float32:
          expected = ConvertScalar<float>(values[i]);
          break;
        case ScalarType::Float64:
          break;
      }
      EXPECT_EQ(LoadScalar(type, buffer.data(), i), expected) << ScalarTypeName(type);
    }
  }
}

// Every gray type receives the float64 voxelization rounded and clamped; labels in both types.
TEST(PhantomScalars, VoxelizeEveryType)
{
  Scene scene;
  scene.Add(MakeSphere(1, 180.5, dvec3(8.3, 7.9, 8.1), 5.0));
  scene.Add(MakeSphere(300, 70000.0, dvec3(8.3, 7.9, 8.1), 2.0)); // clamps in uint8 / int16
  scene.SetBackgroundLevel(-20.0);
  Grid grid;
  grid.dims = { { 16, 16, 16 } };
  const Extent e = grid.WholeExtent();
  VoxelizeOptions options;
  std::vector<std::uint16_t> labels16;
  const std::vector<double> reference = VoxelizeToDouble(scene, grid, e, options, &labels16);
  for (ScalarType type :
    { ScalarType::UInt8, ScalarType::UInt16, ScalarType::Int16, ScalarType::Float32 })
  {
    std::vector<unsigned char> gray(ExtentSize(e) * ScalarSize(type));
    std::vector<unsigned char> labels8(ExtentSize(e));
    VoxelBuffers buffers{ type, gray.data(), ScalarType::UInt8, labels8.data() };
    ASSERT_EQ(Voxelize(scene, grid, e, options, buffers), VoxelizeStatus::Ok);
    std::vector<unsigned char> expected(gray.size());
    ConvertBuffer(reference.data(), reference.size(), type, expected.data());
    EXPECT_EQ(gray, expected) << ScalarTypeName(type);
    for (std::size_t i = 0; i < labels8.size(); ++i)
    {
      ASSERT_EQ(labels8[i], std::min<int>(255, labels16[i]));
    }
  }
  EXPECT_EQ(*std::max_element(labels16.begin(), labels16.end()), 300);
}

TEST(PhantomNoise, CounterBasedGaussian)
{
  const std::uint64_t key = NoiseKey(42);
  EXPECT_EQ(key, std::mt19937_64(42)());
  EXPECT_NE(NoiseKey(42), NoiseKey(43));
  double sum = 0.0;
  double sum2 = 0.0;
  const int n = 200000;
  for (int i = 0; i < n; ++i)
  {
    const double x = GaussianNoise(key, static_cast<std::uint64_t>(i));
    sum += x;
    sum2 += x * x;
  }
  EXPECT_NEAR(sum / n, 0.0, 0.01);
  EXPECT_NEAR(std::sqrt(sum2 / n), 1.0, 0.01);
  EXPECT_EQ(GaussianNoise(key, 12345), GaussianNoise(key, 12345));
}

// Noise and PSF results are bitwise identical for any extent split and thread count.
TEST(PhantomNoise, DeterministicAcrossExtentsAndThreads)
{
  Scene scene;
  scene.Add(MakeSphere(1, 200.0, dvec3(10.3, 9.8, 11.4), 6.0));
  scene.Add(MakeTorus(2, 120.0, dvec3(10.0, 10.0, 10.0), dvec3(1, 0, 1), 6.0, 1.5));
  Grid grid;
  grid.dims = { { 21, 19, 23 } };
  grid.spacing = dvec3(1.0, 1.1, 0.9);
  VoxelizeOptions options;
  options.noiseStdDev = 5.0;
  options.seed = 1234;
  options.psfSigma = dvec3(1.0, 0.7, 1.3);
  options.threads = 1;
  const Extent whole = grid.WholeExtent();
  std::vector<std::uint16_t> labelsWhole;
  const std::vector<double> reference = VoxelizeToDouble(scene, grid, whole, options, &labelsWhole);

  options.threads = 2;
  EXPECT_EQ(VoxelizeToDouble(scene, grid, whole, options), reference);

  const Extent subs[] = { { { 3, 12, 0, 18, 5, 9 } },
    { { 0, 20, 17, 18, 0, 22 } },
    { { 20, 20, 0, 0, 22, 22 } },
    { { 7, 9, 4, 11, 10, 21 } } };
  for (const Extent& sub : subs)
  {
    for (int threads : { 1, 2, 3 })
    {
      options.threads = threads;
      std::vector<std::uint16_t> labels;
      const std::vector<double> part = VoxelizeToDouble(scene, grid, sub, options, &labels);
      std::size_t index = 0;
      for (int k = sub[4]; k <= sub[5]; ++k)
      {
        for (int j = sub[2]; j <= sub[3]; ++j)
        {
          for (int i = sub[0]; i <= sub[1]; ++i, ++index)
          {
            const std::size_t w = i + 21 * (j + 19 * k);
            ASSERT_EQ(part[index], reference[w]) << i << " " << j << " " << k;
            ASSERT_EQ(labels[index], labelsWhole[w]);
          }
        }
      }
    }
  }
  // A different seed gives different noise.
  options.seed = 1235;
  EXPECT_NE(VoxelizeToDouble(scene, grid, whole, options), reference);
}

TEST(PhantomPSF, ConstantStaysConstantAndMassIsKept)
{
  Scene scene;
  scene.SetBackgroundLevel(50.0);
  Grid grid;
  grid.dims = { { 12, 10, 8 } };
  VoxelizeOptions options;
  options.psfSigma = dvec3(1.5);
  for (double v : VoxelizeToDouble(scene, grid, grid.WholeExtent(), options))
  {
    EXPECT_NEAR(v, 50.0, 1e-12);
  }
  // A small sphere far from the edges keeps its sum under the blur, and the blur spreads it.
  Scene sphere = OneShape(MakeSphere(1, 100.0, dvec3(15.2, 14.9, 15.1), 4.0));
  Grid big;
  big.dims = { { 31, 31, 31 } };
  VoxelizeOptions sharp;
  const std::vector<double> a = VoxelizeToDouble(sphere, big, big.WholeExtent(), sharp);
  options.psfSigma = dvec3(1.0);
  const std::vector<double> b = VoxelizeToDouble(sphere, big, big.WholeExtent(), options);
  double sa = 0.0, sb = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    sa += a[i];
    sb += b[i];
  }
  EXPECT_NEAR(sb / sa, 1.0, 1e-9);
  const std::size_t centre = 15 + 31 * (15 + 31 * 15);
  EXPECT_LT(b[centre], 100.0);
  EXPECT_GT(b[centre], 90.0);
}

// ---- Manual helix
// --------------------------------------------------------------------------------

TEST(PhantomManualHelix, PathIs26ConnectedAndOneVoxelThin)
{
  const Grid grids[] = { GridAround(dvec3(0.0), 64),
    GridAround(dvec3(0.0), 64, dvec3(0.9, 1.0, 1.2), RotationXYZDegrees(dvec3(10, 20, 30))) };
  for (const Grid& grid : grids)
  {
    const Shape h = MakeManualHelix(
      1, 1.0, dvec3(0.31, -0.17, 0.43), glm::normalize(dvec3(0.1, 0.3, 1.0)), 16.0, 12.0, 3.0, 0.5);
    const std::vector<std::array<int, 3>> path = ManualHelixVoxels(h, grid);
    ASSERT_GT(path.size(), 200u);
    const auto chebyshev = [](const std::array<int, 3>& a, const std::array<int, 3>& b) {
      return std::max({ std::abs(a[0] - b[0]), std::abs(a[1] - b[1]), std::abs(a[2] - b[2]) });
    };
    std::set<std::array<int, 3>> distinct(path.begin(), path.end());
    EXPECT_EQ(distinct.size(), path.size());
    for (std::size_t i = 0; i < path.size(); ++i)
    {
      if (i + 1 < path.size())
      {
        ASSERT_EQ(chebyshev(path[i], path[i + 1]), 1) << i;
      }
      for (std::size_t j = i + 2; j < path.size(); ++j)
      {
        ASSERT_GT(chebyshev(path[i], path[j]), 1) << i << " " << j;
      }
      // Each voxel centre stays within half a voxel diagonal (plus the walk's step) of the curve.
      const dvec3 c = grid.IndexToPhysical(dvec3(path[i][0], path[i][1], path[i][2]));
      EXPECT_LT(ShapeSignedDistance(h, c) + 0.5, 0.5 * std::sqrt(3.0) * 1.2 + 0.25);
    }
    // The path runs from one end of the curve to the other.
    const dvec3 first =
      grid.IndexToPhysical(dvec3(path.front()[0], path.front()[1], path.front()[2]));
    const dvec3 start = h.center + h.rotation * dvec3(16.0, 0.0, -18.0);
    EXPECT_LT(glm::length(first - start), 1.2);
  }
}

TEST(PhantomManualHelix, VoxelizedLabelsAreThePath)
{
  const Grid grid = GridAround(dvec3(0.0), 48);
  Scene scene;
  scene.Add(
    MakeManualHelix(3, 200.0, dvec3(0.31, -0.17, 0.43), dvec3(0, 0, 1), 12.0, 10.0, 2.0, 0.5));
  std::vector<std::uint16_t> labels;
  VoxelizeOptions options;
  options.manual = true;
  options.manualGrayValue = 77.0;
  const std::vector<double> gray =
    VoxelizeToDouble(scene, grid, grid.WholeExtent(), options, &labels);
  std::set<std::array<int, 3>> path;
  for (const auto& v : ManualHelixVoxels(scene.Shapes()[0], grid))
  {
    path.insert(v);
  }
  std::size_t index = 0;
  std::size_t labelled = 0;
  for (int k = 0; k < 48; ++k)
  {
    for (int j = 0; j < 48; ++j)
    {
      for (int i = 0; i < 48; ++i, ++index)
      {
        ASSERT_EQ(labels[index] == 3, path.count({ { i, j, k } }) == 1);
        ASSERT_EQ(gray[index], 77.0);
        labelled += labels[index] == 3;
      }
    }
  }
  EXPECT_EQ(labelled, path.size());
  // Its ground truth is the tube of radius 0.5 around the curve.
  EXPECT_EQ(scene.LabelAt(dvec3(12.31, -0.17, 0.43)), 3);
  EXPECT_NEAR(scene.SignedDistance(dvec3(12.31 + 1.0, -0.17, 0.43), 3), 0.5, 1e-9);
  // Not manual: the path voxels carry the full level, others the background (no partial volume).
  options.manual = false;
  const std::vector<double> g2 =
    VoxelizeToDouble(scene, grid, grid.WholeExtent(), options, &labels);
  for (std::size_t i = 0; i < g2.size(); ++i)
  {
    ASSERT_EQ(g2[i], labels[i] == 3 ? 200.0 : 0.0);
  }
}

// A helix of a million turns on a 16^3 grid: only the turns that cross the grid are walked (the
// walk of the whole curve took 43 s, and its voxel keys, 21 bits per axis around 0, aliased, so
// the label map came out empty). Its path in the grid is that of the same curve with 10 turns
// (an even number of turns more keeps the curve: it starts at angle 0, centred on its axis).
TEST(PhantomManualHelix, MillionTurnsWalkOnlyTheTurnsInTheGrid)
{
  Grid grid;
  grid.dims = { { 16, 16, 16 } };
  const Shape many = MakeManualHelix(1, 200.0, dvec3(8.0), dvec3(0, 0, 1), 4.0, 3.0, 1e6, 0.5);
  const Shape ten = MakeManualHelix(1, 200.0, dvec3(8.0), dvec3(0, 0, 1), 4.0, 3.0, 10.0, 0.5);
  const auto inGrid = [&](const Shape& h)
  {
    std::set<std::array<int, 3>> voxels;
    for (const std::array<int, 3>& v : ManualHelixVoxels(h, grid))
    {
      if (v[0] >= 0 && v[1] >= 0 && v[2] >= 0 && v[0] < 16 && v[1] < 16 && v[2] < 16)
      {
        voxels.insert(v);
      }
    }
    return voxels;
  };
  std::string error;
  EXPECT_LT(ManualHelixVoxels(many, grid, &error).size(), 2000u);
  EXPECT_TRUE(error.empty()) << error;
  const std::set<std::array<int, 3>> path = inGrid(many);
  EXPECT_GT(path.size(), 80u); // 5 1/3 turns of 20 voxels
  EXPECT_EQ(path, inGrid(ten));

  // The label map is the path, and the ground truth agrees with it.
  std::vector<std::uint16_t> labels;
  VoxelizeOptions options;
  options.manual = true;
  VoxelizeToDouble(OneShape(many), grid, grid.WholeExtent(), options, &labels);
  std::size_t labelled = 0;
  for (const std::array<int, 3>& v : path)
  {
    labelled += labels[v[0] + 16 * (v[1] + 16 * v[2])] == 1;
    EXPECT_LT(ShapeSignedDistance(many, dvec3(v[0], v[1], v[2])) + 0.5, 0.5 * std::sqrt(3.0) + 0.25);
  }
  EXPECT_EQ(labelled, path.size());
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 1), static_cast<std::ptrdiff_t>(path.size()));
  EXPECT_EQ(OneShape(many).LabelAt(dvec3(12.0, 8.0, 8.0)), 1);
  EXPECT_EQ(labels[12 + 16 * (8 + 16 * 8)], 1);
}

// A helix whose turns within the grid's slab are too long to walk is refused, not run for
// minutes; one far off the grid (indices beyond int) gives no voxel, without overflow.
TEST(PhantomManualHelix, TooLongInTheGridRefusedFarAwayEmpty)
{
  Grid grid;
  grid.dims = { { 16, 16, 16 } };
  std::vector<double> gray(16 * 16 * 16);
  std::vector<std::uint8_t> labels(gray.size(), 7);
  VoxelBuffers buffers{ ScalarType::Float64, gray.data(), ScalarType::UInt8, labels.data() };
  VoxelizeOptions options;
  std::string error;
  // 6 1/3 turns of radius 2e4 voxels cross the slab: 1.4e6 voxels of index length.
  const Shape wide = MakeManualHelix(1, 200.0, dvec3(8.0), dvec3(0, 0, 1), 2e4, 3.0, 8.0, 0.5);
  EXPECT_TRUE(ManualHelixVoxels(wide, grid, &error).empty());
  EXPECT_NE(error.find("manual helix"), std::string::npos) << error;
  EXPECT_EQ(Voxelize(OneShape(wide), grid, grid.WholeExtent(), options, buffers, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("shape 0: the manual helix's centre curve runs"), std::string::npos)
    << error;
  // Radius 1e4: 7e5 voxels, accepted.
  const Shape wider = MakeManualHelix(1, 200.0, dvec3(8.0), dvec3(0, 0, 1), 1e4, 3.0, 8.0, 0.5);
  EXPECT_FALSE(ManualHelixVoxels(wider, grid, &error).empty());
  EXPECT_TRUE(error.empty()) << error;

  const Shape far = MakeManualHelix(1, 200.0, dvec3(1e12, 8, 8), dvec3(0, 0, 1), 4.0, 3.0, 4.0, 0.5);
  const std::vector<std::array<int, 3>> path = ManualHelixVoxels(far, grid, &error);
  EXPECT_TRUE(error.empty()) << error;
  for (const std::array<int, 3>& v : path)
  {
    EXPECT_EQ(v[0], 1 << 30);
  }
  EXPECT_EQ(Voxelize(OneShape(far), grid, grid.WholeExtent(), options, buffers, &error),
    VoxelizeStatus::Ok);
  EXPECT_EQ(std::count(labels.begin(), labels.end(), 0), 16 * 16 * 16);
  // Above the grid: nothing to walk.
  const Shape above = MakeManualHelix(1, 200.0, dvec3(8, 8, 100), dvec3(0, 0, 1), 4.0, 3.0, 4.0, 0.5);
  EXPECT_TRUE(ManualHelixVoxels(above, grid, &error).empty());
  EXPECT_TRUE(error.empty()) << error;
}

// ---- Validation, progress, abort, speed ---------------------------------------------------------

TEST(PhantomVoxelize, InvalidArguments)
{
  Grid grid;
  grid.dims = { { 8, 8, 8 } };
  std::vector<double> gray(512);
  VoxelBuffers buffers{ ScalarType::Float64, gray.data(), ScalarType::UInt8, nullptr };
  VoxelizeOptions options;
  std::string error;
  const Scene bad = OneShape(MakeSphere(1, 1.0, dvec3(0.0), -1.0));
  EXPECT_EQ(Voxelize(bad, grid, grid.WholeExtent(), options, buffers, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("radius"), std::string::npos) << error;
  const Scene good = OneShape(MakeSphere(1, 1.0, dvec3(4.0), 2.0));
  options.supersampling = 0;
  EXPECT_EQ(Voxelize(good, grid, grid.WholeExtent(), options, buffers, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("supersampling"), std::string::npos);
  options.supersampling = 4;
  Grid singular = grid;
  singular.direction[2] = singular.direction[1];
  EXPECT_EQ(Voxelize(good, singular, grid.WholeExtent(), options, buffers, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("singular"), std::string::npos);
  Grid flat = grid;
  flat.spacing.y = 0.0;
  EXPECT_FALSE(flat.Validate().empty());
  Grid empty = grid;
  empty.dims[0] = 0;
  EXPECT_FALSE(empty.Validate().empty());
  EXPECT_EQ(Voxelize(good, grid, { { 0, 8, 0, 7, 0, 7 } }, options, buffers, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_FALSE(Validate(MakeTorus(1, 1.0, dvec3(0.0), dvec3(0.0), 3.0, 1.0)).empty());
  EXPECT_FALSE(
    Validate(MakeHelixTube(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 3.0, 0.0, 1.0, 1.0)).empty());
  EXPECT_FALSE(Validate(MakeEllipsoid(1, 1.0, dvec3(0.0), dvec3(1, 0, 1), dmat3(1.0))).empty());
  EXPECT_FALSE(Validate(MakeSphere(-1, 1.0, dvec3(0.0), 1.0)).empty());
}

// Gray values that would not be finite, or not fit a float output, are refused (1e308 gave
// +-inf voxels); so are spacings, sizes and positions whose squares overflow or vanish (a
// spacing of 1e300 or 1e-300 gave an all-background volume).
TEST(PhantomVoxelize, NonFiniteGrayAndDegenerateScalesRefused)
{
  Grid grid;
  grid.dims = { { 8, 8, 8 } };
  std::vector<float> gray32(512);
  std::vector<double> gray64(512);
  const VoxelBuffers to32{ ScalarType::Float32, gray32.data(), ScalarType::UInt8, nullptr };
  const VoxelBuffers to64{ ScalarType::Float64, gray64.data(), ScalarType::UInt8, nullptr };
  const auto allFinite = [&]()
  {
    return std::all_of(gray32.begin(), gray32.end(), [](float v) { return std::isfinite(v); }) &&
      std::all_of(gray64.begin(), gray64.end(), [](double v) { return std::isfinite(v); });
  };
  VoxelizeOptions options;
  std::string error;
  const Extent e = grid.WholeExtent();
  // Levels: 1e308 overflows a voxel's sum of 64 samples, 1e39 a float.
  EXPECT_EQ(Voxelize(OneShape(MakeSphere(1, 1e308, dvec3(4.0), 2.0)), grid, e, options, to64, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("gray values could reach"), std::string::npos) << error;
  EXPECT_EQ(Voxelize(OneShape(MakeSphere(1, 1e39, dvec3(4.0), 2.0)), grid, e, options, to32, &error),
    VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("float32"), std::string::npos) << error;
  EXPECT_EQ(Voxelize(OneShape(MakeSphere(1, 1e39, dvec3(4.0), 2.0)), grid, e, options, to64, &error),
    VoxelizeStatus::Ok);
  EXPECT_EQ(Voxelize(OneShape(MakeSphere(1, -3e38, dvec3(4.0), 2.0)), grid, e, options, to32, &error),
    VoxelizeStatus::Ok);
  Scene background = OneShape(MakeSphere(1, 1.0, dvec3(4.0), 2.0));
  background.SetBackgroundLevel(-1e39);
  EXPECT_EQ(Voxelize(background, grid, e, options, to32, &error), VoxelizeStatus::InvalidArguments);
  // Noise: 1e308 overflows; 1e37 (at most 8.66 sigma) fits a float.
  const Scene sphere = OneShape(MakeSphere(1, 200.0, dvec3(4.0), 2.0));
  options.noiseStdDev = 1e308;
  EXPECT_EQ(Voxelize(sphere, grid, e, options, to64, &error), VoxelizeStatus::InvalidArguments);
  EXPECT_NE(error.find("noise"), std::string::npos) << error;
  options.noiseStdDev = 1e38;
  EXPECT_EQ(Voxelize(sphere, grid, e, options, to32, &error), VoxelizeStatus::InvalidArguments);
  EXPECT_EQ(Voxelize(sphere, grid, e, options, to64, &error), VoxelizeStatus::Ok);
  options.noiseStdDev = 1e37;
  EXPECT_EQ(Voxelize(sphere, grid, e, options, to32, &error), VoxelizeStatus::Ok);
  options.noiseStdDev = 0.0;
  // Manual mode: only the manual gray value counts.
  options.manual = true;
  options.manualGrayValue = 1e39;
  EXPECT_EQ(Voxelize(sphere, grid, e, options, to32, &error), VoxelizeStatus::InvalidArguments);
  EXPECT_EQ(Voxelize(sphere, grid, e, options, to64, &error), VoxelizeStatus::Ok);
  options.manual = false;
  EXPECT_TRUE(allFinite());

  // Spacings: a sphere of 3 voxels on grids of spacing h, the same voxels from 1e-90 to 1e90.
  for (double h : { 1e300, 1e-300, 1e101, 1e-101 })
  {
    Grid g = grid;
    g.spacing = dvec3(1.0, h, 1.0);
    EXPECT_NE(g.Validate().find("spacing must be 1e-100 to 1e+100"), std::string::npos)
      << h << ": " << g.Validate();
  }
  std::vector<std::uint8_t> reference;
  for (double h : { 1.0, 1e-90, 1e-10, 1e10, 1e90 })
  {
    Grid g = grid;
    g.spacing = dvec3(h);
    const Scene scaled = OneShape(MakeSphere(1, 200.0, dvec3(3.6 * h), 3.0 * h));
    std::vector<std::uint8_t> labels(512);
    const VoxelBuffers out{ ScalarType::Float64, gray64.data(), ScalarType::UInt8, labels.data() };
    ASSERT_EQ(Voxelize(scaled, g, e, options, out, &error), VoxelizeStatus::Ok) << h << error;
    if (reference.empty())
    {
      reference = labels;
      EXPECT_GT(std::count(labels.begin(), labels.end(), 1), 100);
    }
    EXPECT_EQ(labels, reference) << h;
    EXPECT_NEAR(std::accumulate(gray64.begin(), gray64.end(), 0.0) / 200.0,
      4.0 / 3.0 * kPi * 27.0, 1.0) << h;
  }
  Grid huge = grid;
  huge.direction = dmat3(1e200);
  EXPECT_FALSE(huge.Validate().empty());
  Grid farOrigin = grid;
  farOrigin.origin = dvec3(0.0, 0.0, 1e200);
  EXPECT_NE(farOrigin.Validate().find("origin"), std::string::npos);
  // Shapes.
  EXPECT_NE(Validate(MakeSphere(1, 1.0, dvec3(0.0), 1e300)).find("sizes"), std::string::npos);
  EXPECT_NE(Validate(MakeSphere(1, 1.0, dvec3(0.0), 1e-300)).find("sizes"), std::string::npos);
  EXPECT_NE(Validate(MakeSphere(1, 1.0, dvec3(1e200, 0, 0), 1.0)).find("centre"), std::string::npos);
  EXPECT_FALSE(Validate(MakeBox(1, 1.0, dvec3(0.0), dvec3(1, 1e150, 1), dmat3(1.0))).empty());
  EXPECT_FALSE(
    Validate(MakeHelixTube(1, 1.0, dvec3(0.0), dvec3(0, 0, 1), 3.0, 1e90, 1e20, 1.0)).empty());
  EXPECT_TRUE(Validate(MakeSphere(1, 1.0, dvec3(1e90, 0, 0), 1e-90)).empty());
}

TEST(PhantomVoxelize, ProgressAndAbort)
{
  const Scene scene = OneShape(MakeSphere(1, 1.0, dvec3(16.0), 8.0));
  Grid grid;
  grid.dims = { { 32, 32, 32 } };
  std::vector<float> gray(32 * 32 * 32);
  VoxelBuffers buffers{ ScalarType::Float32, gray.data(), ScalarType::UInt8, nullptr };
  for (int threads : { 1, 2 })
  {
    VoxelizeOptions options;
    options.threads = threads;
    std::vector<double> reported;
    options.progress = [&](double f) { reported.push_back(f); };
    ASSERT_EQ(Voxelize(scene, grid, grid.WholeExtent(), options, buffers), VoxelizeStatus::Ok);
    ASSERT_FALSE(reported.empty());
    EXPECT_TRUE(std::is_sorted(reported.begin(), reported.end()));
    EXPECT_DOUBLE_EQ(reported.back(), 1.0);
    // Abort requested before the start, and (one thread: deterministic) after a few slabs.
    options.abort = []() { return true; };
    EXPECT_EQ(Voxelize(scene, grid, grid.WholeExtent(), options, buffers), VoxelizeStatus::Aborted);
    if (threads == 1)
    {
      reported.clear();
      options.abort = [&]() { return reported.size() >= 3; };
      EXPECT_EQ(
        Voxelize(scene, grid, grid.WholeExtent(), options, buffers), VoxelizeStatus::Aborted);
      EXPECT_EQ(reported.size(), 3u);
    }
  }
}

TEST(PhantomVoxelize, Sphere256OnOneCoreSumsToItsVolume)
{
  const Scene scene = OneShape(MakeSphere(1, 200.0, dvec3(128.31, 127.83, 128.43), 100.0));
  Grid grid;
  grid.dims = { { 256, 256, 256 } };
  std::vector<float> gray(ExtentSize(grid.WholeExtent()));
  std::vector<unsigned char> labels(gray.size());
  VoxelBuffers buffers{ ScalarType::Float32, gray.data(), ScalarType::UInt8, labels.data() };
  VoxelizeOptions options;
  options.threads = 1;
  ASSERT_EQ(Voxelize(scene, grid, grid.WholeExtent(), options, buffers), VoxelizeStatus::Ok);
  double sum = 0.0;
  for (float v : gray)
  {
    sum += v;
  }
  EXPECT_NEAR(sum / 200.0 / (4.0 / 3.0 * kPi * 1e6), 1.0, 1e-3);
}
