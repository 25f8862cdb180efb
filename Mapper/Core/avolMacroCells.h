// avolMacroCells.h: empty-space skipping for labelled volumes.
//
// The volume is cut into cells of Size^3 interpolation cells. For every cell we record, over
// the voxels any sample inside it can touch (the cell's voxels plus a margin of one voxel below
// and two above, enough for the 2x2x2 and the 4x4x4 B-spline neighbourhoods):
//  - which labels occur (a 64-bit signature: bit = hash(label) mod 64), and
//  - the range [min, max] of each classification volume (NaN ignored),
//  - the cell's label if it is the only one there (the march then needs no label loads).
//
// Finer, for the interpolation cells inside active macro-cells, one bit per cell: can any object
// of the table (drawn or hidden) classify somewhere in it, i.e. does the gray range of the 8
// corners meet the range of an object whose label is at a corner (manual and colour objects:
// is its label at a corner)? A 0 means every sample of that cell classifies as nothing, exactly
// (trilinear weights are convex), so the march need not interpolate there. The bits depend on
// the table and are computed lazily, per macro-cell, by the kernel that first needs them.
// These depend only on the data and are rebuilt when it changes. Which cells are *active*
// depends on the object table: a cell is active when one of its labels belongs to a visible
// object that can be classified there (manual objects always; threshold objects when their
// range meets the cell's gray range, which bounds every interpolated value because trilinear
// and B-spline weights are convex). A ray may leap over inactive cells: no visible object can
// be found in them.
//
// To leap far in few steps, every cell also stores its Chebyshev distance (in cells, capped at
// 255) to the nearest active cell: 0 for an active cell, d > 0 when every cell within d - 1 of
// it is inactive, so a ray may leave the whole (2d - 1)^3 block of cells in one step.
//
// For the image-space footprint (RayCaster), the active cells are also summarized as boxes:
// per block of BlockSize^3 cells, the bounds of its active cells.
#ifndef avolMacroCells_h
#define avolMacroCells_h

#include "avolFrame.h"
#include "avolParallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <memory>
#include <vector>

namespace avol
{

inline unsigned LabelBit(std::int64_t label)
{
  return unsigned((std::uint64_t(label) * 0x9E3779B97F4A7C15ull) >> 58);
}

/// Whether a float range [lo, hi] of voxel values meets an object's [lower, upper] once
/// widened by the few ulps a float interpolation may overshoot its corners' range.
inline bool RangeMeets(float lo, float hi, float lower, float upper)
{
  const float slack = 1e-5f * std::max(std::fabs(lo), std::fabs(hi));
  return !(hi + slack < lower || lo - slack > upper);
}

class MacroCells
{
public:
  static constexpr int Size = 4;

  /// Scans the data (labels and each classification volume); `par` divides the scan and hears
  /// its progress. False: stopped by par.Progress (the cells are incomplete: build them again).
  bool Build(const LabelView& labels, const VolumeView* gray, int numberOfVolumes, const Parallelism& par = Parallelism());
  /// Marks the active cells for a table (objects[0] is the "unclassified" placeholder); `par`
  /// divides the work and hears its progress. False: stopped by par.Progress (the cells are
  /// partly activated: activate them again before any frame).
  bool Activate(const std::vector<ObjectDesc>& objects, const Parallelism& par = Parallelism());

