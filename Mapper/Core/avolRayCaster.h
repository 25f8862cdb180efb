// avolRayCaster.h: the CPU ray caster of attributed (labelled) volumes.
//
// One RayCaster per mapper. Prepare() takes a Frame, validates it, and rebuilds only what the
// change needs: the label lookup table and the active macro-cells when the object table
// changed, the macro-cell statistics when the data changed (the caller says so with
// InvalidateData). It then selects, once per frame, the kernel specialized for the frame's
// scalar types and features. RenderTile() may then be called for any tiles, in any order, from
// any number of threads: it reads only the prepared state, so the image does not depend on
// the tiling or the thread count.
#ifndef avolRayCaster_h
#define avolRayCaster_h

#include "avolFrame.h"
#include "avolMacroCells.h"
#include "avolParallel.h"

#include <array>
#include <limits>
#include <memory>
#include <string>

namespace avol
{

/// Longest ray, in samples: a bound on every march whatever the input. Prepare refuses a
/// sample distance that would need more samples along the volume's longest line.
constexpr std::int64_t MaxSamplesPerRay = std::int64_t(1) << 24;

/// The longest diagonal of the volume's domain of interpolation, in world units (the frame's
/// IndexToWorld and label dimensions): no ray inside it is longer.
double LongestDiagonal(const Frame& frame);

struct Tile
{
  int X0, Y0, X1, Y1; ///< pixels [X0, X1) x [Y0, Y1)
};

class RayCaster
{
public:
  RayCaster();
  ~RayCaster();
  RayCaster(const RayCaster&) = delete;
  RayCaster& operator=(const RayCaster&) = delete;

  /// The threads Prepare may divide its work among (none by default); the results do not
  /// depend on them.
  void SetParallelism(const Parallelism& parallel) { this->Par = parallel; }
  /// The data (any array of the frame) changed: macro-cell statistics are rebuilt.
  void InvalidateData() { this->DataValid = false; }
  /// Validates the frame and prepares rendering. Returns an empty string, or a message saying
  /// what is wrong with the frame, or Aborted when the parallelism's Progress stopped it
  /// (nothing may be rendered then; the next Prepare finishes the work).
  std::string Prepare(const Frame& frame);
  static constexpr const char* Aborted = "aborted";
  /// Renders pixels of the prepared frame. Thread-safe for disjoint tiles.
  void RenderTile(const Tile& tile, const Buffers& out, Statistics& stats) const;

  const Frame& GetFrame() const { return this->F; }
  /// Name of the kernel Prepare selected (for statistics and tests).
  const char* GetKernelName() const { return this->KernelName; }
  std::size_t GetCacheMemorySize() const;
  /// How often the macro-cell statistics (data) and the lookup table / active cells (table)
  /// were rebuilt: MTime-driven caching is tested with these.
  int GetDataBuilds() const { return this->DataBuilds; }
  int GetTableBuilds() const { return this->TableBuilds; }

  /// What the kernels read; public for the kernels, not part of the API.
  struct Object
  {
    float Lower, Upper;
    int Volume;
    bool Manual, Drawn; // Drawn: visible with opacity > 0
    float Opacity;
    vec3 Color;
    float Ambient, Diffuse, Specular, SpecularPower;
    std::int64_t Label;
    bool ColorClass;       // classified by an RGB ellipsoid (ObjectDesc::ColorClass)
    glm::mat3 ColorMetric; // its metric and centre
    vec3 ColorCentre;
    // Surface location stops where |g - threshold| < Tolerance (RenderSettings::Tolerance times
    // ToleranceWidths[] of the object).
    float Tolerance;
  };
  struct State;
  using TileKernel = void (*)(const RayCaster&, const Tile&, const Buffers&, Statistics&);

