// avolRayCaster.cxx: Prepare (validation, lookup tables, caches) and the one dispatch per frame
// to the kernel of avolKernels.h specialized for the frame.
#include "avolRayCaster.h"

#include "avolDispatch.h"
#include "avolKernels.h"

#include <glm/gtc/matrix_access.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <sstream>

namespace avol
{

void Statistics::Add(const Statistics& o)
{
  this->Rays += o.Rays;
  this->Samples += o.Samples;
  this->Interpolations += o.Interpolations;
  this->Reclassifications += o.Reclassifications;
  this->AmbiguousSamples += o.AmbiguousSamples;
  this->AttributeInterpolations += o.AttributeInterpolations;
  this->RefinementSteps += o.RefinementSteps;
  this->Hits += o.Hits;
  this->SkippedCells += o.SkippedCells;
  this->EmptySamples += o.EmptySamples;
  this->UnbracketedRoots += o.UnbracketedRoots;
  this->ZeroGradients += o.ZeroGradients;
  this->ShadowRays += o.ShadowRays;
  this->ShadowSamples += o.ShadowSamples;
  this->ColorFetches += o.ColorFetches;
  this->ClippedRays += o.ClippedRays;
  this->CulledRays += o.CulledRays;
  this->ProfiledRays += o.ProfiledRays;
  for (int k = 0; k < NumberOfStages; ++k)
  {
    this->StageCycles[k] += o.StageCycles[k];
  }
}

namespace
{
bool SameClassification(const std::vector<ObjectDesc>& a, const std::vector<ObjectDesc>& b)
{
  if (a.size() != b.size())
  {
    return false;
  }
  for (std::size_t i = 0; i < a.size(); ++i)
  {
    const ObjectDesc &x = a[i], &y = b[i];
    if (x.Label != y.Label || x.Lower != y.Lower || x.Upper != y.Upper || x.Volume != y.Volume ||
      x.Manual != y.Manual || x.Visible != y.Visible || (x.Opacity > 0) != (y.Opacity > 0) ||
      x.ColorClass != y.ColorClass || (x.ColorClass && (x.ColorCentre != y.ColorCentre || x.ColorMetric != y.ColorMetric)))
    {
      return false;
    }
  }
  return true;
}

/// A gray range's width as a scale (of the surface tolerance, of the flat-gradient bound): 1
/// where the range is empty or not finite.
double UsableWidth(double width)
{
  return width > 0 && std::isfinite(width) ? width : 1.0;
}

/// The gray values of classification volume v where each object of `volume[o] == v` has its
/// label (lut: label - labelLo -> object), robust to a few outliers: per block of 4^3 voxels the
/// least and the greatest finite value of the object's own voxels, and of those the
/// (8 + 0.1 %)-th lowest minimum and highest maximum, at most an eighth in (an isolated spike,
/// e.g. a no-data marker, lies in at most 8 blocks). range[o] = { lo, hi }, left as it is for an
/// object without finite values. Neither another object's values nor its label change it.
/// `cells` (built from these labels) spare the labels of a block whose macro-cell has one label
/// (their spans hold the block): its voxels are that label's object's, or no object's of v.
template <class G, class L>
bool ObjectGrayRanges(const VolumeView& gv, const LabelView& lv, const MacroCells& cells,
  const std::vector<std::uint16_t>& lut, const std::vector<int>& volume, int v,
  std::vector<std::array<double, 2>>& range, const Parallelism& par)
{
  constexpr int B = 4;
  const G* gray = static_cast<const G*>(gv.Data);
  const L* labels = static_cast<const L*>(lv.Data);
  const std::size_t objects = volume.size();
  const int* d = lv.Dims;
  // The blocks' extremes per object, gathered by slabs of blocks apart (the k-th lowest and
  // highest below do not depend on their order), of at least 16 blocks for the progress reports.
  const int slabs = (d[2] + B - 1) / B;
  const int pieces = par.FinePieces(slabs, 16);
  std::vector<std::vector<std::vector<float>>> lows(pieces), highs(pieces);
  const bool complete = par.ForReporting(pieces, [&](int piece) {
    std::vector<std::vector<float>>& lo = lows[piece];
    std::vector<std::vector<float>>& hi = highs[piece];
    lo.resize(objects);
    hi.resize(objects);
    struct Entry
    {
      std::uint16_t Object;
      float Lo, Hi;
    };
    Entry block[B * B * B];
    const int end = int(Parallelism::Begin(piece + 1, pieces, slabs)) * B;
    const int* cd = cells.CellDims();
    for (int bz = int(Parallelism::Begin(piece, pieces, slabs)) * B; bz < end; bz += B)
      for (int by = 0; by < d[1]; by += B)
        for (int bx = 0; bx < d[0]; bx += B)
        {
          const int cell[3] = { bx / B, by / B, bz / B };
          const std::uint32_t uniform = cell[0] < cd[0] && cell[1] < cd[1] && cell[2] < cd[2]
            ? cells.UniformLabel(cells.Index(cell))
            : MacroCells::Mixed;
          if (uniform != MacroCells::Mixed)
          {
            const std::uint16_t o = std::size_t(uniform) < lut.size() ? lut[uniform] : 0;
            if (o == 0 || volume[o] != v)
            {
              continue;
            }
            float blockLo = std::numeric_limits<float>::infinity(), blockHi = -blockLo;
            for (int z = bz; z < std::min(bz + B, d[2]); ++z)
              for (int y = by; y < std::min(by + B, d[1]); ++y)
              {
                const G* row = gray + y * gv.Inc[1] + z * gv.Inc[2];
                for (int x = bx; x < std::min(bx + B, d[0]); ++x)
                {
                  const float g = float(row[x * gv.Inc[0]]);
                  if (std::isfinite(g))
                  {
                    blockLo = std::min(blockLo, g);
                    blockHi = std::max(blockHi, g);
                  }
                }
              }
            if (blockLo <= blockHi)
            {
              lo[o].push_back(blockLo);
              hi[o].push_back(blockHi);
            }
            continue;
          }
          int n = 0;
          for (int z = bz; z < std::min(bz + B, d[2]); ++z)
            for (int y = by; y < std::min(by + B, d[1]); ++y)
              for (int x = bx; x < std::min(bx + B, d[0]); ++x)
              {
                const std::int64_t at =
                  std::int64_t(labels[x * lv.Inc[0] + y * lv.Inc[1] + z * lv.Inc[2]]) - lv.Range[0];
                const std::uint16_t o = at >= 0 && at < std::int64_t(lut.size()) ? lut[std::size_t(at)] : 0;
                if (o == 0 || volume[o] != v)
                {
                  continue;
                }
                const float g = float(gray[x * gv.Inc[0] + y * gv.Inc[1] + z * gv.Inc[2]]);
                if (!std::isfinite(g))
                {
                  continue;
                }
                int k = 0;
                while (k < n && block[k].Object != o)
                {
                  ++k;
                }
                if (k == n)
                {
                  block[n++] = Entry{ o, g, g };
                }
                block[k].Lo = std::min(block[k].Lo, g);
                block[k].Hi = std::max(block[k].Hi, g);
              }
          for (int k = 0; k < n; ++k)
          {
            lo[block[k].Object].push_back(block[k].Lo);
            hi[block[k].Object].push_back(block[k].Hi);
          }
        }
  });
  if (!complete)
  {
    return false;
  }
  for (std::size_t o = 1; o < objects; ++o)
  {
    std::vector<float> low = std::move(lows[0][o]), high = std::move(highs[0][o]);
    for (int piece = 1; piece < pieces; ++piece)
    {
      low.insert(low.end(), lows[piece][o].begin(), lows[piece][o].end());
      high.insert(high.end(), highs[piece][o].begin(), highs[piece][o].end());
    }
    const std::size_t m = low.size();
    if (!m)
    {
      continue;
    }
    const std::size_t k = std::min(8 + m / 1000, m / 8);
    std::nth_element(low.begin(), low.begin() + k, low.end());
    std::nth_element(high.begin(), high.begin() + k, high.end(), std::greater<float>());
    range[o] = { double(low[k]), double(high[k]) }; // (k <= m / 8: lo <= hi)
  }
  return true;
}

bool SameGrid(const int a[3], const int b[3])
{
  return a[0] == b[0] && a[1] == b[1] && a[2] == b[2];
}

bool Finite(const dmat4& m)
{
  for (int c = 0; c < 4; ++c)
  {
    for (int r = 0; r < 4; ++r)
    {
      if (!std::isfinite(m[c][r]))
      {
        return false;
      }
    }
  }
  return true;
}
} // namespace

RayCaster::RayCaster() = default;
RayCaster::~RayCaster() = default;

double LongestDiagonal(const Frame& frame)
{
  const int* dims = frame.Labels.Dims;
  double longest = 0;
  for (int c = 0; c < 4; ++c)
  {
    dvec3 diagonal(0.0);
    for (int a = 0; a < 3; ++a)
    {
      // The domain of interpolation: an axis of one sample is a slab one voxel thick.
      const double extent = dims[a] > 1 ? dims[a] - 1.0 : 1.0;
      diagonal[a] = (a == 0 && (c & 1)) || (a == 1 && (c & 2)) ? -extent : extent;
    }
    longest = std::max(longest, glm::length(dmat3(frame.IndexToWorld) * diagonal));
  }
  return longest;
}

std::string RayCaster::Prepare(const Frame& frame)
{
  this->Kernel = nullptr;
  std::ostringstream err;
  const LabelView& lv = frame.Labels;
  if (!lv.Data || lv.Dims[0] < 1 || lv.Dims[1] < 1 || lv.Dims[2] < 1)
  {
    return "the label volume is empty";
  }
  if (frame.NumberOfVolumes < 1 || frame.NumberOfVolumes > Frame::MaxVolumes)
  {
    err << "the number of classification volumes must be 1 to " << Frame::MaxVolumes;
    return err.str();
  }
  for (int v = 0; v < frame.NumberOfVolumes; ++v)
  {
    if (!frame.Gray[v].Data || !SameGrid(frame.Gray[v].Dims, lv.Dims))
    {
      err << "classification volume " << v << " is missing or not on the label map's grid";
      return err.str();
    }
    if (frame.Gray[v].Type != frame.Gray[0].Type)
    {
      return "all classification volumes must have the same scalar type";
    }
  }
  if (lv.Range[1] < lv.Range[0] || lv.Range[1] - lv.Range[0] > (std::int64_t(1) << 24))
  {
    return "the label values span more than 2^24 values";
  }
  if (frame.Objects.size() > 65535)
  {
    return "the object table holds more than 65535 objects";
  }
  for (const ObjectDesc& o : frame.Objects)
  {
    if (!(o.Lower <= o.Upper) && !o.Manual)
    {
      err << "object with label " << o.Label << " has lower bound " << o.Lower
          << " above its upper bound " << o.Upper;
      return err.str();
    }
    if (o.ColorClass && (!frame.ColorData || frame.ColorComponents < 3))
    {
      err << "object with label " << o.Label << " is classified by an RGB ellipsoid but the frame has no colour volume";
      return err.str();
    }
    if (o.ColorClass && !Finite(glm::dmat4(o.ColorMetric)))
    {
      err << "object with label " << o.Label << " has a non-finite colour ellipsoid";
      return err.str();
    }
    if (o.Volume < 0 || o.Volume >= frame.NumberOfVolumes)
    {
      err << "object with label " << o.Label << " names classification volume " << o.Volume
          << ", which does not exist";
      return err.str();
    }
  }
  const RenderSettings& s = frame.Settings;
  if (!(s.SampleDistance > 0) || !std::isfinite(s.SampleDistance))
  {
    return "the sample distance must be positive";
  }
  if (!(s.AttributeThreshold >= 0.05 && s.AttributeThreshold <= 0.55))
  {
    return "the attribute threshold must be in [0.05, 0.55]";
  }
  if (!(s.Tolerance > 0))
  {
    return "the surface tolerance (epsilon) must be positive";
  }
  if (s.MaxRefinementSteps < 0)
  {
    return "the number of refinement steps must not be negative";
  }
  if (frame.Width < 1 || frame.Height < 1)
  {
    return "the image is empty";
  }
  if (!Finite(frame.IndexToWorld) || !Finite(frame.WorldToIndex) || !Finite(frame.Camera.NdcToWorld) ||
    !Finite(frame.Camera.WorldToNdc))
  {
    return "a transform of the frame is not finite (singular matrix?)";
  }
  {
    // Rays start on the near plane and run in index space, with samples at integer multiples
    // of the sample distance from there. Both must stay exact enough: the lattice index below
    // 2^52 over the view's depth, and the rays' origins within 2^31 voxels of the grid, where
    // a position is exact to 2.4e-7 voxel (farther, the sum origin + t dir cancels away the
    // subvoxel digits: a spacing of 1e-12 along one axis does that at any distance).
    double depth = 0, reach = 0;
    bool atInfinity = false;
    for (int c = 0; c < 4; ++c)
    {
      const double x = c & 1 ? 1.0 : -1.0, y = c & 2 ? 1.0 : -1.0;
      const dvec3 nearP = detail::Unproject(frame.Camera.NdcToWorld, x, y, -1.0);
      const dvec3 farP = detail::Unproject(frame.Camera.NdcToWorld, x, y, 1.0);
      const double d = glm::length(farP - nearP);
      atInfinity |= !std::isfinite(d);
      depth = std::isfinite(d) ? std::max(depth, d) : depth;
      const dvec3 o = dvec3(frame.WorldToIndex * glm::dvec4(nearP, 1.0));
      for (int a = 0; a < 3; ++a)
      {
        reach = std::isfinite(o[a]) ? std::max(reach, std::fabs(o[a])) : reach;
      }
    }
    if (atInfinity)
    {
      // far / near beyond about 1e17: (far + near) / (far - near) rounds to 1 in the projection
      // matrix, whose far plane then unprojects to infinity (every ray was empty, silently).
      return "the camera's far plane lies at infinity (its clipping range, far / near, is too wide for "
             "double precision): narrow it, e.g. with vtkRenderer::ResetCameraClippingRange";
    }
    if (!(reach < 0x1p31))
    {
      err << "the near plane lies " << reach
          << " voxels from the volume: index-space rays would lose subvoxel precision (at most 2^31; "
             "bring the near plane closer, or use a less extreme voxel spacing)";
      return err.str();
    }
    if (!(depth / s.SampleDistance < 0x1p52))
    {
      err << "the sample distance " << s.SampleDistance << " is too small for the view's depth of " << depth
          << ": more than 2^52 samples from the near to the far plane";
      return err.str();
    }
    // No ray inside the volume is longer than its longest diagonal: refuse a sample distance
    // that would cut a ray short at MaxSamplesPerRay (an image silently missing its far part).
    const double longest = LongestDiagonal(frame);
    if (!(longest / s.SampleDistance < double(MaxSamplesPerRay)))
    {
      err << "the sample distance " << s.SampleDistance << " is too small for the volume: its longest diagonal ("
          << longest << ") would need more than 2^24 samples";
      return err.str();
    }
  }

  // The object table: lookup table and active macro-cells only when it (or the data) changed.
  const bool tableChanged = !this->TableValid ||
    !SameClassification(frame.Objects, this->ActivatedFor) || lv.Range[0] != this->LutRange[0] ||
    lv.Range[1] != this->LutRange[1];
  // (The macro-cells' uniform labels are offsets from the label range's start.)
  const bool dataChanged =
    !this->DataValid || !SameGrid(lv.Dims, this->F.Labels.Dims) || lv.Range[0] != this->F.Labels.Range[0];
  this->F = frame;
  if (tableChanged || dataChanged)
  {
    this->Lut.assign(std::size_t(lv.Range[1] - lv.Range[0] + 1), 0);
    for (std::size_t o = 0; o < frame.Objects.size(); ++o)
    {
      const std::int64_t label = frame.Objects[o].Label;
      if (label >= lv.Range[0] && label <= lv.Range[1])
      {
        this->Lut[std::size_t(label - lv.Range[0])] = std::uint16_t(o + 1);
      }
    }
    this->LutRange[0] = lv.Range[0];
    this->LutRange[1] = lv.Range[1];
  }
  // A change of the data is the long part of a preparation (0.4 s serial on 512^3): the scan of the
  // macro-cells reports as the first 60 % of it, the activation as the next 10 %, the objects'
  // gray ranges as the rest. A change of the table alone reports the activation as a quarter,
  // or all, where the gray ranges stay. Stopped by the progress callback in the scan, it leaves
  // the data to be scanned again by the next Prepare; in the activation or the gray ranges, it
  // keeps the scan, and the next Prepare makes the table's part again (as after an exception of
  // the callback: the table's part is valid only once it is complete).
  const Parallelism scan = this->Par.Part(0.0, 0.6);
  if (dataChanged)
  {
    this->DataValid = false;
    if (!this->Cells.Build(lv, frame.Gray.data(), frame.NumberOfVolumes, scan))
    {
      return Aborted;
    }
    this->DataValid = true;
    ++this->DataBuilds;
  }
  std::vector<ObjectDesc> withPlaceholder;
  withPlaceholder.reserve(frame.Objects.size() + 1);
  withPlaceholder.push_back(ObjectDesc{});
  withPlaceholder.insert(withPlaceholder.end(), frame.Objects.begin(), frame.Objects.end());
  // The classifiable bits of manual objects also depend on WideIndicator (kernels'
  // ComputeCellBits): computed afresh when it changes.
  const bool wide = WideIndicator(frame.Settings);
  if (wide != this->BitsWide)
  {
    this->Cells.ResetCellBits(this->Par);
    this->BitsWide = wide;
  }
  if (tableChanged || dataChanged)
  {
    this->TableValid = false;
    if (dataChanged)
    {
      this->RangesFor.clear(); // (the ranges of the data before)
    }
    // Each object's gray range where its label is (ObjectGrayRanges), NaN where it has none:
    // scanned again only when the data or which labels are objects on which volume change (not
    // for a colour, a range or a visibility).
    std::vector<int> volumeOf(withPlaceholder.size(), -1); // -1: no gray range (manual, colour)
    std::vector<std::int64_t> key = { lv.Range[0], lv.Range[1] };
    for (std::size_t o = 1; o < withPlaceholder.size(); ++o)
    {
      const ObjectDesc& d = withPlaceholder[o];
      volumeOf[o] = d.Manual || d.ColorClass ? -1 : d.Volume;
      key.push_back(d.Label);
      key.push_back(volumeOf[o]);
    }
    const bool rangesChanged = key != this->RangesFor;
    const double from = dataChanged ? 0.6 : 0.0;
    const double activated = rangesChanged ? from + 0.25 * (1.0 - from) : 1.0;
    if (!this->Cells.Activate(withPlaceholder, this->Par.Part(from, activated)))
    {
      return Aborted;
    }
    this->ActivatedFor = frame.Objects;
    ++this->TableBuilds;
    const Parallelism ranges = this->Par.Part(activated, 1.0);
    if (rangesChanged)
    {
      // RangesFor names the key OwnRanges hold: none while they are made (a stop or an
      // observer's exception leaves them half made).
      this->RangesFor.clear();
      const double nan = std::numeric_limits<double>::quiet_NaN();
      this->OwnRanges.assign(withPlaceholder.size(), std::array<double, 2>{ nan, nan });
      for (int v = 0; v < frame.NumberOfVolumes; ++v)
      {
        if (std::find(volumeOf.begin(), volumeOf.end(), v) == volumeOf.end())
        {
          continue;
        }
        const Parallelism part = ranges.Part(double(v) / frame.NumberOfVolumes, double(v + 1) / frame.NumberOfVolumes);
        const bool complete = DispatchScalar(frame.Gray[v].Type, [&](auto g) {
          return DispatchLabel(lv.Type, [&](auto l) {
            return ObjectGrayRanges<decltype(g), decltype(l)>(
              frame.Gray[v], lv, this->Cells, this->Lut, volumeOf, v, this->OwnRanges, part);
          });
        });
        if (!complete)
        {
          // The scan of the data is complete and kept: the next Prepare makes the table's
          // part again, these ranges included.
          return Aborted;
        }
      }
      this->RangesFor = key;
    }
    const std::vector<std::array<double, 2>>& own = this->OwnRanges;
    this->ToleranceWidths.assign(withPlaceholder.size(), 1.0);
    for (std::size_t o = 1; o < withPlaceholder.size(); ++o)
    {
      const int v = withPlaceholder[o].Volume;
      if (v < 0 || v >= frame.NumberOfVolumes)
      {
        continue;
      }
      const double* all = frame.Gray[v].Range;
      double width = all[1] - all[0];
      const double mine = own[o][1] - own[o][0];
      if (mine > 0 && std::isfinite(mine))
      {
        width = std::min(width, mine);
      }
      this->ToleranceWidths[o] = UsableWidth(width);
    }
    this->TableValid = true;
  }

  // Per-object constants the kernels read (cheap; colours may change every frame).
  this->Objects.resize(withPlaceholder.size());
  this->HasManual = false;
  this->MultiVolume = false;
  for (std::size_t o = 0; o < withPlaceholder.size(); ++o)
  {
    const ObjectDesc& d = withPlaceholder[o];
    Object& k = this->Objects[o];
    k.Lower = float(d.Lower);
    k.Upper = float(d.Upper);
    k.Volume = d.Volume;
    k.Manual = d.Manual;
    k.Drawn = o > 0 && d.Visible && d.Opacity > 0;
    k.Opacity = std::min(std::max(d.Opacity, 0.f), 1.f);
    k.Color = vec3(d.Color[0], d.Color[1], d.Color[2]);
    k.Ambient = d.Ambient;
    k.Diffuse = d.Diffuse;
    k.Specular = d.Specular;
    k.SpecularPower = d.SpecularPower;
    k.Label = d.ReportedLabel == ObjectDesc::SameAsLabel ? d.Label : d.ReportedLabel;
    this->HasManual |= o > 0 && d.Manual;
    k.ColorClass = o > 0 && d.ColorClass;
    k.ColorMetric = glm::mat3(d.ColorMetric);
    k.ColorCentre = vec3(d.ColorCentre);
    this->HasManual |= k.ColorClass;
    this->MultiVolume |= d.Volume != 0;
  }
  for (int v = 0; v < frame.NumberOfVolumes; ++v)
  {
    this->FlatGradient[v] = float(kFlatGradient * UsableWidth(frame.Gray[v].Range[1] - frame.Gray[v].Range[0]));
  }
  for (std::size_t o = 0; o < this->Objects.size(); ++o)
  {
    this->Objects[o].Tolerance =
      float(s.Tolerance * (o < this->ToleranceWidths.size() ? this->ToleranceWidths[o] : 1.0));
  }
  const dmat4& n2w = frame.Camera.NdcToWorld;
  const dmat4 n2i = frame.WorldToIndex * n2w;
  this->RayW[0] = n2w[0];
  this->RayW[1] = n2w[1];
  this->RayW[2] = n2w[3] - n2w[2];
  this->RayW[3] = n2w[3] + n2w[2];
  this->RayI[0] = n2i[0];
  this->RayI[1] = n2i[1];
  this->RayI[2] = n2i[3] - n2i[2];
  this->RayI[3] = n2i[3] + n2i[2];
  this->PixelToNdc[0] = 2.0 / frame.Width;
  this->PixelToNdc[1] = 2.0 / frame.Height;
  // Gradients transform with the inverse transpose of index -> world.
  this->NormalMatrix = glm::transpose(dmat3(frame.WorldToIndex));
  for (int a = 0; a < 3; ++a)
  {
    this->FaceNormal[a] = glm::normalize(this->NormalMatrix[a]);
  }
  this->VoxelSize = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    if (lv.Dims[a] > 1 || a == 2)
    {
      this->VoxelSize = std::min(this->VoxelSize, glm::length(dvec3(frame.IndexToWorld[a])));
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    // The domain of interpolation; an axis of one sample is a slab one voxel thick.
    this->DomainLo[a] = lv.Dims[a] > 1 ? 0.0 : -0.5;
    this->DomainHi[a] = lv.Dims[a] > 1 ? lv.Dims[a] - 1.0 : 0.5;
  }
  for (int k = 0; k < 4; ++k)
  {
    this->BackgroundBytes[k] =
      (unsigned char)std::lround(255.f * std::min(std::max(frame.Background[k], 0.f), 1.f));
  }
  this->PrepareFootprint();
  this->SelectKernel();
  return std::string();
}

void RayCaster::PrepareFootprint()
{
  this->Footprint.clear();
  this->FootprintTiles[0] = this->FootprintTiles[1] = 0;
  this->FootprintNormal = dvec3(0.0);
  const Frame& f = this->F;
  if (!f.Settings.EmptySpaceSkipping || this->Cells.Empty() || !this->Cells.HasActiveBoxes())
  {
    return;
  }
  constexpr int T = FootprintTile;
  const int tx = (f.Width + T - 1) / T, ty = (f.Height + T - 1) / T;
  this->FootprintTiles[0] = tx;
  this->FootprintTiles[1] = ty;
  const double inf = std::numeric_limits<double>::infinity();
  this->Footprint.assign(std::size_t(tx) * ty, std::numeric_limits<float>::infinity());
  if (this->Footprint.capacity() > 2 * this->Footprint.size())
  {
    this->Footprint.shrink_to_fit(); // after a much larger image
  }
  // A ray starts on the near plane (t = 0) with a unit direction d: with n the near plane's
  // unit normal toward the far plane and `offset` its distance from the origin, a point x of
  // the ray has t dot(d, n) = dot(n, x) - offset. The box's least value of that linear
  // function is at a corner.
  // The near plane is z_ndc = -1, i.e. (row 2 + row 3 of WorldToNdc) . (x, 1) = 0, for both
  // projections. (Its corners may not tell: with a near distance of 1e-20, as VTK resets the
  // clipping range when everything is behind the camera, they round to the eye.)
  // n points along the view: the way w grows (perspective: w is the distance along it), or
  // z_ndc (parallel, where w is 1).
  const dmat4& w2n = f.Camera.WorldToNdc;
  const glm::dvec4 plane = glm::row(w2n, 2) + glm::row(w2n, 3);
  const dvec3 w3(glm::row(w2n, 3)), forward = glm::length(w3) > 0 ? w3 : dvec3(glm::row(w2n, 2));
  dvec3 n(plane);
  const double len = glm::length(n);
  if (!(len > 0) || !std::isfinite(len) || !std::isfinite(plane.w) || !(glm::dot(n, forward) != 0))
  {
    this->Footprint.assign(this->Footprint.size(), -std::numeric_limits<float>::infinity()); // no bound
    return;
  }
  n /= len;
  double offset = -plane.w / len;
  if (glm::dot(n, forward) < 0)
  {
    n = -n;
    offset = -offset;
  }
  this->FootprintNormal = n;
  const dmat4 toNdc = f.Camera.WorldToNdc * f.IndexToWorld;
  // Both the depth and the homogeneous projection are affine in the index-space point: at a
  // box's corner lo + (bits) * edges they are the value at lo plus the edges' increments.
  const dvec3 depthGradient = glm::transpose(dmat3(f.IndexToWorld)) * n;
  const double depthAtZero = glm::dot(n, dvec3(f.IndexToWorld[3])) - offset;
  // Rounding of the depth bound: half a voxel to spare.
  const double slack = 0.5 * this->VoxelSize;
  // Each box lowers the bound of the tiles its image covers. Boxes in pieces of at least 2048
  // (about 0.2 ms), each piece into a footprint of its own but the first, merged by minima.
  auto addBox = [&](const MacroCells::Box& box, float* footprint) {
    double lo[3], hi[3];
    box.IndexBounds(this->DomainLo, lo, hi);
    const dvec3 lo3(lo[0], lo[1], lo[2]);
    const glm::dvec4 h0 = toNdc * glm::dvec4(lo3, 1.0);
    const double d0 = glm::dot(depthGradient, lo3) + depthAtZero;
    glm::dvec4 hStep[3]; // along each edge of the box
    double dStep[3];
    for (int a = 0; a < 3; ++a)
    {
      hStep[a] = toNdc[a] * (hi[a] - lo[a]);
      dStep[a] = depthGradient[a] * (hi[a] - lo[a]);
    }
    glm::dvec4 h[8];
    double d[8], depth = inf, deepest = -inf;
    for (int k = 0; k < 8; ++k)
    {
      h[k] = h0;
      d[k] = d0;
      for (int a = 0; a < 3; ++a)
      {
        if (k & (1 << a))
        {
          h[k] += hStep[a];
          d[k] += dStep[a];
        }
      }
      depth = std::min(depth, d[k]);
      deepest = std::max(deepest, d[k]);
    }
    if (!(deepest >= 0))
    {
      return; // wholly behind the near plane, where no ray goes
    }
    // The image of the box's part beyond the near plane: its corners there and the points
    // where its edges cross the plane (all in front of the eye).
    double x0 = inf, x1 = -inf, y0 = inf, y1 = -inf;
    bool whole = false; // a point not in front of the eye (or not finite): any pixel
    auto project = [&](const glm::dvec4& q) {
      if (!(q.w > 1e-12 * (std::fabs(q.x) + std::fabs(q.y) + std::fabs(q.z))) || !std::isfinite(q.w) ||
        !std::isfinite(q.x) || !std::isfinite(q.y))
      {
        whole = true;
        return;
      }
      // Pixel i's ray goes through x_ndc = 2 (i + 0.5) / Width - 1.
      const double px = 0.5 * (q.x / q.w + 1.0) * f.Width - 0.5, py = 0.5 * (q.y / q.w + 1.0) * f.Height - 0.5;
      x0 = std::min(x0, px);
      x1 = std::max(x1, px);
      y0 = std::min(y0, py);
      y1 = std::max(y1, py);
    };
    for (int k = 0; k < 8; ++k)
    {
      if (d[k] >= 0)
      {
        project(h[k]);
      }
      for (int a = 0; a < 3; ++a)
      {
        const int m = k | (1 << a); // the corner across the edge along a
        if (m != k && (d[k] < 0) != (d[m] < 0))
        {
          project(h[k] - (d[k] / dStep[a]) * hStep[a]);
        }
      }
    }
    depth = std::max(depth, 0.0);
    int i0 = 0, i1 = f.Width - 1, j0 = 0, j1 = f.Height - 1;
    if (!whole)
    {
      if (!(x1 >= -2 && x0 <= f.Width + 1 && y1 >= -2 && y0 <= f.Height + 1))
      {
        return; // off the image (or not finite)
      }
      // The pixels whose centre (i, j) lies in the box's image, with a thousandth of a pixel
      // to spare for rounding (the projection and the rays agree to about 1e-10 pixel).
      constexpr double spare = 1e-3;
      i0 = int(std::max(std::ceil(x0 - spare), 0.0));
      i1 = int(std::min(std::floor(x1 + spare), f.Width - 1.0));
      j0 = int(std::max(std::ceil(y0 - spare), 0.0));
      j1 = int(std::min(std::floor(y1 + spare), f.Height - 1.0));
      if (i1 < i0 || j1 < j0)
      {
        return; // between pixel centres: no ray meets the box
      }
    }
    // Stored as a float, rounded down (and never beyond the float range).
    const double bound = std::isfinite(depth) ? depth - slack - 1e-9 * std::fabs(depth) : -inf;
    float start = float(std::min(bound, double(std::numeric_limits<float>::max())));
    start = double(start) > bound ? std::nextafter(start, -std::numeric_limits<float>::infinity()) : start;
    for (int tj = j0 / T; tj <= j1 / T; ++tj)
    {
      float* row = footprint + std::size_t(tj) * tx;
      for (int ti = i0 / T; ti <= i1 / T; ++ti)
      {
        row[ti] = std::min(row[ti], start);
      }
    }
  };
  const std::vector<MacroCells::Box>& boxes = this->Cells.ActiveBoxes();
  const int pieces = this->Par.Pieces((long long)(boxes.size() / 2048));
  std::vector<std::vector<float>> more(std::size_t(pieces - 1), std::vector<float>(this->Footprint.size(), float(inf)));
  this->Par.For(pieces, [&](int k) {
    float* footprint = k == 0 ? this->Footprint.data() : more[std::size_t(k - 1)].data();
    const std::size_t end = std::size_t(Parallelism::Begin(k + 1, pieces, (long long)(boxes.size())));
    for (std::size_t b = std::size_t(Parallelism::Begin(k, pieces, (long long)(boxes.size()))); b < end; ++b)
    {
      addBox(boxes[b], footprint);
    }
  });
  for (const std::vector<float>& m : more)
  {
    for (std::size_t t = 0; t < m.size(); ++t)
    {
      this->Footprint[t] = std::min(this->Footprint[t], m[t]);
    }
  }
}

void RayCaster::SelectKernel()
{
  const bool bspline = this->F.Settings.Kernel == Reconstruction::CubicBSpline;
  this->Kernel = DispatchScalar(this->F.Gray[0].Type, [&](auto g) {
    return detail::SelectForGray<decltype(g)>(
      this->F, bspline, this->HasManual, this->MultiVolume, this->KernelName);
  });
}

void RayCaster::RenderTile(const Tile& tile, const Buffers& out, Statistics& stats) const
{
  if (this->Kernel)
  {
    const Tile clipped{ std::max(tile.X0, 0), std::max(tile.Y0, 0), std::min(tile.X1, this->F.Width),
      std::min(tile.Y1, this->F.Height) };
    this->Kernel(*this, clipped, out, stats);
  }
}

std::size_t RayCaster::GetCacheMemorySize() const
{
  return this->Cells.MemorySize() + this->Lut.size() * sizeof(std::uint16_t) +
    this->Footprint.capacity() * sizeof(float) +
    this->Objects.size() * sizeof(Object);
}

} // namespace avol
