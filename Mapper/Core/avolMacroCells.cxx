#include "avolMacroCells.h"

#include "avolDispatch.h"

#include <algorithm>
#include <functional>
#include <cmath>
#include <limits>

namespace avol
{

namespace
{
// Voxels a sample of cell c (along one axis) can touch: [c*S - 1, c*S + S + 1], clipped.
void VoxelSpan(int c, int dim, int& lo, int& hi)
{
  lo = std::max(c * MacroCells::Size - 1, 0);
  hi = std::min(c * MacroCells::Size + MacroCells::Size + 1, dim - 1);
}

// What a cell records of its voxels, accumulated voxel by voxel (Add) or from partial results
// over disjoint voxels (Merge); a default-constructed one has seen nothing.
template <class L>
struct LabelSummary
{
  std::uint64_t Bits = 0;
  std::int64_t Lo = std::numeric_limits<std::int64_t>::max(), Hi = std::numeric_limits<std::int64_t>::min();
  std::int64_t Last = std::numeric_limits<std::int64_t>::min(); // runs of equal labels are the rule

  void Add(L value)
  {
    const std::int64_t l = value;
    if (l != this->Last)
    {
      this->Bits |= std::uint64_t(1) << LabelBit(l);
      this->Lo = std::min(this->Lo, l);
      this->Hi = std::max(this->Hi, l);
      this->Last = l;
    }
  }
  void Merge(const LabelSummary& o)
  {
    this->Bits |= o.Bits;
    this->Lo = std::min(this->Lo, o.Lo);
    this->Hi = std::max(this->Hi, o.Hi);
  }
};

template <class T>
struct RangeSummary
{
  float Lo = std::numeric_limits<float>::infinity(), Hi = -std::numeric_limits<float>::infinity();

