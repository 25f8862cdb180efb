// avolRayCaster.cxx: Prepare (validation, lookup tables, caches) and the one dispatch per frame
// to the kernel of avolKernels.h specialized for the frame.
#include "avolRayCaster.h"

#include "avolDispatch.h"
#include "avolKernels.h"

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

  // The object table: lookup table and active macro-cells only when it (or the data) changed.
  const bool tableChanged = !SameClassification(frame.Objects, this->ActivatedFor) ||
    lv.Range[0] != this->LutRange[0] || lv.Range[1] != this->LutRange[1];
  const bool dataChanged = !this->DataValid || !SameGrid(lv.Dims, this->F.Labels.Dims);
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
  if (dataChanged)
  {
    this->Cells.Build(lv, frame.Gray.data(), frame.NumberOfVolumes);
    this->DataValid = true;
    ++this->DataBuilds;
  }
  std::vector<ObjectDesc> withPlaceholder;
  withPlaceholder.reserve(frame.Objects.size() + 1);
  withPlaceholder.push_back(ObjectDesc{});
  withPlaceholder.insert(withPlaceholder.end(), frame.Objects.begin(), frame.Objects.end());
  if (tableChanged || dataChanged)
  {
    this->Cells.Activate(withPlaceholder);
    this->ActivatedFor = frame.Objects;
    ++this->TableBuilds;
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
    const double width = frame.Gray[v].Range[1] - frame.Gray[v].Range[0];
    const double scale = width > 0 && std::isfinite(width) ? width : 1.0;
    this->Tolerance[v] = float(s.Tolerance * scale);
    this->FlatGradient[v] = float(kFlatGradient * scale);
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
  // Gradients transform with the inverse transpose of index -> world.
  this->NormalMatrix = glm::transpose(dmat3(frame.WorldToIndex));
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
  this->SelectKernel();
  return std::string();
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
    this->Objects.size() * sizeof(Object);
}

} // namespace avol
