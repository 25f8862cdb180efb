#include "avolMacroCells.h"

#include "avolDispatch.h"

#include <algorithm>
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

template <class L>
void ScanLabels(const LabelView& v, const int cdims[3], std::vector<std::uint64_t>& sig,
  std::vector<std::uint32_t>& uniform)
{
  const L* data = static_cast<const L*>(v.Data);
  for (int cz = 0; cz < cdims[2]; ++cz)
  {
    int z0, z1;
    VoxelSpan(cz, v.Dims[2], z0, z1);
    for (int cy = 0; cy < cdims[1]; ++cy)
    {
      int y0, y1;
      VoxelSpan(cy, v.Dims[1], y0, y1);
      for (int cx = 0; cx < cdims[0]; ++cx)
      {
        int x0, x1;
        VoxelSpan(cx, v.Dims[0], x0, x1);
        std::uint64_t bits = 0;
        // Runs of equal labels are the rule: hash only when the label changes.
        std::int64_t last = std::numeric_limits<std::int64_t>::min();
        int changes = 0;
        for (int z = z0; z <= z1; ++z)
        {
          for (int y = y0; y <= y1; ++y)
          {
            const L* row = data + z * v.Inc[2] + y * v.Inc[1];
            for (int x = x0; x <= x1; ++x)
            {
              const std::int64_t l = row[x * v.Inc[0]];
              if (l != last)
              {
                bits |= std::uint64_t(1) << LabelBit(l);
                last = l;
                ++changes;
              }
            }
          }
        }
        const std::size_t c = (std::size_t(cz) * cdims[1] + cy) * cdims[0] + cx;
        sig[c] = bits;
        uniform[c] = changes == 1 ? std::uint32_t(last - v.Range[0]) : MacroCells::Mixed;
      }
    }
  }
}

template <class T>
void ScanRange(const VolumeView& v, const int cdims[3], float* mn, float* mx)
{
  const T* data = static_cast<const T*>(v.Data);
  for (int cz = 0; cz < cdims[2]; ++cz)
  {
    int z0, z1;
    VoxelSpan(cz, v.Dims[2], z0, z1);
    for (int cy = 0; cy < cdims[1]; ++cy)
    {
      int y0, y1;
      VoxelSpan(cy, v.Dims[1], y0, y1);
      for (int cx = 0; cx < cdims[0]; ++cx)
      {
        int x0, x1;
        VoxelSpan(cx, v.Dims[0], x0, x1);
        float lo = std::numeric_limits<float>::infinity(), hi = -lo;
        for (int z = z0; z <= z1; ++z)
        {
          for (int y = y0; y <= y1; ++y)
          {
            const T* row = data + z * v.Inc[2] + y * v.Inc[1];
            for (int x = x0; x <= x1; ++x)
            {
              const float g = float(row[x * v.Inc[0]]);
              // NaN fails both comparisons and is ignored; +-Inf widen the range (an
              // interpolation touching them is not finite, and classifies as nothing).
              lo = g < lo ? g : lo;
              hi = g > hi ? g : hi;
            }
          }
        }
        const std::size_t c = (std::size_t(cz) * cdims[1] + cy) * cdims[0] + cx;
        mn[c] = lo;
        mx[c] = hi;
      }
    }
  }
}
} // namespace

void MacroCells::Build(const LabelView& labels, const VolumeView* gray, int numberOfVolumes)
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
  this->ResetCellBits();
  DispatchLabel(labels.Type, [&](auto tag) { ScanLabels<decltype(tag)>(labels, this->Dims, this->Signature, this->Uniform); });
  for (int v = 0; v < numberOfVolumes; ++v)
  {
    DispatchScalar(gray[v].Type, [&](auto tag) {
      ScanRange<decltype(tag)>(gray[v], this->Dims, this->Min.data() + v * n, this->Max.data() + v * n);
    });
  }
}

void MacroCells::Activate(const std::vector<ObjectDesc>& objects)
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
  const std::size_t n = this->Signature.size();
  for (std::size_t c = 0; c < n; ++c)
  {
    bool active = false;
    for (std::uint64_t bits = this->Signature[c]; bits && !active; bits &= bits - 1)
    {
      for (const ObjectDesc* o : byBit[__builtin_ctzll(bits)])
      {
        if (o->Manual || o->ColorClass)
        {
          active = true;
          break;
        }
        // The kernel compares float values with float bounds.
        if (RangeMeets(this->Min[o->Volume * n + c], this->Max[o->Volume * n + c], float(o->Lower), float(o->Upper)))
        {
          active = true;
          break;
        }
      }
    }
    this->Distance[c] = active ? 0 : MaxLeap;
  }
  this->ComputeLeaps();
  this->ComputeBoxes();
  this->ResetCellBits();
}

void MacroCells::ComputeBoxes()
{
  this->Boxes.clear();
  this->BoxesValid = this->Dims[0] <= 65535 && this->Dims[1] <= 65535 && this->Dims[2] <= 65535;
  if (!this->BoxesValid)
  {
    return;
  }
  constexpr int B = BlockSize;
  for (int bz = 0; bz < this->Dims[2]; bz += B)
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
        this->Boxes.push_back(box);
      }
    }
  }
  this->Boxes.shrink_to_fit();
}

void MacroCells::ResetCellBits()
{
  for (std::size_t c = 0; c < this->Signature.size(); ++c)
  {
    this->Ready[c].store(0, std::memory_order_relaxed);
  }
}

void MacroCells::ComputeLeaps()
{
  // The L-infinity distance transform is separable: D = min over active y of
  // max(|dx|, |dy|, |dz|), so per axis in turn D_a(x) = min over x' on x's line of
  // max(|x_a - x'_a|, D_{a-1}(x')), starting from 0 (active) and MaxLeap (inactive).
  const std::size_t stride[3] = { 1, std::size_t(this->Dims[0]), std::size_t(this->Dims[0]) * this->Dims[1] };
  std::vector<std::uint8_t> line;
  for (int a = 0; a < 3; ++a)
  {
    const int n = this->Dims[a], u = (a + 1) % 3, v = (a + 2) % 3;
    line.resize(std::size_t(n));
    for (int j = 0; j < this->Dims[v]; ++j)
    {
      for (int i = 0; i < this->Dims[u]; ++i)
      {
        std::uint8_t* first = this->Distance.data() + i * stride[u] + j * stride[v];
        for (int x = 0; x < n; ++x)
        {
          line[x] = first[x * stride[a]];
        }
        for (int x = 0; x < n; ++x)
        {
          int best = line[x];
          // Candidates at offset r cost at least r: stop once r reaches the best so far.
          for (int r = 1; r < best; ++r)
          {
            const int lo = x - r >= 0 ? std::max<int>(r, line[x - r]) : MaxLeap;
            const int hi = x + r < n ? std::max<int>(r, line[x + r]) : MaxLeap;
            best = std::min(best, std::min(lo, hi));
          }
          first[x * stride[a]] = std::uint8_t(best);
        }
      }
    }
  }
}

std::size_t MacroCells::MemorySize() const
{
  return this->Signature.size() * sizeof(std::uint64_t) + this->Distance.size() +
    this->Uniform.size() * sizeof(std::uint32_t) + this->Signature.size() * (sizeof(std::uint64_t) + 1) +
    (this->Min.size() + this->Max.size()) * sizeof(float) + this->Boxes.capacity() * sizeof(Box);
}

} // namespace avol