  const int* CellDims() const { return this->Dims; }
  /// Chebyshev distance of a cell to the nearest active cell (0: active; at most MaxLeap).
  int Leap(std::size_t index) const { return this->Distance[index]; }
  static constexpr int MaxLeap = 255;
  /// The one label of every voxel a sample of the cell can touch, as an offset from the label
  /// range's minimum (the label lookup's index), or Mixed.
  static constexpr std::uint32_t Mixed = 0xffffffffu;
  std::uint32_t UniformLabel(std::size_t index) const { return this->Uniform[index]; }
  /// What a cell records of the data (for tests and diagnostics): its labels' signature, and
  /// the range of classification volume v over its voxels.
  std::uint64_t LabelSignature(std::size_t index) const { return this->Signature[index]; }
  void GrayRange(std::size_t index, int v, float& lo, float& hi) const
  {
    lo = this->Min[std::size_t(v) * this->Signature.size() + index];
    hi = this->Max[std::size_t(v) * this->Signature.size() + index];
  }
  /// Index of a cell in the per-cell arrays.
  std::size_t Index(const int cell[3]) const
  {
    return (std::size_t(cell[2]) * this->Dims[1] + cell[1]) * this->Dims[0] + cell[0];
  }
  /// The classifiable bits of the Size^3 interpolation cells of macro-cell `index` (bit
  /// x + 4y + 16z of the base voxel's offset in the cell), computed by `compute()` on first
  /// use after each Activate. Safe from any number of threads: a cell two threads reach at
  /// once is computed twice, to the same bits.
  template <class Compute>
  AVOL_INLINE std::uint64_t CellBits(std::size_t index, Compute&& compute) const
  {
    if (this->Ready[index].load(std::memory_order_acquire))
    {
      return this->Words[index].load(std::memory_order_relaxed);
    }
    return this->StoreCellBits(index, compute);
  }
  /// Whether cell `index`'s classifiable bits were computed since they were last forgotten,
  /// and what they are (for tests and diagnostics).
  bool KnownCellBits(std::size_t index, std::uint64_t& bits) const
  {
    if (!this->Ready || !this->Ready[index].load(std::memory_order_acquire))
    {
      return false;
    }
    bits = this->Words[index].load(std::memory_order_relaxed);
    return true;
  }
  /// Forgets every cell's classifiable bits (Activate does it too): for a change of what the
  /// kernels' ComputeCellBits depends on beyond the table (WideIndicator).
  void ResetCellBits(const Parallelism& par = Parallelism());
  /// A box of cells, [Lo, Hi] inclusive, in cell coordinates.
  struct Box
  {
    std::uint16_t Lo[3], Hi[3];
    /// The index-space box holding every sample position whose interpolation cell lies in the
    /// box's cells, with Spare to spare for rounding (a ray's sample positions are exact to
    /// about 1e-10 voxel). A sample of cell c lies in [c Size, (c + 1) Size], except in the
    /// first cell along an axis, which also holds the samples of the domain below 0
    /// (`domainLo`: -0.5 on a single-sample axis), whose base voxel is clamped to 0.
    static constexpr double Spare = 1.0 / 64;
    void IndexBounds(const double domainLo[3], double lo[3], double hi[3]) const
    {
      for (int a = 0; a < 3; ++a)
      {
        lo[a] = (this->Lo[a] == 0 ? std::min(domainLo[a], 0.0) : double(this->Lo[a]) * Size) - Spare;
        hi[a] = double(this->Hi[a] + 1) * Size + Spare;
      }
    }
  };
  /// Cells per block edge of the active boxes.
  static constexpr int BlockSize = 2;
  /// One box per block of BlockSize^3 cells with an active cell: the bounds of its active
  /// cells. Every sample of an active cell lies in one of them. Rebuilt by Activate.
  const std::vector<Box>& ActiveBoxes() const { return this->Boxes; }
  /// Whether ActiveBoxes holds them all (not for grids of more than 65535 cells along an axis).
  bool HasActiveBoxes() const { return this->BoxesValid; }
  bool Empty() const { return this->Signature.empty(); }
  std::size_t NumberOfCells() const { return this->Signature.size(); }
  std::size_t MemorySize() const;

private:
  /// CellBits' first use of a cell, out of the march's loops.
  template <class Compute>
  AVOL_NOINLINE std::uint64_t StoreCellBits(std::size_t index, Compute& compute) const
  {
    const std::uint64_t bits = compute();
    this->Words[index].store(bits, std::memory_order_relaxed);
    this->Ready[index].store(1, std::memory_order_release);
    return bits;
  }

  /// Whether a visible object (objects by signature bit) can be classified in cell c.
  bool ActiveFor(std::size_t c, const std::vector<const ObjectDesc*> byBit[64]) const;
  bool ComputeLeaps(const Parallelism& par);
  bool ComputeBoxes(const Parallelism& par);

  int Dims[3] = { 0, 0, 0 };
  int NumberOfVolumes = 0;
  std::vector<std::uint64_t> Signature;
  std::vector<std::uint32_t> Uniform; // UniformLabel() of every cell
  std::vector<float> Min, Max; // [volume][cell]
  std::vector<std::uint8_t> Distance; // Leap() of every cell
  std::vector<Box> Boxes;             // ActiveBoxes()
  bool BoxesValid = false;
  // CellBits() of every cell, filled on demand during the frames.
  std::unique_ptr<std::atomic<std::uint64_t>[]> Words;
  std::unique_ptr<std::atomic<std::uint8_t>[]> Ready;
};

} // namespace avol

#endif