  Frame F;
  std::vector<Object> Objects;       // [0] = unclassified
  std::vector<std::uint16_t> Lut;    // label - Frame.Labels.Range[0] -> object index
  MacroCells Cells;
  dmat3 NormalMatrix{ 1.0 };         // index-space gradient -> world normal
  dvec3 FaceNormal[3];               // unit world normal of the index planes x_a = const
  // An index-space gradient shorter than this is zero (rounding noise of a flat or symmetric
  // neighbourhood): 1e-5 of the volume's gray range per voxel (and of the values the gradient
  // comes from: FlatBound); the indicator's is 1e-5.
  float FlatGradient[Frame::MaxVolumes] = {};
  // The gray range each object's tolerance is a fraction of: that of the voxels holding its
  // label, per 4^3 block, without a few blocks' outliers (ObjectGrayRanges in the .cxx: a value
  // far from the object, or an isolated spike such as a no-data marker, does not coarsen it,
  // and other objects do not change it, neither their values nor their labels), else of its
  // whole volume. Per object of Objects; recomputed when the table or the data changes.
  std::vector<double> ToleranceWidths;
  std::vector<std::array<double, 2>> OwnRanges; // ObjectGrayRanges of each object
  std::vector<std::int64_t> RangesFor;          // the labels and volumes they were scanned for
  double DomainLo[3] = {}, DomainHi[3] = {};
  /// The viewing rays as functions of the pixel's NDC point (x, y): the homogeneous world
  /// points x W[0] + y W[1] + W[2] (near plane) and + W[3] (far plane), the same in index space
  /// with I (index -> world is affine: the same w).
  glm::dvec4 RayW[4], RayI[4];
  double PixelToNdc[2] = { 1.0, 1.0 }; // 2 / Width, 2 / Height: pixel i's NDC x is (i + 0.5) of it - 1
  double VoxelSize = 1; // smallest voxel edge in world units
  unsigned char BackgroundBytes[4] = {}; // Frame::Background as the colour buffer stores it
  /// The image-space footprint of the active macro-cells (MacroCells::ActiveBoxes), per tile
  /// of FootprintTile^2 pixels: the least distance, beyond the near plane (along its unit
  /// normal FootprintNormal), of an active box whose projection covers the tile; +inf where
  /// none does. A ray of the tile with unit direction d reaches no sample of an active cell
  /// before t = depth / dot(d, FootprintNormal) (FootprintStartOf): every sample before lies
  /// in inactive cells, which the march would leap anyway, so the ray may start there, and a
  /// ray of a tile at +inf is background without being cast. Made by Prepare for every frame
  /// with empty-space skipping; empty (no bound) without.
  static constexpr int FootprintTile = 4;
  std::vector<float> Footprint;
  int FootprintTiles[2] = { 0, 0 };
  dvec3 FootprintNormal{ 0.0 };
  double FootprintDepth(int i, int j) const
  {
    return this->Footprint.empty()
      ? -std::numeric_limits<double>::infinity()
      : this->Footprint[std::size_t(j / FootprintTile) * this->FootprintTiles[0] + i / FootprintTile];
  }
  /// The ray parameter before which a ray of world direction `dir` meets no active cell.
  double FootprintStartOf(double depth, const dvec3& dir) const
  {
    const double c = glm::dot(dir, this->FootprintNormal);
    return depth > 0 && c > 0 ? depth / std::min(c, 1.0) : depth;
  }
  // Some object is not classified by a gray range: manual (label indicator) or an RGB
  // ellipsoid. Selects the kernels that test for those (a compile-time feature).
  bool HasManual = false;
  bool MultiVolume = false;

private:
  Parallelism Par;
  bool DataValid = false;
  int DataBuilds = 0, TableBuilds = 0;
  // The table the lookup table and active cells were made for (only the fields they use).
  std::vector<ObjectDesc> ActivatedFor;
  bool TableValid = false; // false: the table's part is to be made again (a stopped Prepare)
  bool BitsWide = false; // WideIndicator of the frame the cell bits are computed for
  std::int64_t LutRange[2] = { 1, 0 };
  TileKernel Kernel = nullptr;
  const char* KernelName = "";
  void SelectKernel();
  void PrepareFootprint();
};

} // namespace avol

#endif
