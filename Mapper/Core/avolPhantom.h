// avolPhantom.h: analytic phantoms with exact ground truth (namespace avol::phantom).
//
// A Scene is a list of shapes in world (physical) coordinates applied in painter's order: the
// label and level at a point are those of the *last* shape that contains it, else the
// background (label 0, BackgroundLevel). Every shape has an exact signed distance and an exact
// (or rigorously bracketed) ray intersection, so a renderer can be measured against the truth:
//
// @code
//   avol::phantom::Scene scene;
//   scene.Add(avol::phantom::MakeSphere(/*label*/ 1, /*level*/ 200.0, {32.3, 31.8, 32.4}, 16.0));
//   avol::phantom::Hit hit;
//   if (scene.FirstHit(origin, unitDir, 0.0, 1e30, hit)) { ... hit.t, hit.label, hit.normal ... }
//   double err = scene.SignedDistance(renderedPoint, renderedLabel); // position error
// @endcode
//
// Voxelize() turns a scene into gray values (partial-volume coverage by stratified
// supersampling, optional Gaussian PSF and seeded noise) and labels (the shape at the voxel
// centre) on any VTK-style grid: physical = origin + Direction * (spacing ⊙ ijk).
//
// Plain C++17 + GLM: no VTK type appears here (the VTK face is vtkAnalyticPhantomSource).
#ifndef avolPhantom_h
#define avolPhantom_h

#include "avolCore.h"