  void Add(T value)
  {
    const float g = float(value);
    // NaN fails both comparisons and is ignored; +-Inf widen the range (an interpolation
    // touching them is not finite, and classifies as nothing).
    this->Lo = g < this->Lo ? g : this->Lo;
    this->Hi = g > this->Hi ? g : this->Hi;
  }
  void Merge(const RangeSummary& o)
  {
    this->Lo = o.Lo < this->Lo ? o.Lo : this->Lo;
    this->Hi = o.Hi > this->Hi ? o.Hi : this->Hi;
  }
};

/// The summaries of the spans [c Size - 1, c Size + Size + 1] (VoxelSpan) of cells c = 0..count-1
/// along `lanes` lines of `length` items each, lane by lane: out[c * lanes + lane], from
/// `add(summary, item, lane)`. Span c is the group [c Size - 1, c Size + Size - 2] and the first
/// three items of group c + 1 (clipped to the line), whose summary also starts group c + 1's:
/// every item is added once and each span takes one merge (the spans overlap by three items:
/// adding each span's own read them (Size + 3) / Size times, 1.75 for 4). `heads`: scratch of
/// `lanes` summaries. The items of a group are taken for all lanes in turn.
template <class Summary, class Add>
void SummarizeSpans(int count, int length, std::size_t lanes, Summary* out, std::vector<Summary>& heads, Add&& add)
{
  static_assert(MacroCells::Size >= 3, "a span's overlap lies in the next group");
  constexpr int S = MacroCells::Size;
  const int last = length - 1;
  heads.assign(lanes, Summary()); // group c's first three items, [c S - 1, c S + 1] (clipped)
  for (int i = 0; i <= std::min(1, last); ++i)
  {
    for (std::size_t l = 0; l < lanes; ++l)
    {
      add(heads[l], i, l);
    }
  }
  for (int c = 0; c < count; ++c)
  {
    Summary* group = out + std::size_t(c) * lanes;
    for (std::size_t l = 0; l < lanes; ++l)
    {
      group[l] = heads[l];
      heads[l] = Summary();
    }
    for (int i = c * S + 2; i <= std::min(c * S + S - 2, last); ++i) // the rest of group c
    {
      for (std::size_t l = 0; l < lanes; ++l)
      {
        add(group[l], i, l);
      }
    }
    for (int i = c * S + S - 1; i <= std::min(c * S + S + 1, last); ++i) // group c + 1's first three
    {
      for (std::size_t l = 0; l < lanes; ++l)
      {
        add(heads[l], i, l);
      }
    }
    for (std::size_t l = 0; l < lanes; ++l)
    {
      group[l].Merge(heads[l]);
    }
  }
}

/// SummarizeSpans along one row of voxels (x increment `step`), its summaries held in registers.
template <class Summary, class T>
void SummarizeRow(const T* row, index_t step, int length, int count, Summary* out)
{
  constexpr int S = MacroCells::Size;
  const int last = length - 1;
  Summary head;
  for (int x = 0; x <= std::min(1, last); ++x)
  {
    head.Add(row[x * step]);
  }
  // The cells whose span lies inside the row, unrolled (all but the last).
  static_assert(S == 4, "the unrolled spans are of cells of 4");
  const int inside = last >= S + 1 ? std::min(count, (last - S - 1) / S + 1) : 0;
  for (int c = 0; c < inside; ++c)
  {
    const T* at = row + index_t(c * S + 2) * step;
    Summary group = head, next;
    group.Add(at[0]);
    next.Add(at[step]);
    next.Add(at[2 * step]);
    next.Add(at[3 * step]);
    group.Merge(next);
    out[c] = group;
    head = next;
  }
  for (int c = inside; c < count; ++c)
  {
    Summary group = head, next;
    for (int x = c * S + 2; x <= std::min(c * S + S - 2, last); ++x)
    {
      group.Add(row[x * step]);
    }
    for (int x = c * S + S - 1; x <= std::min(c * S + S + 1, last); ++x)
    {
      next.Add(row[x * step]);
    }
    group.Merge(next);
    out[c] = group;
    head = next;
  }
}

/// Summarizes, for the cells of slabs [cz0, cz1) (`cells`: theirs, from slab cz0 on), the voxels
/// any of their samples can touch (VoxelSpan along each axis). The spans of neighbouring cells
/// overlap (Size + 3 voxels each), so the reduction is separable: along x per voxel row, then
/// along y per slice (SummarizeSpans, each voxel and each row's summary taken once), then each
/// slice is merged into the cells whose z span holds it. Slabs summarized apart read the 3
/// slices between them twice.
template <class Summary, class T>
void SummarizeCells(const T* data, const index_t inc[3], const int dims[3], const int cdims[3], int cz0, int cz1,
  std::vector<Summary>& cells)
{
  const std::size_t cx = std::size_t(cdims[0]), cy = std::size_t(cdims[1]);
  cells.clear();
  if (cz1 <= cz0)
  {
    return;
  }
  cells.assign(cx * cy * std::size_t(cz1 - cz0), Summary());
  std::vector<Summary> rows(std::size_t(dims[1]) * cx), slice(cy * cx), heads;
  int zLo, zHi, unused;
  VoxelSpan(cz0, dims[2], zLo, unused);
  VoxelSpan(cz1 - 1, dims[2], unused, zHi);
  for (int z = zLo; z <= zHi; ++z)
  {
    for (int y = 0; y < dims[1]; ++y)
    {
      SummarizeRow(data + z * inc[2] + y * inc[1], inc[0], dims[0], cdims[0], rows.data() + std::size_t(y) * cx);
    }
    SummarizeSpans(cdims[1], dims[1], cx, slice.data(), heads,
      [&rows, cx](Summary& s, int y, std::size_t i) { s.Merge(rows[std::size_t(y) * cx + i]); });
    // The cells whose span [c Size - 1, c Size + Size + 1] holds slice z (from one at or below
    // the first of them).
    const int first = std::max(std::max(z - MacroCells::Size - 1, 0) / MacroCells::Size, cz0);
    for (int c = first; c < cz1; ++c)
    {
      int z0, z1;
      VoxelSpan(c, dims[2], z0, z1);
      if (z0 > z)
      {
        break;
      }
      if (z > z1)
      {
        continue;
      }
      Summary* out = cells.data() + std::size_t(c - cz0) * cy * cx;
      for (std::size_t i = 0; i < cy * cx; ++i)
      {
        out[i].Merge(slice[i]);
      }
    }
  }
}

/// The labels' summary of the cells of slabs [cz0, cz1).
template <class L>
void ScanLabels(const LabelView& v, const int cdims[3], int cz0, int cz1, std::uint64_t* sig, std::uint32_t* uniform)
{
  std::vector<LabelSummary<L>> cells;
  SummarizeCells(static_cast<const L*>(v.Data), v.Inc, v.Dims, cdims, cz0, cz1, cells);
  const std::size_t first = std::size_t(cdims[0]) * cdims[1] * cz0;
  for (std::size_t c = 0; c < cells.size(); ++c)
  {
    sig[first + c] = cells[c].Bits;
    uniform[first + c] = cells[c].Lo == cells[c].Hi ? std::uint32_t(cells[c].Lo - v.Range[0]) : MacroCells::Mixed;
  }
}

/// A classification volume's range over the cells of slabs [cz0, cz1).
template <class T>
void ScanRange(const VolumeView& v, const int cdims[3], int cz0, int cz1, float* mn, float* mx)
{
  std::vector<RangeSummary<T>> cells;
  SummarizeCells(static_cast<const T*>(v.Data), v.Inc, v.Dims, cdims, cz0, cz1, cells);
  const std::size_t first = std::size_t(cdims[0]) * cdims[1] * cz0;
  for (std::size_t c = 0; c < cells.size(); ++c)
  {
    mn[first + c] = cells[c].Lo;
    mx[first + c] = cells[c].Hi;
  }
}
} // namespace

bool MacroCells::Build(const LabelView& labels, const VolumeView* gray, int numberOfVolumes, const Parallelism& par)
{
  for (int a = 0; a < 3; ++a)
  {
    // Cells are indexed by the base voxel of the interpolation cell, which is <= dims-2.
    const int cells = std::max(labels.Dims[a] - 1, 1);
    this->Dims[a] = (cells + Size - 1) / Size;
  }
  const std::size_t n = std::size_t(this->Dims[0]) * this->Dims[1] * this->Dims[2];
  this->NumberOfVolumes = numberOfVolumes;
  this->Signature.assign(n, 0);
  this->Uniform.assign(n, Mixed);
  this->Min.assign(n * numberOfVolumes, 0.f);
  this->Max.assign(n * numberOfVolumes, 0.f);
  this->Distance.assign(n, 0);
  this->Words.reset(new std::atomic<std::uint64_t>[n]);
  this->Ready.reset(new std::atomic<std::uint8_t>[n]);
  this->ResetCellBits(par);
  // One task per array and slab of at least 16 cells (at least as many slabs as threads; the
  // 3 voxel slices between two slabs are read twice: 5 %), for the progress reports.
  const int pieces = par.FinePieces(this->Dims[2], 16);
  return par.ForReporting(pieces * (1 + numberOfVolumes), [&](int task) {
    const int array = task / pieces, k = task % pieces;
    const int cz0 = int(Parallelism::Begin(k, pieces, this->Dims[2]));
    const int cz1 = int(Parallelism::Begin(k + 1, pieces, this->Dims[2]));
    if (array == 0)
    {
      DispatchLabel(labels.Type, [&](auto tag) {
        ScanLabels<decltype(tag)>(labels, this->Dims, cz0, cz1, this->Signature.data(), this->Uniform.data());
      });
      return;
    }
    const int v = array - 1;
    DispatchScalar(gray[v].Type, [&](auto tag) {
      ScanRange<decltype(tag)>(gray[v], this->Dims, cz0, cz1, this->Min.data() + v * n, this->Max.data() + v * n);
    });
  });
}

bool MacroCells::Activate(const std::vector<ObjectDesc>& objects, const Parallelism& par)
{
  // Objects by signature bit, visible ones only: hidden objects never make a cell active.
  std::vector<const ObjectDesc*> byBit[64];
  for (std::size_t o = 1; o < objects.size(); ++o)
  {
    if (objects[o].Visible && objects[o].Opacity > 0)
    {
      byBit[LabelBit(objects[o].Label)].push_back(&objects[o]);
    }
  }
  // Reported as it goes (the 2M cells of a 512^3 grid take about 30 ms, a 1024^3 grid's eight
  // times as many): the cells' activity by slabs of at least 16 cell slices, the first half of
  // the progress; the leaps' two passes, 0.7 and 0.9; the boxes, the rest.
  const std::size_t slice = std::size_t(this->Dims[0]) * this->Dims[1];
  const int pieces = par.FinePieces(this->Dims[2], 16);
  const bool active = par.Part(0.0, 0.5).ForReporting(pieces, [&](int k) {
    const std::size_t end = std::size_t(Parallelism::Begin(k + 1, pieces, this->Dims[2])) * slice;
    for (std::size_t c = std::size_t(Parallelism::Begin(k, pieces, this->Dims[2])) * slice; c < end; ++c)
    {
      this->Distance[c] = this->ActiveFor(c, byBit) ? 0 : MaxLeap;
    }
  });
  if (!active || !this->ComputeLeaps(par.Part(0.5, 0.9)) || !this->ComputeBoxes(par.Part(0.9, 1.0)))
  {
    return false;
  }
  this->ResetCellBits(par);
  return true;
}

bool MacroCells::ActiveFor(std::size_t c, const std::vector<const ObjectDesc*> byBit[64]) const
{
  const std::size_t n = this->Signature.size();
  for (std::uint64_t bits = this->Signature[c]; bits; bits &= bits - 1)
  {
    for (const ObjectDesc* o : byBit[__builtin_ctzll(bits)])
    {
      // The kernel compares float values with float bounds.
      if (o->Manual || o->ColorClass ||
        RangeMeets(this->Min[o->Volume * n + c], this->Max[o->Volume * n + c], float(o->Lower), float(o->Upper)))
      {
        return true;
      }
    }
  }
  return false;
}

bool MacroCells::ComputeBoxes(const Parallelism& par)
{
  this->Boxes.clear();
  this->BoxesValid = this->Dims[0] <= 65535 && this->Dims[1] <= 65535 && this->Dims[2] <= 65535;
  if (!this->BoxesValid)
  {
    return par.Report(1.0);
  }
  constexpr int B = BlockSize;
  // Slabs of blocks apart, then concatenated in slab order: the order of one pass.
  const int blocks = (this->Dims[2] + B - 1) / B;
  const int pieces = par.Pieces(blocks);
  std::vector<std::vector<Box>> found(pieces);
  const bool complete = par.ForReporting(pieces, [&](int k) {
    const int end = int(Parallelism::Begin(k + 1, pieces, blocks)) * B;
    for (int bz = int(Parallelism::Begin(k, pieces, blocks)) * B; bz < end; bz += B)
    {
      for (int by = 0; by < this->Dims[1]; by += B)
      {
        for (int bx = 0; bx < this->Dims[0]; bx += B)
        {
          int lo[3] = { this->Dims[0], this->Dims[1], this->Dims[2] }, hi[3] = { -1, -1, -1 };
          for (int z = bz; z < std::min(bz + B, this->Dims[2]); ++z)
          {
            for (int y = by; y < std::min(by + B, this->Dims[1]); ++y)
            {
              for (int x = bx; x < std::min(bx + B, this->Dims[0]); ++x)
              {
                const int c[3] = { x, y, z };
                if (this->Distance[this->Index(c)] == 0)
                {
                  for (int a = 0; a < 3; ++a)
                  {
                    lo[a] = std::min(lo[a], c[a]);
                    hi[a] = std::max(hi[a], c[a]);
                  }
                }
              }
            }
          }
          if (hi[0] < 0)
          {
            continue;
          }
          Box box;
          for (int a = 0; a < 3; ++a)
          {
            box.Lo[a] = std::uint16_t(lo[a]);
            box.Hi[a] = std::uint16_t(hi[a]);
          }
          found[k].push_back(box);
        }
      }
    }
  });
  if (!complete)
  {
    this->BoxesValid = false;
    return false;
  }
  std::size_t total = 0;
  for (const std::vector<Box>& f : found)
  {
    total += f.size();
  }
  this->Boxes.reserve(total);
  for (const std::vector<Box>& f : found)
  {
    this->Boxes.insert(this->Boxes.end(), f.begin(), f.end());
  }
  this->Boxes.shrink_to_fit();
  return true;
}

void MacroCells::ResetCellBits(const Parallelism& par)
{
  par.ForRanges((long long)(this->Signature.size()), [&](long long begin, long long end) {
    for (std::size_t c = std::size_t(begin); c < std::size_t(end); ++c)
    {
      this->Ready[c].store(0, std::memory_order_relaxed);
    }
  });
}

namespace
{
/// One forward raster pass of the chessboard distance transform over a grid of x-fastest
/// slices: each cell takes 1 + the least distance of its 13 neighbours visited before it (the
/// 9 of the previous slice, the 3 of the previous row, the previous cell), if less. The 9 are
/// the previous slice's 3x3 minimum (along x, then along y), the 3 that row's minimum along x:
/// a few vectorizable minima per cell instead of 13 bounds-checked loads.
void ForwardChessboardPass(std::uint8_t* d, const int dims[3])
{
  const int nx = dims[0], ny = dims[1];
  const std::size_t slice = std::size_t(nx) * ny;
  std::vector<std::uint8_t> alongX(slice), below(slice); // the previous slice's minima
  auto minAlongX = [nx](const std::uint8_t* row, std::uint8_t* out) {
    if (nx == 1)
    {
      out[0] = row[0];
      return;
    }
    out[0] = std::min(row[0], row[1]);
    for (int x = 1; x + 1 < nx; ++x)
    {
      out[x] = std::min(std::min(row[x - 1], row[x]), row[x + 1]);
    }
    out[nx - 1] = std::min(row[nx - 2], row[nx - 1]);
  };
  // 1 + a distance, saturated: 255 + 1 never wins over a cell's own 255 either.
  auto lower = [nx](std::uint8_t* row, const std::uint8_t* from) {
    for (int x = 0; x < nx; ++x)
    {
      row[x] = std::min(row[x], std::uint8_t(from[x] + (from[x] < 255)));
    }
  };
  std::vector<std::uint8_t> above(nx); // the previous row's minimum along x
  for (int z = 0; z < dims[2]; ++z)
  {
    std::uint8_t* s = d + z * slice;
    if (z > 0)
    {
      const std::uint8_t* prev = s - slice;
      for (int y = 0; y < ny; ++y)
      {
        minAlongX(prev + std::size_t(y) * nx, alongX.data() + std::size_t(y) * nx);
      }
      for (int y = 0; y < ny; ++y)
      {
        const std::uint8_t* lo = alongX.data() + std::size_t(std::max(y - 1, 0)) * nx;
        const std::uint8_t* mid = alongX.data() + std::size_t(y) * nx;
        const std::uint8_t* hi = alongX.data() + std::size_t(std::min(y + 1, ny - 1)) * nx;
        std::uint8_t* out = below.data() + std::size_t(y) * nx;
        for (int x = 0; x < nx; ++x)
        {
          out[x] = std::min({ lo[x], mid[x], hi[x] });
        }
      }
    }
    for (int y = 0; y < ny; ++y)
    {
      std::uint8_t* row = s + std::size_t(y) * nx;
      if (z > 0)
      {
        lower(row, below.data() + std::size_t(y) * nx);
      }
      if (y > 0)
      {
        minAlongX(row - nx, above.data());
        lower(row, above.data());
      }
      for (int x = 1; x < nx; ++x)
      {
        row[x] = std::uint8_t(std::min(int(row[x]), row[x - 1] + 1));
      }
    }
  }
}
} // namespace

bool MacroCells::ComputeLeaps(const Parallelism& par)
{
  // The Chebyshev (chessboard) distance to the active cells is the length of the shortest path
  // of steps to any of the 26 neighbours, and two raster passes find it exactly (Rosenfeld and
  // Pfaltz): forward, each cell takes 1 + the least distance of its 13 neighbours visited
  // before it; backward, of the other 13. A path to the nearest active cell can be chosen
  // monotone along each axis, so each of its pieces lies in one pass's direction. The backward
  // pass is the forward one over the grid mirrored through its centre, which reverses the
  // x-fastest array. Distances cap at MaxLeap (255).
  // Serial: each pass reports when it ends.
  std::uint8_t* d = this->Distance.data();
  ForwardChessboardPass(d, this->Dims);
  std::reverse(this->Distance.begin(), this->Distance.end());
  if (!par.Report(0.5))
  {
    return false;
  }
  ForwardChessboardPass(d, this->Dims);
  std::reverse(this->Distance.begin(), this->Distance.end());
  return par.Report(1.0);
}

std::size_t MacroCells::MemorySize() const
{
  return this->Signature.size() * sizeof(std::uint64_t) + this->Distance.size() +
    this->Uniform.size() * sizeof(std::uint32_t) + this->Signature.size() * (sizeof(std::uint64_t) + 1) +
    (this->Min.size() + this->Max.size()) * sizeof(float) + this->Boxes.capacity() * sizeof(Box);
}

} // namespace avol
