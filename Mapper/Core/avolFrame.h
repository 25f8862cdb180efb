// avolFrame.h: everything the ray caster needs to render one frame, as plain structs.
//
// The VTK layer fills a Frame from the pipeline (arrays, matrices, camera, lights, object table)
// and calls avol::RenderTiles. Nothing here owns the input: volumes are views of the caller's
// memory, read in place.
//
// @code
//   avol::Frame frame;
//   frame.Gray[0] = avol::MakeView(ptr, dims, VolumeType::UInt8);   // classification volume 0
//   frame.Labels = avol::MakeLabelView(labels, dims, LabelType::UInt16);
//   frame.Objects = {...};                 // one per label of the table
//   frame.Camera = ...; frame.Lights = ...; frame.Settings = ...;
//   avol::Prepared prepared = avol::Prepare(frame, cache);     // validates, builds lookup tables
//   avol::RenderTiles(prepared, tiles, buffers, stats);        // any tiles, any order, any thread
// @endcode
#ifndef avolFrame_h
#define avolFrame_h

#include "avolCore.h"

#include <array>
#include <string>
#include <vector>

namespace avol
{

/// Scalar types read in place by the specialized kernels. Other VTK types are converted by the
/// VTK layer once per data change (see vtkAttributedVolumeMapper).
enum class ScalarType
{
  UInt8,
  Int16,
  UInt16,
  Float32
};

enum class LabelType
{
  UInt8,
  UInt16,
  Int16,
  Int32
};

/// A view of one component of a 3D array: element (i,j,k) is Data[i*Inc[0] + j*Inc[1] + k*Inc[2]]
/// in units of the element type. No copy.
struct VolumeView
{
  const void* Data = nullptr;
  int Dims[3] = { 0, 0, 0 };
  index_t Inc[3] = { 0, 0, 0 };
  ScalarType Type = ScalarType::Float32;
  /// Scalar range of the data (finite values only); the tolerance of surface location is
  /// relative to its width, or to that of the part where the object's label is if narrower.
  double Range[2] = { 0, 1 };
};

struct LabelView
{
  const void* Data = nullptr;
  int Dims[3] = { 0, 0, 0 };
  index_t Inc[3] = { 0, 0, 0 };
  LabelType Type = LabelType::UInt8;
  /// Smallest and largest label value present (the lookup table spans this range).
  std::int64_t Range[2] = { 0, 0 };
};

/// One object of the table: the voxels carrying Label, classified by an intensity range on
/// classification volume Volume, or (Manual) by the interpolated binary label indicator.
struct ObjectDesc
{
  std::int64_t Label = 0;         // the value in the label map
  /// The value written to the Label image, if not Label (the VTK layer compacts label maps
  /// whose values span too much, and reports the original labels).
  static constexpr std::int64_t SameAsLabel = INT64_MIN;
  std::int64_t ReportedLabel = SameAsLabel;
  double Lower = 0, Upper = 0;
  int Volume = 0;
  bool Manual = false;
  bool Visible = true;
  float Color[3] = { 1, 1, 1 };
  float Opacity = 1;
  float Ambient = 0.1f, Diffuse = 0.9f, Specular = 0.2f, SpecularPower = 10.f;
  /// Classification by an ellipsoid in RGB space (paper §3.1, the Visible Human) instead of a
  /// range: inside where |ColorMetric (rgb - ColorCentre)| <= 1, rgb the trilinearly
  /// interpolated colour volume (0..255 per channel). Needs the frame's ColorData.
  bool ColorClass = false;
  dvec3 ColorCentre{ 0.0 };
  dmat3 ColorMetric{ 1.0 };
};

struct LightDesc
{
  /// Directional lights: Direction is the unit vector from the surface toward the light.
  /// Positional lights: Position is the light's world position and Direction the unit vector
  /// from the focal point toward the light (the spot axis, reversed).
  bool Positional = false;
  dvec3 Position{ 0, 0, 1 };
  dvec3 Direction{ 0, 0, 1 };
  vec3 Color{ 1, 1, 1 }; // diffuse colour × intensity
  vec3 SpecularColor{ 1, 1, 1 };
  /// Positional lights: a spot when ConeAngle < 90 degrees (VTK's convention), with cos^Exponent
  /// falloff; intensity / (a0 + a1 d + a2 d^2).
  double ConeAngle = 180;
  double Exponent = 1;
  double Attenuation[3] = { 1, 0, 0 };
  /// Shadow rays toward this light (when the frame's Shadows setting is on).
  bool CastShadows = true;
};

/// A world-space clipping plane: the side where dot(Normal, x) + Offset >= 0 is kept.
struct ClipPlane
{
  dvec3 Normal{ 0, 0, 1 };
  double Offset = 0;
};

enum class RenderMode
{
  /// The paper's method: floating-point rays, interpolation, reclassification (§2.1-2.3).
  Reclassify,
  /// Classical discrete scan-conversion: voxel DDA, nearest label, surface on the voxel face.
  VoxelDDA,
  /// Straightforward point sampling: nearest voxel's label and gray value at each sample.
  PointNearest
};

enum class Reconstruction
{
  Trilinear,
  CubicBSpline
};

enum class SurfaceLocator
{
  None,      ///< the first sample inside (the classical look)
  Linear,    ///< the paper's s = (t - g_{i-1}) / (g_i - g_{i-1})
  Bisection, ///< bisect until |g - t| < eps (bounded)
  Illinois   ///< bracketed regula falsi with the Illinois modification (bounded)
};

/// Attribute interpolation of a label's binary indicator (paper §2.5): trilinear over the
/// 2x2x2 neighbourhood (the paper's), or the cubic B-spline over 4x4x4 (its suggested extension).
enum class AttributeKernel
{
  Trilinear,
  CubicBSpline
};

enum class GradientMethod
{
  /// Gradient of the interpolant itself (trilinear: piecewise; B-spline: smooth).
  Analytic,
  /// Central differences at the 8 corners, interpolated with the same weights.
  CentralDifferences,
  /// Gradient of the cubic B-spline of the data, whatever the reconstruction of the values:
  /// smooth (C2) normals from a 4x4x4 neighbourhood.
  BSpline
};

struct RenderSettings
{
  RenderMode Mode = RenderMode::Reclassify;
  Reconstruction Kernel = Reconstruction::Trilinear;
  SurfaceLocator Locator = SurfaceLocator::Bisection;
  GradientMethod Gradient = GradientMethod::BSpline;
  AttributeKernel Attributes = AttributeKernel::Trilinear;
  /// The level of the interpolated indicator that bounds a manual object (paper §2.5: 0.5;
  /// fig. 16 lowers it with the B-spline indicator "to improve connectivity"). In [0.05, 0.55].
  double AttributeThreshold = 0.5;
  /// Stop when |g - t| < Tolerance * (width of the classification volume's range where the
  /// object's label is: RayCaster::ToleranceWidths).
  double Tolerance = 1e-3;
  int MaxRefinementSteps = 30;
  /// World distance between samples along a ray.
  double SampleDistance = 0.5;
  /// Use the run-time-flag reference kernel instead of the specialized one.
  bool ReferenceKernel = false;
  /// Skip empty macro-cells (off: every sample is evaluated; for tests).
  bool EmptySpaceSkipping = true;
  float AmbientLight = 1.f; // scales every object's ambient term
  /// Shadow rays from every surface point toward the lights that cast shadows.
  bool Shadows = false;
  /// Surface colour from the colour volume (if the frame has one), fetched this far (voxels)
  /// underneath the surface along the normal (paper §2.5.1, fig. 6).
  double ColorDepth = 1.0;
  /// Measure the time of each stage (paper §3.3) on one ray in ProfileStride.
  bool ProfileStages = false;
  int ProfileStride = 16;
};

/// The cubic B-spline's weights of the inner 2x2x2 of its 4x4x4 support sum to at least
/// (5/6)^3 = 0.5787 (at a cell's corner): in an interpolation cell none of whose 8 corners holds
/// a label, that label's B-spline indicator stays at most 1 - (5/6)^3 = 0.42130 (a little float
/// rounding to spare here). Below it, such cells may be inside a manual object: its candidates
/// are then the labels of the whole 4x4x4, not only of the 2x2x2 neighbourhood (§2.2).
constexpr double kBSplineRingBound = 0.4214;

/// Whether manual objects may classify where their label is only in the outer ring of the
/// 4x4x4 neighbourhood (the B-spline indicator at a threshold below kBSplineRingBound).
inline bool WideIndicator(const RenderSettings& s)
{
  return s.Attributes == AttributeKernel::CubicBSpline && s.AttributeThreshold < kBSplineRingBound;
}

struct CameraDesc
{
  /// Normalized device coordinates (x, y, z in [-1,1], OpenGL convention) to world.
  dmat4 NdcToWorld{ 1.0 };
  /// World to NDC, for the depth of hits: window depth = (z_ndc + 1) / 2.
  dmat4 WorldToNdc{ 1.0 };
  bool Parallel = false;
  dvec3 Position{ 0, 0, 1 };
};

struct Frame
{
  static constexpr int MaxVolumes = 4;
  std::array<VolumeView, MaxVolumes> Gray{};
  int NumberOfVolumes = 1;
  LabelView Labels;
  /// index space -> world (vtkVolume matrix × image index-to-physical matrix) and its inverse.
  dmat4 IndexToWorld{ 1.0 };
  dmat4 WorldToIndex{ 1.0 };
  std::vector<ObjectDesc> Objects;
  std::vector<LightDesc> Lights;
  CameraDesc Camera;
  RenderSettings Settings;
  /// Image size in pixels; pixel (i, j) is the ray through the NDC point of its centre.
  int Width = 0, Height = 0;
  /// Optional window depth per pixel (Width*Height, bottom row first): rays end there.
  const float* DepthLimit = nullptr;
  /// Benchmark aid (the oracle of empty-space skipping): per pixel, the world position and the
  /// window depth (1: none) of the first surface a previous frame of the same view found. Each
  /// ray then starts a sample before the macro-cell of that point (rays that found none are not
  /// cast), which
  /// bounds what better skipping could still win; the image is the same for the same view.
  const double* OraclePosition = nullptr;
  const float* OracleDepth = nullptr;
  std::vector<ClipPlane> ClippingPlanes;
  /// VTK cropping: planes xmin, xmax, ymin, ymax, zmin, zmax in data (physical) coordinates
  /// and the bit mask of the 27 visible regions (bit = x + 3y + 9z, 0 = below the min plane).
  bool Cropping = false;
  double CroppingPlanes[6] = { 0, 0, 0, 0, 0, 0 };
  int CroppingRegionFlags = 0;
  /// world -> data (physical) coordinates: the inverse of the vtkVolume matrix (for cropping).
  dmat4 WorldToData{ 1.0 };
  /// Optional RGB(A) colour volume (unsigned char, Components 3 or 4) on the label map's grid.
  const unsigned char* ColorData = nullptr;
  int ColorComponents = 0;
  index_t ColorInc[3] = { 0, 0, 0 };
  float Background[4] = { 0, 0, 0, 0 };
};

/// Output buffers, each optional (nullptr: not written). Width*Height pixels, bottom row first.
struct Buffers
{
  unsigned char* Color = nullptr; // RGBA, straight alpha
  double* Position = nullptr;     // world xyz of the visible surface (NaN-free: 0 where none)
  float* Normal = nullptr;        // world unit normal toward the viewer (0 where none)
  std::int32_t* Label = nullptr;  // label value of the hit object; 0 where none
  float* Depth = nullptr;         // window depth in [0,1]; 1 where none
};

/// Per-frame counters, summed over tiles in tile order (deterministic).
struct Statistics
{
  std::uint64_t Rays = 0;
  std::uint64_t Samples = 0;
  std::uint64_t Interpolations = 0;   // gray-value interpolations (all volumes)
  std::uint64_t Reclassifications = 0; // samples whose neighbourhood held a table label
  std::uint64_t AmbiguousSamples = 0;  // counter >= 2
  std::uint64_t AttributeInterpolations = 0;
  std::uint64_t RefinementSteps = 0;
  std::uint64_t Hits = 0;
  std::uint64_t SkippedCells = 0;  // leaps over blocks of inactive macro-cells
  std::uint64_t EmptySamples = 0;  // samples in cells where no object can classify (not interpolated)
  std::uint64_t UnbracketedRoots = 0; // refinement fell back to the sample (no sign change)
  std::uint64_t ZeroGradients = 0;    // fallback normals
  std::uint64_t ShadowRays = 0;
  std::uint64_t ShadowSamples = 0;
  std::uint64_t ColorFetches = 0;
  std::uint64_t ClippedRays = 0; // rays whose interval a clipping plane or cropping changed
  std::uint64_t CulledRays = 0;  // rays outside the footprint of the active cells (not cast)
  std::uint64_t ProfiledRays = 0;
  /// Cycles spent per stage on the profiled rays (see Stage).
  std::uint64_t StageCycles[7] = {};
  void Add(const Statistics& o);
};

/// The stages of the paper's §3.3 breakdown, plus shadows.
enum Stage
{
  StageTraversal = 0, ///< ray setup, stepping, empty-space skipping
  StageAttributes,    ///< labels of the neighbourhood, reclassification
  StageInterpolation, ///< gray-value interpolation
  StageGradient,      ///< the normal at the surface point
  StageSurface,       ///< locating the surface between two samples
  StageShading,       ///< lights, colour volume, compositing
  StageShadows,       ///< shadow rays
  NumberOfStages
};

} // namespace avol

#endif