#include <array>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace avol
{
namespace phantom
{

enum class ShapeKind
{
  Sphere,      // radii.x = radius
  Ellipsoid,   // radii = semi-axes along the local x, y, z axes
  Torus,       // majorRadius R (core circle in the local xy plane), minorRadius r (tube)
  Box,         // radii = half sizes along the local axes
  HalfSpace,   // the points with local z <= 0: plane through `center`, outward normal = local z
  HelixTube,   // tube of radius minorRadius around a helix (see below)
  ManualHelix, // one-voxel-thin 26-connected voxel path along a helix (see below)
};

/// One shape in its local frame: world = center + rotation * local. `rotation` is orthonormal
/// with determinant +1 (its columns are the local axes in world coordinates).
///
/// Helix (HelixTube and ManualHelix): the centre curve is, in local coordinates,
///   c(s) = (a cos s, a sin s, b (s - S/2)),  s in [0, S],  a = majorRadius,
///   b = pitch / (2 pi),  S = 2 pi turns,
/// so `center` is the middle of the helix axis and the curve starts at angle 0 on the local x
/// axis. The tube is the set of points within minorRadius of the curve (round end caps), so its
/// signed distance is exact: distance to the curve minus the tube radius.
///
/// A ManualHelix is voxelized as a one-voxel-thin 26-connected path of voxels (labels only, no
/// partial volume, see ManualHelixVoxels); its ground truth (LabelAt, SignedDistance, FirstHit)
/// is the tube of radius minorRadius around the same curve. Half a voxel is the natural choice:
/// it is the half width of a voxel across the path, and the level set 0.5 of the trilinearly
/// interpolated indicator of a straight voxel line has radius 0.5 along the grid axes (0.41 on
/// the diagonals, equal-area radius 0.44).
struct Shape
{
  ShapeKind kind = ShapeKind::Sphere;
  int label = 1;
  double level = 1.0;
  dvec3 center{ 0.0 };
  dmat3 rotation{ 1.0 };
  dvec3 radii{ 0.0 };       // Sphere, Ellipsoid, Box
  double majorRadius = 0.0; // Torus R; helix radius
  double minorRadius = 0.0; // Torus r; helix tube radius
  double pitch = 0.0;       // helix: axial advance per turn
  double turns = 0.0;       // helix: number of turns
};

// ---- Making shapes. Invalid parameters are kept as given; Validate() reports them. ----------

Shape MakeSphere(int label, double level, dvec3 center, double radius);
Shape MakeEllipsoid(int label, double level, dvec3 center, dvec3 radii, const dmat3& rotation);
Shape MakeBox(int label, double level, dvec3 center, dvec3 halfSizes, const dmat3& rotation);
/// The region dot(p - pointOnPlane, outwardNormal) <= 0 (the normal need not be unit).
Shape MakeHalfSpace(int label, double level, dvec3 pointOnPlane, dvec3 outwardNormal);
Shape MakeTorus(int label,
  double level,
  dvec3 center,
  dvec3 axis,
  double majorRadius,
  double minorRadius);
Shape MakeHelixTube(int label,
  double level,
  dvec3 center,
  dvec3 axis,
  double helixRadius,
  double pitch,
  double turns,
  double tubeRadius);
/// Voxelized as a voxel path; `tubeRadius` is the radius of its ground-truth tube (world units;
/// half the smallest spacing of the grid it is voxelized on is the recommended value).
Shape MakeManualHelix(int label,
  double level,
  dvec3 center,
  dvec3 axis,
  double helixRadius,
  double pitch,
  double turns,
  double tubeRadius);

/// Rotation by angles.x degrees about the world x axis, then angles.y about y, then angles.z
/// about z (fixed axes): R = Rz * Ry * Rx.
dmat3 RotationXYZDegrees(dvec3 anglesDegrees);
/// A right-handed orthonormal frame whose third column is normalize(axis). For axis = +z it is
/// the identity, so helices along z start on the world x axis.
dmat3 FrameFromAxis(dvec3 axis);

/// Empty if the shape is valid, else a sentence saying what is wrong (e.g. "sphere radius must
/// be > 0, got -1"). Sizes (radii, half sizes, pitch, pitch * turns) must be 1e-100 to 1e100 and
/// the centre's coordinates within +-1e100, so that their squares and products are finite and
/// do not vanish.
std::string Validate(const Shape& shape);

// ---- One shape ---------------------------------------------------------------------------------

/// Exact signed distance to the shape's boundary, negative inside.
double ShapeSignedDistance(const Shape& shape, dvec3 p);
/// Outward unit normal at the boundary point closest to p (the gradient of the signed
/// distance). Where that point is not unique (a sphere's centre) a fixed valid choice is made.
dvec3 ShapeNormal(const Shape& shape, dvec3 p);
/// True if p is strictly inside (signed distance < 0), computed without the full distance
/// where a cheaper exact test exists.
bool ShapeContains(const Shape& shape, dvec3 p);
/// A value 0 <= b <= |ShapeSignedDistance(p)|, cheap to compute (exact for most shapes). Used to
/// find the voxels that lie wholly on one side of every boundary.
double ShapeDistanceLowerBound(const Shape& shape, dvec3 p);

/// A closed interval of ray parameters [t0, t1] where the ray is inside a shape.
struct Interval
{
  double t0;
  double t1;
};

/// The sorted, disjoint parameter intervals within [tmin, tmax] where origin + t dir lies inside
/// the shape (dir unit length). Quadrics and slabs are solved in closed form; torus and helix tube
/// by sphere tracing on their exact signed distance (never overstepping a boundary) with a
/// minimum step of 1e-7 of the tube radius, each crossing refined by bisection to 1e-12 relative.
/// A grazing ray can only miss an entry-exit pair shorter than that minimum step, i.e. one that
/// dips less than ~1e-15 tube radii into the shape.
std::vector<Interval> ShapeRayIntervals(const Shape& shape,
  dvec3 origin,
  dvec3 dir,
  double tmin,
  double tmax);

// ---- The scene ---------------------------------------------------------------------------------

/// The first entry of a ray into a visible region.
struct Hit
{
  double t = 0.0;
  int label = 0;
  int shape = -1;             // index of the shape whose region was entered (-1: background)
  dvec3 point{ 0.0 };         // origin + t dir
  dvec3 normal{ 0.0 };        // outward unit normal of the entered region at `point`
  bool startedInside = false; // the ray starts inside the visible region: t = tmin
};

/// A piece of a ray, between consecutive boundary crossings, with the label it runs through.
struct RaySegment
{
  double t0;
  double t1;
  int label;
  int shape; // -1: background
};

class Scene
{
public:
  void Add(const Shape& shape) { this->Shapes_.push_back(shape); }
  void Clear() { this->Shapes_.clear(); }
  const std::vector<Shape>& Shapes() const { return this->Shapes_; }
  std::size_t Size() const { return this->Shapes_.size(); }

  void SetBackgroundLevel(double level) { this->BackgroundLevel_ = level; }
  double GetBackgroundLevel() const { return this->BackgroundLevel_; }

  /// Empty if every shape is valid, else the first problem found ("shape 2: ...").
  std::string Validate() const;

  /// Index of the last shape containing p, -1 if none (background).
  int ShapeAt(dvec3 p) const;
  int LabelAt(dvec3 p) const;
  double LevelAt(dvec3 p) const;

  /// Signed distance (negative inside) to the boundary of the region {p : LabelAt(p) == label}.
  /// Region of a label L = union over the shapes k with label L of (shape k minus the later
  /// shapes whose label differs), composed as min_k max(d_k, max_j -d_j). This is exact
  /// wherever the closest boundary point lies on one shape's surface away from the curves where
  /// two surfaces meet (always so for nested concentric spheres); near such curves it is a
  /// bound with the right sign. The background (label 0) is the complement of the union of all
  /// shapes (plus any regions of shapes labelled 0). A label that no shape carries: +infinity.
  double SignedDistance(dvec3 p, int label) const;
  /// Outward unit normal of that region at its closest boundary point (the gradient of
  /// SignedDistance); zero vector for a label that no shape carries.
  dvec3 Normal(dvec3 p, int label) const;

  /// The ray origin + t dir (dir unit length), t in [tmin, tmax], cut at every boundary
  /// crossing of every shape; consecutive segments with equal labels are merged.
  /// tmax may be +infinity.
  std::vector<RaySegment> Segments(dvec3 origin, dvec3 dir, double tmin, double tmax) const;

  /// First t in [tmin, tmax] where the ray enters a region whose label is visible. If it starts
  /// inside one, t = tmin and startedInside = true. Returns false if it never does.
  bool FirstHit(dvec3 origin,
    dvec3 dir,
    double tmin,
    double tmax,
    const std::function<bool(int)>& visible,
    Hit& out) const;
  /// Same with every non-zero label visible.
  bool FirstHit(dvec3 origin, dvec3 dir, double tmin, double tmax, Hit& out) const;

private:
  std::vector<Shape> Shapes_;
  double BackgroundLevel_ = 0.0;
};

// ---- Grids and voxelization --------------------------------------------------------------------

/// A VTK-style image grid: physical = origin + direction * (spacing ⊙ ijk).
struct Grid
{
  std::array<int, 3> dims{ { 0, 0, 0 } };
  dvec3 spacing{ 1.0 };
  dvec3 origin{ 0.0 };
  dmat3 direction{ 1.0 };

  dvec3 IndexToPhysical(dvec3 ijk) const
  {
    return this->origin + this->direction * (this->spacing * ijk);
  }
  dvec3 PhysicalToIndex(dvec3 p) const;
  /// The whole extent {0, dims[0]-1, 0, dims[1]-1, 0, dims[2]-1}.
  std::array<int, 6> WholeExtent() const;
  /// Volume of one voxel: |det direction| * sx * sy * sz.
  double VoxelVolume() const;
  /// Empty if valid, else what is wrong (dims >= 1, spacing > 0, finite, direction finite and
  /// non-singular, origin within +-1e100, each voxel edge - spacing times the length of the
  /// direction's column - 1e-100 to 1e100).
  std::string Validate() const;
};

/// An extent {i0, i1, j0, j1, k0, k1}, inclusive as in VTK; empty if any i1 < i0.
using Extent = std::array<int, 6>;
std::size_t ExtentSize(const Extent& extent);

enum class ScalarType
{
  UInt8,
  UInt16,
  Int16,
  Float32,
  Float64,
};
std::size_t ScalarSize(ScalarType type);
const char* ScalarTypeName(ScalarType type);

/// Conversion of a gray value (or label) to a scalar type: integers round to nearest (half away
/// from zero) and clamp to the type's range, NaN becomes 0; floating types keep the value.
template<typename T>
T ConvertScalar(double value);
/// Stores ConvertScalar(value) of the given type at element `index` of `buffer`.
void StoreScalar(double value, ScalarType type, void* buffer, std::size_t index);
/// Reads element `index` of `buffer` as a double.
double LoadScalar(ScalarType type, const void* buffer, std::size_t index);
void ConvertBuffer(const double* values, std::size_t count, ScalarType type, void* out);

/// A standard normal deviate that depends only on (key, index): counter-based, so the noise of a
/// voxel is the same for any extent, slab order or thread count.
double GaussianNoise(std::uint64_t key, std::uint64_t index);
/// The noise key of a seed (the first output of std::mt19937_64 seeded with it).
std::uint64_t NoiseKey(std::uint64_t seed);

struct VoxelizeOptions
{
  /// n: n^3 stratified samples per voxel near a boundary (the centres of n^3 equal sub-boxes of
  /// the voxel parallelepiped [i-0.5, i+0.5] x ... mapped to physical space). Voxels farther
  /// than half a voxel diagonal from every boundary are uniform and are evaluated at the centre.
  int supersampling = 4;
  /// Standard deviation of the Gaussian point-spread function along each index axis, in voxels
  /// (0: none). Kernel truncated at 4 sigma, normalized; the grid edge is clamped.
  dvec3 psfSigma{ 0.0 };
  /// Standard deviation of additive Gaussian noise (0: none), after the PSF.
  double noiseStdDev = 0.0;
  std::uint64_t seed = 0;
  /// Manual mode: labels only; every gray value is manualGrayValue (no PSF, no noise), so the
  /// gray channel carries no boundary.
  bool manual = false;
  double manualGrayValue = 0.0;
  /// Worker threads; 0: std::thread::hardware_concurrency(). Results do not depend on it.
  int threads = 0;
  /// Called on the calling thread with the fraction done (0..1), between slabs.
  std::function<void(double)> progress;
  /// Polled on the calling thread between slabs; returning true stops the work.
  std::function<bool()> abort;
};

/// Caller-provided output buffers over the requested extent, x fastest then y then z
/// (ExtentSize(extent) elements each). Either pointer may be null to skip that output.
struct VoxelBuffers
{
  ScalarType grayType = ScalarType::Float32;
  void* gray = nullptr;
  ScalarType labelType = ScalarType::UInt8;
  void* labels = nullptr;
};

enum class VoxelizeStatus
{
  Ok,
  Aborted,
  InvalidArguments,
};

/// Fills `buffers` with the voxels of `extent` (a sub-extent of grid.WholeExtent(), as a
/// streaming update extent): gray = sum_k level_k * coverage_k of the voxel box (background
/// included), then PSF, then noise; label = LabelAt(voxel centre), except that a ManualHelix
/// covers exactly its path voxels. Every voxel's value is independent of the extent requested
/// and of the thread count. `error`, if given, receives the reason of InvalidArguments, which
/// includes gray values that could be non-finite (levels times Supersampling^3, or levels plus
/// 8.66 noise standard deviations, beyond the doubles) or beyond the float32 range for a
/// Float32 gray buffer, and a manual helix too long to walk (see ManualHelixVoxels).
VoxelizeStatus Voxelize(const Scene& scene,
  const Grid& grid,
  const Extent& extent,
  const VoxelizeOptions& options,
  const VoxelBuffers& buffers,
  std::string* error = nullptr);

/// The voxel path of a ManualHelix on a grid, in order along the curve: consecutive voxels are
/// 26-neighbours and no two non-consecutive ones are (it is one voxel thin), provided the pitch
/// is at least 3 voxels. It comes from rounding a dense walk along the centre curve to the
/// nearest voxel and then dropping voxels that a 26-step can skip. May leave the grid (indices
/// are clamped to +-2^30).
///
/// Only the part of the curve within the grid's slab along the helix axis (the grid's box
/// widened by 2 voxels, projected on the axis) is walked, so a helix of any number of turns
/// costs the turns that cross the grid. That part may be at most 1e6 voxels long, in index
/// units as the walk measures them (physical length times the Frobenius norm of the
/// physical-to-index matrix: sqrt(3) / h on a grid of spacing h, about 577 000 h of curve);
/// a longer one gives an empty path and, in `error` if given, the reason (Voxelize then fails).
std::vector<std::array<int, 3>> ManualHelixVoxels(const Shape& shape,
  const Grid& grid,
  std::string* error = nullptr);

} // namespace phantom
} // namespace avol

#endif
