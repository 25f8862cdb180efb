// avolKernels.h: the ray-casting kernels (internal; included by avolRayCaster.cxx and the
// per-type translation units avolKernels<Type>.cxx, which instantiate them).
//
// Three kernels:
//  - Reclassifier<G, L, Features>: the paper's method (§2.1-2.3, 2.5). Chosen for
//    RenderMode::Reclassify. Features fixes at compile time what the frame needs (B-spline
//    reconstruction, manual objects, several classification volumes); the Generic feature set
//    decides the same at run time and is the reference the specialized kernels are tested
//    against.
//  - VoxelDDA<G, L>: classical discrete scan-conversion (RenderMode::VoxelDDA).
//  - PointNearest<G, L>: straightforward point sampling with the nearest label.
#ifndef avolKernels_h
#define avolKernels_h

#include "avolDispatch.h"
#include "avolKernel.h"
#include "avolRootFind.h"

namespace avol
{
namespace detail
{


/// Features fixed at compile time: branches on them fold away.
template <bool BSpline_, bool Manual_, bool Multi_>
struct Fixed
{
  static constexpr bool BSpline = BSpline_;
  static constexpr bool HasManual = Manual_;
  static constexpr bool MultiVolume = Multi_;
};

/// The same features decided at run time: the reference kernel.
struct Generic
{
  bool BSpline;
  bool HasManual;
  bool MultiVolume;
};


/// Whether a gray value lies in a threshold object's range (NaN does not).
inline bool InRange(const RayCaster::Object& o, float g)
{
  return g >= o.Lower && g <= o.Upper;
}

/// The paper's ray caster: reclassification of every sample against the objects of its 2x2x2
/// neighbourhood, surface location between samples, gray-level-gradient normals.
template <class G, class L, class Features>
class Reclassifier
{
public:
  Reclassifier(const RayCaster& rc, Features features)
    : RC(rc)
    , Ft(features)
    , Objects(rc.Objects.data())
  {
    const Frame& f = rc.F;
    for (int v = 0; v < f.NumberOfVolumes; ++v)
    {
      this->Gray[v] = static_cast<const G*>(f.Gray[v].Data);
      this->GraySteps[v].Set(f.Gray[v].Dims, f.Gray[v].Inc);
    }
    this->Labels = static_cast<const L*>(f.Labels.Data);
    this->LabelSteps.Set(f.Labels.Dims, f.Labels.Inc);
    this->Dims = f.Labels.Dims;
    this->Dt = f.Settings.SampleDistance;
    this->InvDt = 1.0 / this->Dt;
    this->Skipping = f.Settings.EmptySpaceSkipping && !rc.Cells.Empty();
    // The cell bits bound trilinear interpolation only (the B-spline reads 4x4x4 voxels).
    this->Fine = this->Skipping && !this->Ft.BSpline;
    this->Voxel = rc.VoxelSize;
    this->AttributeLevel = float(f.Settings.AttributeThreshold);
    this->Wide = this->Ft.HasManual && WideIndicator(f.Settings);
    for (int a = 0; a < 3; ++a)
    {
      this->CellHi[a] = std::max(this->Dims[a] - 2, 0);
    }
    if (f.Settings.Shadows)
    {
      this->Visibility.resize(f.Lights.size());
    }
  }

  void RenderPixel(int i, int j, const Buffers& out, Statistics& st) const
  {
    const RenderSettings& s = this->RC.F.Settings;
    // One ray in ProfileStride measures its stages; the others pay nothing for it.
    if (s.ProfileStages && (std::size_t(j) * this->RC.F.Width + i) % std::max(s.ProfileStride, 1) == 0)
    {
      CycleClock clock;
      this->Render(i, j, out, clock, st);
    }
    else
    {
      NoClock clock;
      this->Render(i, j, out, clock, st);
    }
  }

private:
  struct Sample
  {
    dvec3 P;
    Cell C;
    std::uint16_t Nb[8]; // object index of each corner's label
    bool AnyObject;      // some corner carries a label of the table
    bool Ring = false;   // candidates also from the 4x4x4's outer ring (WideIndicator)
    std::uint16_t Class = 0;
    bool Located = true;   // C.Frac, Nb and AnyObject are set (else only P and C.Base: class 0, known)
    unsigned GrayMask = 0; // which Value[v] are computed
    float Value[Frame::MaxVolumes];
    // The trilinear kernel's corner values of the last volume interpolated (CornerVolume, -1:
    // none): surface location between two samples reuses them where its points share a cell.
    int CornerVolume = -1;
    float Corners[8];
  };

  const RayCaster& RC;
  Features Ft;
  const RayCaster::Object* Objects;
  const G* Gray[Frame::MaxVolumes] = {};
  CornerSteps GraySteps[Frame::MaxVolumes];
  const L* Labels = nullptr;
  CornerSteps LabelSteps;
  const int* Dims = nullptr;
  double Dt = 1;
  double InvDt = 1;
  double Voxel = 1; // smallest voxel edge, world units
  int CellHi[3] = { 0, 0, 0 }; // largest base voxel of an interpolation cell
  float AttributeLevel = 0.5f; // RenderSettings::AttributeThreshold
  bool Wide = false; // manual objects' candidates from the 4x4x4 labels (WideIndicator)
  bool Skipping = true;
  bool Fine = true; // samples in cells where nothing can classify are not interpolated
  // The shadow transmittance of each light at the surface being shaded (with shadows). One
  // kernel object renders one tile on one thread: its own scratch, allocated once per tile.
  mutable std::vector<float> Visibility;
  // The 4x4x4 gray block of the last gradient (cubic or central differences) and its flat
  // bound: neighbouring pixels' surface points share a cell at about two pixels per voxel.
  struct GradientBlock
  {
    int Volume = -1;
    int Base[3] = { 0, 0, 0 };
    float Values[64];
    int Idx[3][4];
    float Flat = 0;
  };
  mutable GradientBlock LastGradient;

  int VolumeOf(const RayCaster::Object& o) const { return this->Ft.MultiVolume ? o.Volume : 0; }

  void Locate(Sample& s, const dvec3& p) const { this->Locate(s, p, LocateCell(p, this->Dims)); }

  /// A sample known to be class 0 (no object can classify in its cell): position and base
  /// voxel only; Undefer fills the rest if a later sample needs it.
  static void Defer(Sample& s, const dvec3& p, const int base[3])
  {
    s.P = p;
    for (int a = 0; a < 3; ++a)
    {
      s.C.Base[a] = base[a];
    }
    s.GrayMask = 0;
    s.CornerVolume = -1;
    s.Located = false;
    s.Class = 0;
  }

  /// Completes a deferred sample: the fractions of its cell (LocateCellInside's), its labels.
  void Undefer(Sample& s) const
  {
    LocateFractionsInside(s.P, s.C);
    this->Locate(s, s.P, s.C);
  }

  /// `uniform`: the label of every voxel around the cell (a uniform macro-cell's, as a label
  /// lookup index), which spares the eight label loads, or MacroCells::Mixed.
  void Locate(Sample& s, const dvec3& p, const Cell& cell, std::uint32_t uniform = MacroCells::Mixed) const
  {
    s.P = p;
    s.C = cell;
    s.GrayMask = 0;
    s.CornerVolume = -1;
    s.Located = true;
    // A uniform macro-cell's one label fills the 4x4x4 of its samples too.
    if (this->Ft.HasManual)
    {
      s.Ring = this->Wide && uniform == MacroCells::Mixed; // (read only with manual objects)
    }
    if (uniform != MacroCells::Mixed)
    {
      const std::uint16_t o = this->RC.Lut[uniform];
      for (int c = 0; c < 8; ++c)
      {
        s.Nb[c] = o;
      }
      s.AnyObject = o != 0;
      return;
    }
    const L* l = this->Labels + this->LabelSteps.Offset(s.C.Base);
    const index_t x = this->LabelSteps.Step[0], y = this->LabelSteps.Step[1], z = this->LabelSteps.Step[2];
    const index_t off[8] = { 0, x, y, x + y, z, x + z, y + z, x + y + z };
    unsigned any = 0;
    for (int c = 0; c < 8; ++c)
    {
      s.Nb[c] = ObjectOf(this->RC, l[off[c]]);
      any |= s.Nb[c];
    }
    s.AnyObject = any != 0;
  }

  /// Interpolated gray value of volume v at an arbitrary point. `corners` (trilinear only, may
  /// be null) receives the cell's 8 corner values.
  float GrayAt(int v, const Cell& c, Statistics& st, float* corners = nullptr) const
  {
    ++st.Interpolations;
    const Frame& f = this->RC.F;
    if (this->Ft.BSpline)
    {
      float block[64];
      int idx[3][4];
      Gather64(this->Gray[v], f.Gray[v].Dims, f.Gray[v].Inc, c.Base, block, idx);
      return BSpline(block, c.Frac, nullptr);
    }
    float local[8];
    float* corner = corners ? corners : local;
    Gather8(this->Gray[v], this->GraySteps[v], this->GraySteps[v].Offset(c.Base), corner);
    return Trilinear(corner, c.Frac);
  }

  /// The gray value of volume v at a sample, interpolated once (lazily: a sample whose
  /// neighbourhood holds no table label never needs it).
  template <class Clock>
  float GrayOf(Sample& s, int v, Clock& clock, Statistics& st) const
  {
    if (!(s.GrayMask & (1u << v)))
    {
      StageScope<Clock> scope(clock, StageInterpolation);
      s.Value[v] = this->GrayAt(v, s.C, st, this->Ft.BSpline ? nullptr : s.Corners);
      s.CornerVolume = this->Ft.BSpline ? -1 : v;
      s.GrayMask |= 1u << v;
    }
    return s.Value[v];
  }

  /// The interpolated binary indicator of object o at a sample (paper §2.5): trilinear over
  /// the 2x2x2 neighbourhood, or the cubic B-spline over 4x4x4. The B-spline's weights of the
  /// inner 2x2x2 sum to at least (5/6)^3 > 0.55: a cell whose 8 labels are all o is inside for
  /// any threshold <= 0.55, so only mixed cells need the 64 labels. A cell without o tests o
  /// only below kBSplineRingBound (a candidate from the outer ring: WideIndicator); the
  /// B-spline too.
  /// `exact`: the B-spline's value also in uniform cells (surface location needs the function
  /// itself; classification only its side of the threshold, at most 0.55 < (5/6)^3).
  float Indicator(const Sample& s, std::uint16_t o, bool exact = false) const
  {
    float v[8];
    int count = 0;
    for (int c = 0; c < 8; ++c)
    {
      v[c] = s.Nb[c] == o ? 1.f : 0.f;
      count += s.Nb[c] == o;
    }
    if (this->RC.F.Settings.Attributes == AttributeKernel::CubicBSpline && (exact || count < 8))
    {
      float block[64];
      int idx[3][4];
      this->IndicatorBlock(s.C, o, block, idx);
      return BSpline(block, s.C.Frac, nullptr);
    }
    return Trilinear(v, s.C.Frac);
  }

  template <class Clock>
  bool Inside(Sample& s, std::uint16_t o, Clock& clock, Statistics& st) const
  {
    const RayCaster::Object& obj = this->Objects[o];
    if (this->Ft.HasManual && obj.ColorClass)
    {
      return this->ColorField(s.C, obj) >= 0.f;
    }
    if (this->Ft.HasManual && obj.Manual)
    {
      ++st.AttributeInterpolations;
      return Indicator(s, o) >= this->AttributeLevel;
    }
    return InRange(obj, this->GrayOf(s, this->VolumeOf(obj), clock, st));
  }

  /// Reclassification (paper §2.2): the distinct objects of the neighbourhood whose
  /// classification condition holds at the sample. One: that object. Several (the counter is 2
  /// or more): the one with the largest interpolated label indicator (§2.5; ties to the lower
  /// object index). Which threshold then bounds the surface is LocateSurface's (the overlap
  /// rules of §2.3). The class depends on this sample alone: taking, among several, the one whose
  /// range the ray had just entered made the next sample's indicator hand the ray back to the
  /// object it left, and the entered one began again (a transparent one composited twice).
  template <class Clock>
  std::uint16_t Classify(Sample& s, Clock& clock, Statistics& st) const
  {
    const bool ring = this->Ft.HasManual && s.Ring;
    if (!s.AnyObject && !ring)
    {
      return 0;
    }
    ++st.Reclassifications;
    // Inside an object's labels (the common case): one distinct object, one test.
    const std::uint16_t first = s.Nb[0];
    if (!ring && first && s.Nb[1] == first && s.Nb[2] == first && s.Nb[3] == first &&
      s.Nb[4] == first && s.Nb[5] == first && s.Nb[6] == first && s.Nb[7] == first)
    {
      return this->Inside(s, first, clock, st) ? first : 0;
    }
    std::uint16_t distinct[64];
    int n = 0;
    auto add = [&distinct, &n](std::uint16_t o) {
      bool seen = o == 0;
      for (int k = 0; k < n && !seen; ++k)
      {
        seen = distinct[k] == o;
      }
      if (!seen)
      {
        distinct[n++] = o;
      }
      return false;
    };
    for (int c = 0; c < 8; ++c)
    {
      add(s.Nb[c]);
    }
    if (ring)
    {
      this->ForEachRingManual(s.C.Base, add);
    }
    std::uint16_t candidates[64];
    int count = 0;
    for (int k = 0; k < n; ++k)
    {
      if (this->Inside(s, distinct[k], clock, st))
      {
        candidates[count++] = distinct[k];
      }
    }
    if (count <= 1)
    {
      return count ? candidates[0] : 0;
    }
    ++st.AmbiguousSamples;
    st.AttributeInterpolations += count;
    std::uint16_t best = candidates[0];
    float bestValue = Indicator(s, best);
    for (int k = 1; k < count; ++k)
    {
      const float v = Indicator(s, candidates[k]);
      if (v > bestValue)
      {
        best = candidates[k];
        bestValue = v;
      }
    }
    return best;
  }

  /// Sample j of a ray: j = -1 at T0, the lattice in between, and one last sample exactly at
  /// T1 (jEnd + 1), so a surface between the last lattice point and the end (the volume's
  /// exit, or opaque geometry in the depth buffer) is still found.
  double SampleT(std::int64_t j, std::int64_t k0, double t0, std::int64_t jEnd, double t1) const
  {
    return j < 0 ? t0 : (j > jEnd ? t1 : double(k0 + j) * this->Dt);
  }

  /// Renders one pixel: its ray's segments front to back until the pixel is opaque.
  template <class Clock>
  void Render(int i, int j, const Buffers& out, Clock& clock, Statistics& st) const
  {
    const std::size_t pixel = std::size_t(j) * this->RC.F.Width + i;
    PixelResult px;
    ++st.Rays;
    const double depth = this->RC.FootprintDepth(i, j); // -inf without skipping
    if (!(depth < std::numeric_limits<double>::infinity()))
    {
      ++st.CulledRays; // no active cell on the ray: background, not cast
      px.Write(this->RC, out, pixel);
      return;
    }
    const Ray ray = MakeRay(this->RC, i, j, this->RC.DomainLo, this->RC.DomainHi);
    st.ClippedRays += ray.Clipped;
    auto surface = [&](Sample* prev, Sample& cur, const Segment& seg) {
      ++st.Hits;
      return this->Surface(ray, seg, prev, cur, px, clock, st);
    };
    const double start = std::max(this->RC.FootprintStartOf(depth, ray.WorldDir), this->OracleStart(ray, pixel));
    for (int s = 0; s < ray.NumberOfSegments; ++s)
    {
      if (this->MarchSegment(ray, ray.Segments[s], surface, clock, st, start))
      {
        break;
      }
    }
    px.Write(this->RC, out, pixel);
    clock.Flush(st);
  }

  /// The oracle's start of a ray (Frame::OraclePosition): a sample before it enters the
  /// macro-cell of its known first hit; +inf for a ray that found none; -inf without an oracle.
  double OracleStart(const Ray& ray, std::size_t pixel) const
  {
    const Frame& f = this->RC.F;
    if (!f.OraclePosition || !this->Skipping)
    {
      return -std::numeric_limits<double>::infinity();
    }
    if (!(f.OracleDepth[pixel] < 1.f))
    {
      return std::numeric_limits<double>::infinity();
    }
    const dvec3 hit(f.OraclePosition[3 * pixel], f.OraclePosition[3 * pixel + 1], f.OraclePosition[3 * pixel + 2]);
    const double t = glm::dot(hit - ray.WorldOrigin, ray.WorldDir);
    int cell[3];
    MacroCellOf(LocateCellInside(ray.Origin + t * ray.Dir, this->CellHi), cell);
    double lo[3], hi[3];
    for (int a = 0; a < 3; ++a)
    {
      lo[a] = double(cell[a] * MacroCells::Size);
      hi[a] = lo[a] + MacroCells::Size;
    }
    double t0 = -std::numeric_limits<double>::infinity(), t1 = t;
    // A sample earlier: t went through world coordinates and may lie a rounding beyond the
    // sample inside the object (an unbracketed root's hit is that sample itself, a cut face's
    // is the segment's start), which the march must take as it would without the oracle. And
    // before the hit by rule 3's reach: it may put a surface up to 0.25 kLevelProbes voxels
    // beyond the first sample inside (LocateSurface).
    const double len = glm::length(ray.Dir);
    const double back = t - (len > 0 ? 0.25 * kLevelProbes / len : 0.0);
    return (ClipToBox(ray.Origin, ray.Dir, ray.InvDir, lo, hi, t0, t1) ? std::min(t0, back) : back) - this->Dt;
  }

  /// An active macro-cell the march samples in, with what its samples need of it (read once
  /// per cell, not once per sample: a ray takes several samples in a cell of Size^3 voxels).
  struct HeldCell
  {
    std::size_t Index = std::numeric_limits<std::size_t>::max();
    std::uint64_t Bits = 0;
    std::uint32_t Uniform = MacroCells::Mixed;
  };

  /// Marches one segment; `onSurface(prev, cur, segment)` is called where a drawn object
  /// starts (prev: the sample before, null at the segment's start) and returns true to stop.
  /// Returns true if the visitor stopped the ray. `start` (the oracle): the march begins at
  /// the first lattice sample at or after it, as after a leap.
  template <class Visitor, class Clock>
  bool MarchSegment(const Ray& ray, const Segment& seg, Visitor& onSurface, Clock& clock,
    Statistics& st, double start = -std::numeric_limits<double>::infinity()) const
  {
    if (start > seg.T1)
    {
      return false;
    }
    // Samples: j = -1 at the segment's start T0, then j >= 0 on the lattice t = (k0 + j) * Dt,
    // which is fixed along the ray whatever is skipped, so skipping changes no sample.
    const std::int64_t k0 = std::int64_t(std::ceil(seg.T0 / this->Dt));
    const std::int64_t jEnd =
      std::min(std::int64_t(std::floor(seg.T1 / this->Dt)) - k0, MaxSamplesPerRay);
    Sample a, b;
    Sample* prev = nullptr;
    Sample* cur = &a;
    const dvec3& inv = ray.InvDir; // for the leaps
    HeldCell here; // the last macro-cell sampled without a leap: its bits and uniform label
    std::int64_t j = -2; // the loop's ++j starts at -1, or at the oracle's lattice sample
    if (start > seg.T0)
    {
      j = std::min(std::int64_t(std::ceil(start / this->Dt)) - k0, jEnd + 1) - 1;
    }
    for (++j; j <= jEnd + 1; ++j)
    {
      const double t = this->SampleT(j, k0, seg.T0, jEnd, seg.T1);
      const dvec3 p = ray.Origin + t * ray.Dir;
      Cell c; // the base voxel now, the fractions once the sample is taken
      LocateBaseInside(p, this->CellHi, c.Base);
      std::uint32_t uniform = MacroCells::Mixed; // the macro-cell's one label, if it has one
      if (this->Skipping)
      {
        int cell[3];
        MacroCellOf(c, cell);
        const std::size_t ci = this->RC.Cells.Index(cell);
        if (ci != here.Index)
        {
          std::uint64_t bits;
          const int leap = this->LeapFrom(ci, cell, bits);
          if (leap > 0)
          {
            ++st.SkippedCells;
            const std::int64_t next = leap > 1 ? this->LeapExit(ray, inv, cell, leap, k0)
                                               : this->WalkLeapable(ray, seg, inv, cell, ci, k0, jEnd, st);
            j = std::max(j, next - 1); // the loop's ++j lands on `next`
            prev = nullptr;
            continue;
          }
          here = HeldCell{ ci, bits, this->RC.Cells.UniformLabel(ci) };
        }
        const std::uint64_t bits = here.Bits;
        if (this->Fine && !Bit(bits, c.Base))
        {
          // No object can classify in this interpolation cell: the sample is class 0, exactly;
          // it is located only if the next sample needs it (rule 1, the surface between them).
          // So are the lattice samples after it in this macro-cell's interpolation cells whose
          // bits are 0: the specialized kernels take them in a tight run and keep only the last
          // one (deferred); the reference kernel takes each in turn, which the tests compare.
          std::int64_t last = j;
          dvec3 q = p;
          int qb[3] = { c.Base[0], c.Base[1], c.Base[2] };
          if (!std::is_same<Features, Generic>::value && j >= 0)
          {
            for (std::int64_t n = j + 1; n <= jEnd; ++n)
            {
              const double tn = double(k0 + n) * this->Dt; // (SampleT's)
              const dvec3 r = ray.Origin + tn * ray.Dir;
              int rb[3];
              LocateBaseInside(r, this->CellHi, rb);
              if (!SameMacroCell(rb, cell) || Bit(bits, rb))
              {
                break;
              }
              last = n;
              q = r;
              qb[0] = rb[0];
              qb[1] = rb[1];
              qb[2] = rb[2];
            }
          }
          Defer(*cur, q, qb);
          st.EmptySamples += std::uint64_t(last - j + 1);
          prev = cur;
          cur = cur == &a ? &b : &a;
          j = last;
          continue;
        }
        if (!prev && j >= 0)
        {
          // (After the test above: an empty sample needs no sample before it.)
          prev = this->WarmUp(ray, seg, j, k0, jEnd, a, b, cur, clock, st);
        }
        if (prev && !prev->Located)
        {
          this->Undefer(*prev);
        }
        uniform = here.Uniform;
      }
      LocateFractionsInside(p, c);
      ++st.Samples;
      std::uint16_t o;
      {
        StageScope<Clock> scope(clock, StageAttributes);
        this->Locate(*cur, p, c, uniform);
        o = cur->Class = this->Classify(*cur, clock, st);
      }
      if (o && this->Objects[o].Drawn && (!prev || prev->Class != o))
      {
        if (onSurface(prev, *cur, seg))
        {
          return true;
        }
      }
      prev = cur;
      cur = cur == &a ? &b : &a;
    }
    return false;
  }

  /// The classifiable bits of macro-cell `cell` (index ci), see MacroCells::CellBits.
  std::uint64_t CellBits(std::size_t ci, const int cell[3]) const
  {
    return this->RC.Cells.CellBits(ci, [&] { return this->ComputeCellBits(cell); });
  }

  /// Whether an object of the table (drawn or hidden) may classify in the interpolation cell
  /// of base voxel `base`, from its macro-cell's bits.
  static bool Bit(std::uint64_t bits, const int base[3])
  {
    constexpr int S = MacroCells::Size;
    static_assert(S * S * S == 64, "one 64-bit word per macro-cell");
    // Base voxels are never negative: unsigned division and remainder are shifts and masks.
    const unsigned x = unsigned(base[0]) % S, y = unsigned(base[1]) % S, z = unsigned(base[2]) % S;
    return (bits >> (x + S * y + S * S * z)) & 1u;
  }

  /// Whether base voxel `base` lies in macro-cell `cell`.
  static bool SameMacroCell(const int base[3], const int cell[3])
  {
    constexpr unsigned S = MacroCells::Size;
    return (unsigned(base[0]) / S == unsigned(cell[0])) & (unsigned(base[1]) / S == unsigned(cell[1])) &
      (unsigned(base[2]) / S == unsigned(cell[2]));
  }

  /// The macro-cell of an interpolation cell.
  static void MacroCellOf(const Cell& c, int cell[3])
  {
    for (int a = 0; a < 3; ++a)
    {
      cell[a] = int(unsigned(c.Base[a]) / unsigned(MacroCells::Size));
    }
  }

  bool Classifiable(const int cell[3], const Cell& c) const
  {
    return Bit(this->CellBits(this->RC.Cells.Index(cell), cell), c.Base);
  }

  /// The classifiable bits of a macro-cell's interpolation cells: 0 where no object whose
  /// label is at one of the 8 corners can classify (its range misses the corners' gray range,
  /// widened by the float slack: RangeMeets). Manual and colour objects may classify wherever
  /// their label is; manual ones, with WideIndicator, wherever it is in the 4x4x4. The fast
  /// kernels read the macro-cell's voxels once (CellBitsOfBlock); the reference kernel
  /// computes each interpolation cell from its own 8 corners (CellBitsOneByOne), and a test
  /// requires the same bits of both.
  std::uint64_t ComputeCellBits(const int cell[3]) const
  {
    if constexpr (std::is_same<Features, Generic>::value)
    {
      return this->CellBitsOneByOne(cell);
    }
    else
    {
      return this->CellBitsOfBlock(cell);
    }
  }

  /// ComputeCellBits from the (Size + 1)^3 voxels that the macro-cell's interpolation cells
  /// have as corners, each read once: their objects, and per classification volume (the
  /// first time an object of it is a candidate) the corner gray range of every interpolation
  /// cell as separable minima and maxima. Where the macro-cell has one label, no label is read.
  std::uint64_t CellBitsOfBlock(const int cell[3]) const
  {
    constexpr int S = MacroCells::Size, N = S + 1;
    int first[3], inside[3]; // first base voxel; interpolation cells inside the grid, per axis
    for (int a = 0; a < 3; ++a)
    {
      first[a] = cell[a] * S;
      inside[a] = std::min(std::max(this->CellHi[a] - first[a] + 1, 0), S);
    }
    std::uint64_t bits = ~std::uint64_t(0); // (a cell beyond the grid is no sample's: set)
    if (!inside[0] || !inside[1] || !inside[2])
    {
      return bits;
    }
    // The corner voxels along each axis, clamped to the grid: a base voxel's upper corner is
    // at most the last voxel; on a single-sample axis both corners are voxel 0 (Step 0).
    int vox[3][N];
    for (int a = 0; a < 3; ++a)
    {
      for (int i = 0; i < N; ++i)
      {
        vox[a][i] = std::min(first[a] + i, this->Dims[a] - 1);
      }
    }
    const std::uint32_t uniform = this->RC.Cells.UniformLabel(this->RC.Cells.Index(cell));
    const bool mixed = uniform == MacroCells::Mixed;
    const std::uint16_t only = mixed ? 0 : this->RC.Lut[uniform]; // the one label's object
    std::uint16_t objects[N][N][N];                                 // [z][y][x], if mixed
    if (mixed)
    {
      const index_t* inc = this->LabelSteps.Inc;
      for (int z = 0; z < N; ++z)
      {
        for (int y = 0; y < N; ++y)
        {
          const L* row = this->Labels + vox[2][z] * inc[2] + vox[1][y] * inc[1];
          for (int x = 0; x < N; ++x)
          {
            objects[z][y][x] = ObjectOf(this->RC, row[vox[0][x] * inc[0]]);
          }
        }
      }
    }
    float lo[Frame::MaxVolumes][S * S * S], hi[Frame::MaxVolumes][S * S * S];
    unsigned have = 0; // volumes whose ranges are computed
    auto ranges = [&](int v) {
      // NaN ignored (as +inf in the minima, -inf in the maxima), as in the macro-cells' ranges.
      float mn[N][N][N], mx[N][N][N];
      const G* g = this->Gray[v];
      const index_t* inc = this->GraySteps[v].Inc;
      for (int z = 0; z < N; ++z)
      {
        for (int y = 0; y < N; ++y)
        {
          const G* row = g + vox[2][z] * inc[2] + vox[1][y] * inc[1];
          for (int x = 0; x < N; ++x)
          {
            const float value = float(row[vox[0][x] * inc[0]]);
            const bool nan = value != value;
            mn[z][y][x] = nan ? std::numeric_limits<float>::infinity() : value;
            mx[z][y][x] = nan ? -std::numeric_limits<float>::infinity() : value;
          }
        }
      }
      // Pairs along x, then y, then z: the 8 corners of each interpolation cell.
      for (int z = 0; z < N; ++z)
      {
        for (int y = 0; y < N; ++y)
        {
          for (int x = 0; x < S; ++x)
          {
            mn[z][y][x] = std::min(mn[z][y][x], mn[z][y][x + 1]);
            mx[z][y][x] = std::max(mx[z][y][x], mx[z][y][x + 1]);
          }
        }
      }
      for (int z = 0; z < N; ++z)
      {
        for (int y = 0; y < S; ++y)
        {
          for (int x = 0; x < S; ++x)
          {
            mn[z][y][x] = std::min(mn[z][y][x], mn[z][y + 1][x]);
            mx[z][y][x] = std::max(mx[z][y][x], mx[z][y + 1][x]);
          }
        }
      }
      for (int z = 0; z < S; ++z)
      {
        for (int y = 0; y < S; ++y)
        {
          for (int x = 0; x < S; ++x)
          {
            lo[v][x + S * y + S * S * z] = std::min(mn[z][y][x], mn[z + 1][y][x]);
            hi[v][x + S * y + S * S * z] = std::max(mx[z][y][x], mx[z + 1][y][x]);
          }
        }
      }
      have |= 1u << v;
    };
    // Whether object o may classify in interpolation cell `bit`.
    auto classifies = [&](std::uint16_t o, int bit) {
      const RayCaster::Object& obj = this->Objects[o];
      if (obj.Manual || obj.ColorClass)
      {
        return true;
      }
      const int v = obj.Volume;
      if (!(have & (1u << v)))
      {
        ranges(v);
      }
      return RangeMeets(lo[v][bit], hi[v][bit], obj.Lower, obj.Upper);
    };
    for (int z = 0; z < inside[2]; ++z)
    {
      for (int y = 0; y < inside[1]; ++y)
      {
        for (int x = 0; x < inside[0]; ++x)
        {
          const int bit = x + S * y + S * S * z;
          bool any = false;
          if (!mixed)
          {
            any = only != 0 && classifies(only, bit);
          }
          else
          {
            // Each object once: corners of one object come in runs (a neighbourhood mostly has
            // one or two labels).
            std::uint16_t rejected = 0;
            for (int k = 0; k < 8 && !any; ++k)
            {
              const std::uint16_t o = objects[z + (k >> 2)][y + ((k >> 1) & 1)][x + (k & 1)];
              if (o != 0 && o != rejected)
              {
                any = classifies(o, bit);
                rejected = o;
              }
            }
          }
          // (In a macro-cell of one label the 4x4x4 ring holds that label only: nothing more.)
          if (!any && this->Wide && mixed)
          {
            const int base[3] = { first[0] + x, first[1] + y, first[2] + z };
            any = this->ForEachRingManual(base, [](std::uint16_t) { return true; });
          }
          if (!any)
          {
            bits &= ~(std::uint64_t(1) << bit);
          }
        }
      }
    }
    return bits;
  }

  /// ComputeCellBits for each interpolation cell from its 8 corners (the reference kernel's).
  std::uint64_t CellBitsOneByOne(const int cell[3]) const
  {
    constexpr int S = MacroCells::Size;
    std::uint64_t bits = ~std::uint64_t(0);
    const index_t lx = this->LabelSteps.Step[0], ly = this->LabelSteps.Step[1], lz = this->LabelSteps.Step[2];
    const index_t loff[8] = { 0, lx, ly, lx + ly, lz, lx + lz, ly + lz, lx + ly + lz };
    for (int z = 0; z < S; ++z)
    {
      for (int y = 0; y < S; ++y)
      {
        for (int x = 0; x < S; ++x)
        {
          const int base[3] = { cell[0] * S + x, cell[1] * S + y, cell[2] * S + z };
          if (base[0] > this->CellHi[0] || base[1] > this->CellHi[1] || base[2] > this->CellHi[2])
          {
            continue; // beyond the grid: no sample's cell
          }
          const L* l = this->Labels + this->LabelSteps.Offset(base);
          float range[Frame::MaxVolumes][2];
          unsigned have = 0; // volumes whose corner range is computed
          bool any = false;
          for (int k = 0; k < 8 && !any; ++k)
          {
            const std::uint16_t o = ObjectOf(this->RC, l[loff[k]]);
            if (o == 0)
            {
              continue;
            }
            const RayCaster::Object& obj = this->Objects[o];
            if (obj.Manual || obj.ColorClass)
            {
              any = true;
              break;
            }
            const int v = obj.Volume;
            if (!(have & (1u << v)))
            {
              float corner[8];
              Gather8(this->Gray[v], this->GraySteps[v], this->GraySteps[v].Offset(base), corner);
              float lo = std::numeric_limits<float>::infinity(), hi = -lo;
              for (float g : corner)
              {
                lo = g < lo ? g : lo; // NaN ignored, as in the macro-cells' ranges
                hi = g > hi ? g : hi;
              }
              range[v][0] = lo;
              range[v][1] = hi;
              have |= 1u << v;
            }
            any = RangeMeets(range[v][0], range[v][1], obj.Lower, obj.Upper);
          }
          if (!any && this->Wide)
          {
            any = this->ForEachRingManual(base, [](std::uint16_t) { return true; });
          }
          if (!any)
          {
            bits &= ~(std::uint64_t(1) << (x + S * y + S * S * z));
          }
        }
      }
    }
    return bits;
  }

  /// How far a ray may leap from macro-cell ci: its distance to the active cells, or 1 for an
  /// active cell none of whose interpolation cells can classify (0: its samples are taken).
  /// `bits` receives the cell's classifiable bits (all set where they are not needed).
  AVOL_INLINE int LeapFrom(std::size_t ci, const int cell[3], std::uint64_t& bits) const
  {
    const int leap = this->RC.Cells.Leap(ci);
    bits = leap == 0 && this->Fine ? this->CellBits(ci, cell) : ~std::uint64_t(0);
    return leap + (bits == 0);
  }

  /// Where the ray leaves, across axis a, the block of macro-cells within `leap` - 1 of
  /// `cell`: the ray parameter of the block's far face on that axis. The first and last cells
  /// along an axis extend to infinity (the last also holds the samples past the last base
  /// voxel): +inf there, and on an axis the ray does not move along.
  AVOL_INLINE double ExitFace(const Ray& ray, const dvec3& inv, const int cell[3], int leap, int a) const
  {
    const int* dims = this->RC.Cells.CellDims();
    if (ray.Dir[a] > 0 && cell[a] + leap < dims[a])
    {
      return (double((cell[a] + leap) * MacroCells::Size) - ray.Origin[a]) * inv[a];
    }
    if (ray.Dir[a] < 0 && cell[a] - leap + 1 > 0)
    {
      return (double((cell[a] - leap + 1) * MacroCells::Size) - ray.Origin[a]) * inv[a];
    }
    return std::numeric_limits<double>::infinity();
  }

  /// First lattice index beyond the block of macro-cells within `leap` - 1 of `cell` (all
  /// inactive) along the ray.
  std::int64_t LeapExit(const Ray& ray, const dvec3& inv, const int cell[3], int leap, std::int64_t k0) const
  {
    double t1 = std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a)
    {
      t1 = std::min(t1, this->ExitFace(ray, inv, cell, leap, a));
    }
    return this->FirstIndexAfter(t1, k0);
  }

  /// The first lattice index beyond ray parameter t1 (relative to k0).
  std::int64_t FirstIndexAfter(double t1, std::int64_t k0) const
  {
    // t1 is infinite when the ray never leaves the block: keep the lattice index in a range
    // where k + 1 - k0 cannot overflow (UBSan found it). A product instead of the quotient and
    // a truncating floor: an index one too far skips a sample within rounding of the exit face,
    // whose neighbourhood the block's margins still cover.
    double k = t1 * this->InvDt;
    constexpr double kLimit = 4.0e18;
    if (!(k < kLimit))
    {
      return std::numeric_limits<std::int64_t>::max() / 2;
    }
    k = std::max(k, -kLimit);
    const double truncated = double(std::int64_t(k));
    k = truncated > k ? truncated - 1.0 : truncated;
    // The lattice sample exactly on an exit face belongs to the next cell, but its 2x2x2 (and
    // 4x4x4) neighbourhood lies within the margin of the block's cells: it may be leapt too.
    return std::int64_t(k) + 1 - k0;
  }

  /// From a macro-cell the ray may leap (inactive at distance 1, or active with no
  /// classifiable interpolation cell), walks the macro-cells the ray crosses (a 3D DDA) for as
  /// long as they are leapable the same way, and returns the first lattice index beyond them.
  /// One step per cell instead of one located sample per cell: most leaps near a surface are
  /// of one cell. The exit faces are those of LeapExit for a leap of 1, so every sample skipped
  /// lies in a leapt cell or on (within rounding of) the face the walk leaves by. Stops at a
  /// cell farther from the active ones (the main loop leaps its whole block) and at the
  /// segment's end. `cell` (index ci) is the cell the walk starts in; it is left at the cell
  /// where it stops.
  std::int64_t WalkLeapable(const Ray& ray, const Segment& seg, const dvec3& inv, int cell[3],
    std::size_t ci, std::int64_t k0, std::int64_t jEnd, Statistics& st) const
  {
    const int* dims = this->RC.Cells.CellDims();
    const std::ptrdiff_t stride[3] = { 1, dims[0], std::ptrdiff_t(dims[0]) * dims[1] };
    double face[3]; // where the ray leaves the current cell across each axis
    for (int a = 0; a < 3; ++a)
    {
      face[a] = this->ExitFace(ray, inv, cell, 1, a);
    }
    std::ptrdiff_t index = std::ptrdiff_t(ci);
    // Whether the cell being left is active (leapable for its bits alone), see below.
    bool leavingActive = this->RC.Cells.Leap(ci) == 0;
    for (;;)
    {
      const int a = face[0] < face[1] ? (face[0] < face[2] ? 0 : 2) : (face[1] < face[2] ? 1 : 2);
      const double t = face[a];
      int step = 0;
      if (t < seg.T1) // (beyond the end, the rest of the segment is leapt)
      {
        // A finite face: the neighbour across it is inside the grid.
        step = ray.Dir[a] > 0 ? 1 : -1;
        cell[a] += step;
        index += step * stride[a];
        face[a] = this->ExitFace(ray, inv, cell, 1, a);
        std::uint64_t bits;
        if (this->LeapFrom(std::size_t(index), cell, bits) == 1)
        {
          leavingActive = bits == 0; // (an inactive cell's bits are all set)
          ++st.SkippedCells;
          continue;
        }
      }
      const std::int64_t next = this->FirstIndexAfter(t, k0);
      // A sample on the exit face belongs to the cell beyond it. Leaving an inactive cell,
      // it may be leapt: its neighbourhood lies within that cell's margins. Leaving an active
      // cell, whose bits tell only of its own interpolation cells, it may classify (its
      // corners reach into the next cell): then it is taken. It is the last sample before
      // `next` (FirstIndexAfter's index is at most one beyond the face's), or the one at
      // the segment's end; almost always it lies inside the cell left, which settles it.
      const std::int64_t last = std::min(next - 1, jEnd + 1);
      if (leavingActive && last >= -1)
      {
        Cell c;
        const dvec3 p = ray.Origin + this->SampleT(last, k0, seg.T0, jEnd, seg.T1) * ray.Dir;
        LocateBaseInside(p, this->CellHi, c.Base);
        int at[3];
        MacroCellOf(c, at);
        const int left[3] = { cell[0] - (a == 0 ? step : 0), cell[1] - (a == 1 ? step : 0),
          cell[2] - (a == 2 ? step : 0) };
        std::uint64_t bits;
        if ((at[0] != left[0] || at[1] != left[1] || at[2] != left[2]) &&
          this->LeapFrom(this->RC.Cells.Index(at), at, bits) == 0)
        {
          return last;
        }
      }
      return next;
    }
  }

  /// After a skip, re-creates sample j-1 exactly as an unskipped march has it (a sample's
  /// class depends on that sample alone; the surface between j-1 and j needs its values).
  template <class Clock>
  Sample* WarmUp(const Ray& ray, const Segment& seg, std::int64_t j, std::int64_t k0,
    std::int64_t jEnd, Sample& a, Sample& b, Sample*& cur, Clock& clock, Statistics& st) const
  {
    StageScope<Clock> scope(clock, StageAttributes);
    Sample* p1 = &a;
    cur = &b;
    const dvec3 q = ray.Origin + this->SampleT(j - 1, k0, seg.T0, jEnd, seg.T1) * ray.Dir;
    const Cell qc = LocateCellInside(q, this->CellHi);
    int qcell[3];
    MacroCellOf(qc, qcell);
    if (this->Fine && !this->Classifiable(qcell, qc))
    {
      Defer(*p1, q, qc.Base); // class 0
      return p1;
    }
    // Located as the march locates its samples (LocateCellInside: on a single-sample axis
    // the fraction is the clamped coordinate, which a B-spline value depends on by a rounding).
    this->Locate(*p1, q, qc);
    p1->Class = this->Classify(*p1, clock, st);
    return p1;
  }

  /// A drawn object starts at sample `cur`: locate its surface between prev and cur, find
  /// its normal, colour and shadows, shade it. Returns true if the pixel is now opaque.
  template <class Clock>
  bool Surface(const Ray& ray, const Segment& seg, Sample* prev, Sample& cur, PixelResult& px,
    Clock& clock, Statistics& st) const
  {
    const std::uint16_t o = cur.Class;
    const RayCaster::Object& obj = this->Objects[o];
    const Frame& f = this->RC.F;
    dvec3 x = cur.P;
    vec3 n; // the surface's outward normal
    bool haveNormal = false;
    if (!prev)
    {
      // The segment starts inside the object (volume face, near plane, clipping plane,
      // cropping plane): a cut face, shaded with that boundary's normal.
      n = seg.EntryNormal;
      haveNormal = true;
    }
    else
    {
      float outward = 1;
      const int volume = this->LocateSurface(ray, seg.T1, *prev, cur, o, x, outward, clock, st);
      StageScope<Clock> scope(clock, StageGradient);
      haveNormal = this->Normal(x, volume, o, outward, n);
    }
    if (!haveNormal)
    {
      ++st.ZeroGradients;
      n = -vec3(ray.WorldDir);
    }
    // The ray enters o here, so its outward normal faces the viewer, up to the gradient's
    // error at a grazing ray: a normal up to kGrazing (about 15 degrees) beyond the silhouette is
    // kept as it is (turned, it was 180 degrees off). One farther beyond comes from a gradient
    // that does not describe this crossing (a thin object, a voxel-sized structure): turned.
    double away = glm::dot(dvec3(n), ray.WorldDir);
    if (away > kGrazing)
    {
      n = -n;
      away = -away;
    }
    // Lit from both sides: a normal a little beyond the silhouette is turned toward the viewer
    // for the lighting and the shadows (the image is that of a viewer-facing normal).
    const vec3 facing = away > 0 ? -n : n;
    const dvec3 world = TransformPoint(f.IndexToWorld, x);
    const float* lit = nullptr;
    if (f.Settings.Shadows && !f.Lights.empty())
    {
      StageScope<Clock> scope(clock, StageShadows);
      lit = this->Shadows(world, facing, o, this->Visibility.data(), clock, st);
    }
    StageScope<Clock> scope(clock, StageShading);
    vec3 color = obj.Color;
    if (f.ColorData)
    {
      color = this->SurfaceColor(x, n, st);
    }
    return px.Add(this->RC, obj, color, world, facing, ray, lit, &n);
  }

  /// The colour volume at the surface point shifted Settings.ColorDepth voxels underneath it
  /// along the normal (paper §2.5.1, fig. 6): 0 mixes in the neighbour's colour.
  vec3 SurfaceColor(const dvec3& x, const vec3& n, Statistics& st) const
  {
    ++st.ColorFetches;
    const Frame& f = this->RC.F;
    dvec3 under = dmat3(f.WorldToIndex) * -dvec3(n);
    const double len = glm::length(under);
    const dvec3 q = len > 0 ? x + (f.Settings.ColorDepth / len) * under : x;
    return this->RgbAt(LocateCell(q, this->Dims)) / 255.f;
  }

  /// Shadow transmittance of each light at a surface point of object o: a ray toward the
  /// light through the same reclassification; every drawn object it enters lets 1 - opacity
  /// through. Returns `visibility` (one value per light).
  template <class Clock>
  const float* Shadows(const dvec3& world, const vec3& n, std::uint16_t o, float* visibility, Clock& clock,
    Statistics& st) const
  {
    const Frame& f = this->RC.F;
    // Off the surface by a tenth of a voxel along its normal, and o itself casts no shadow
    // within kShadowOwnBand voxels of the surface (along the normal): its class region is
    // bumpier than its surface (rule 3's cells that hold the label reach up to about a voxel
    // beyond the level on an oblique plane; a manual object's trilinear level set), and a ray
    // that leaves it would run into the next bump. (The ray left by a whole voxel until
    // 2026-12-17: shadows were short by 1 / tan of the light's elevation, and a blocker within a
    // voxel of the surface cast none.)
    const dvec3 from = world + (kShadowOffset * this->Voxel) * dvec3(n);
    for (std::size_t l = 0; l < f.Lights.size(); ++l)
    {
      visibility[l] = 1.f;
      const LightDesc& light = f.Lights[l];
      dvec3 toLight;
      double distance;
      if (!light.CastShadows || LightAt(light, from, toLight, distance) <= 0.f ||
        glm::dot(dvec3(n), toLight) <= 0)
      {
        continue;
      }
      ++st.ShadowRays;
      const Ray shadow = MakeShadowRay(this->RC, this->RC.DomainLo, this->RC.DomainHi, from, toLight,
        std::isfinite(distance) ? distance : 1e300);
      float& transmit = visibility[l];
      // Height above the surface per unit of the ray (world), and the band where o is ignored.
      const double rise = glm::dot(dvec3(n), toLight), band = (kShadowOwnBand - kShadowOffset) * this->Voxel;
      const double dd = glm::dot(shadow.Dir, shadow.Dir);
      auto block = [&](Sample*, Sample& cur, const Segment&) {
        if (cur.Class == o && glm::dot(cur.P - shadow.Origin, shadow.Dir) / dd * rise < band)
        {
          return false;
        }
        transmit *= 1.f - this->Objects[cur.Class].Opacity;
        return transmit < 1e-3f;
      };
      const std::uint64_t samples = st.Samples;
      for (int s = 0; s < shadow.NumberOfSegments; ++s)
      {
        if (this->MarchSegment(shadow, shadow.Segments[s], block, clock, st))
        {
          transmit = 0.f;
          break;
        }
      }
      st.ShadowSamples += st.Samples - samples;
      st.Samples = samples;
    }
    return visibility;
  }

  /// The boundary between prev (outside object o) and cur (inside o), paper §2.3: the
  /// threshold of o if the ray enters o's range here (for a colour object: its ellipsoid);
  /// else the threshold of the previous object if the ray leaves its range (rule 2); else the
  /// level of o's interpolated label indicator (rule 3, and manual objects). x receives the
  /// point (index space). Returns the classification volume whose gray values define the
  /// surface, kColorVolume for the ellipsoid, or -1 where the label indicator does; `outward`
  /// (+-1) turns that volume's gray-value gradient into o's outward normal (o lies on the side
  /// of higher or of lower gray values). `tEnd`: the end of the ray's segment.
  template <class Clock>
  int LocateSurface(const Ray& ray, double tEnd, Sample& prev, Sample& cur, std::uint16_t o, dvec3& x,
    float& outward, Clock& clock, Statistics& st) const
  {
    const RayCaster::Object& obj = this->Objects[o];
    const RenderSettings& set = this->RC.F.Settings;
    const bool colour = this->Ft.HasManual && obj.ColorClass;
    if (colour && this->ColorField(prev.C, obj) < 0.f)
    {
      StageScope<Clock> scope(clock, StageSurface);
      x = this->LocateColorSurface(prev, cur, obj, st);
      return kColorVolume;
    }
    int volume = -1;
    float threshold = 0, sign = 1; // f = sign * (g - threshold), >= 0 on o's side
    float tolerance = 0;           // of the object whose threshold it is
    if (!(this->Ft.HasManual && (obj.Manual || obj.ColorClass)))
    {
      const int v = this->VolumeOf(obj);
      const float g0 = this->GrayOf(prev, v, clock, st);
      if (!InRange(obj, g0))
      {
        volume = v;
        threshold = g0 < obj.Lower ? obj.Lower : obj.Upper;
        sign = g0 < obj.Lower ? 1.f : -1.f;
        tolerance = obj.Tolerance;
      }
    }
    const std::uint16_t po = prev.Class;
    if (volume < 0 && po && !(this->Ft.HasManual && (this->Objects[po].Manual || this->Objects[po].ColorClass)))
    {
      const RayCaster::Object& pobj = this->Objects[po];
      const int v = this->VolumeOf(pobj);
      const float g0 = this->GrayOf(prev, v, clock, st), g1 = this->GrayOf(cur, v, clock, st);
      if (InRange(pobj, g0) && !InRange(pobj, g1))
      {
        volume = v;
        threshold = g1 < pobj.Lower ? pobj.Lower : pobj.Upper;
        sign = g1 < pobj.Lower ? -1.f : 1.f;
        tolerance = pobj.Tolerance;
      }
    }
    const dvec3 p0 = prev.P, seg = cur.P - prev.P;
    auto fieldAt = [&](double s) -> double {
      const dvec3 p = p0 + s * seg;
      if (volume >= 0 && this->Ft.BSpline)
      {
        return sign * (this->GrayAt(volume, LocateCell(p, this->Dims), st) - threshold);
      }
      if (volume >= 0)
      {
        // Between two samples of the march: inside the domain, as they are. (On an axis of
        // one sample the fraction is not 0 as LocateCell's, but both corners are the same
        // voxel there, and the value is exactly the same.)
        const Cell c = LocateCellInside(p, this->CellHi);
        // Most points lie in the cell of one of the two samples: their corners are at hand.
        auto same = [&c, volume](const Sample& q) {
          return q.CornerVolume == volume && q.C.Base[0] == c.Base[0] && q.C.Base[1] == c.Base[1] &&
            q.C.Base[2] == c.Base[2];
        };
        const float* known = same(prev) ? prev.Corners : (same(cur) ? cur.Corners : nullptr);
        if (!known)
        {
          return sign * (this->GrayAt(volume, c, st) - threshold);
        }
        ++st.Interpolations;
        return sign * (Trilinear(known, c.Frac) - threshold);
      }
      Sample q;
      this->Locate(q, p);
      return Indicator(q, o, true) - this->AttributeLevel;
    };
    double f0, f1;
    if (volume >= 0)
    {
      f0 = sign * (this->GrayOf(prev, volume, clock, st) - threshold);
      f1 = sign * (this->GrayOf(cur, volume, clock, st) - threshold);
    }
    else
    {
      st.AttributeInterpolations += 2;
      f0 = Indicator(prev, o, true) - this->AttributeLevel;
      f1 = Indicator(cur, o, true) - this->AttributeLevel;
    }
    // f0 == 0: the surface passes through the previous sample itself (e.g. an indicator of
    // exactly 0.5 that lost the tie there).
    StageScope<Clock> scope(clock, StageSurface);
    const double segLen = glm::length(seg);
    // The bracket [lo, hi] of s, with f(lo) = fLo <= 0 <= f(hi) = fHi.
    double lo = 0, hi = 1, fLo = f0, fHi = f1;
    const bool refine = set.Locator == SurfaceLocator::Bisection || set.Locator == SurfaceLocator::Illinois;
    if (volume < 0 && f0 <= 0 && f1 < 0 && segLen > 0 && refine)
    {
      // Rule 3 with cur still below the level: o's class began where its label entered the
      // 2x2x2 neighbourhood (a cell face), and the indicator reaches the level farther on.
      // The surface is there, as where the two samples bracket it: one surface at any sample
      // phase (else it was the first sample inside, anywhere in the band between the face and
      // the level). Probed in quarter voxels (kLevelProbes, up to 4 voxels beyond cur: the
      // band is about half a voxel deep along the normal, 0.5 / cos of the incidence along the
      // ray), within the segment, within o's range and while o's label is in the
      // neighbourhood (its indicator above 0). (The refining locators only: the paper's linear
      // step has no evaluations to spend, and its roots depend on the phase anyway.)
      const double step = 0.25 / segLen;
      const double dd = glm::dot(ray.Dir, ray.Dir);
      const double tPrev = glm::dot(prev.P - ray.Origin, ray.Dir) / dd, tCur = glm::dot(cur.P - ray.Origin, ray.Dir) / dd;
      const double sEnd =
        std::min(1.0 + 0.25 * kLevelProbes / segLen, tCur > tPrev ? (tEnd - tPrev) / (tCur - tPrev) : 1.0);
      const bool ranged = !colour && !(this->Ft.HasManual && obj.Manual);
      double fa = f1;
      for (double a = 1.0, b = std::min(1.0 + step, sEnd); b > a; a = b, b = std::min(b + step, sEnd))
      {
        const double fb = fieldAt(b);
        ++st.RefinementSteps;
        if (!(fb > -this->AttributeLevel) ||
          (ranged && !InRange(obj, this->GrayAt(this->VolumeOf(obj), LocateCellInside(p0 + b * seg, this->CellHi), st))) ||
          (colour && this->ColorField(LocateCellInside(p0 + b * seg, this->CellHi), obj) < 0.f))
        {
          break; // o's label, range or ellipsoid ends first
        }
        if (fb >= 0)
        {
          lo = a;
          hi = b;
          fLo = fa;
          fHi = fb;
          break;
        }
        fa = fb;
      }
    }
    double s = hi;
    const bool bracket = fLo <= 0 && fHi >= 0 && fHi > fLo;
    if (!bracket)
    {
      ++st.UnbracketedRoots;
    }
    else if (fLo == 0)
    {
      s = lo;
    }
    else
    {
      const double scale = volume >= 0 ? tolerance : set.Tolerance;
      const double width = segLen * (hi - lo);
      const double minWidth = width > 0 ? 1e-7 / width : 1.0;
      auto sub = [&](double u) { return fieldAt(lo + u * (hi - lo)); };
      RootResult r;
      switch (set.Locator)
      {
        case SurfaceLocator::None:
          break;
        case SurfaceLocator::Linear:
          r.S = LinearRoot(fLo, fHi);
          break;
        case SurfaceLocator::Bisection:
          r = Bisect(sub, scale, set.MaxRefinementSteps, minWidth);
          break;
        case SurfaceLocator::Illinois:
          r = Illinois(sub, fLo, fHi, scale, set.MaxRefinementSteps, minWidth);
          break;
      }
      s = lo + r.S * (hi - lo);
      st.RefinementSteps += r.Steps;
    }
    x = p0 + s * seg;
    outward = -sign; // f grows into o: its outward normal is along -grad f = -sign grad g
    return volume;
  }

  /// The colour volume's RGB (0..255) at a cell point, trilinear; optionally its Jacobian
  /// (column a: d rgb / d index_a).
  vec3 RgbAt(const Cell& c, glm::mat3* jacobian = nullptr) const
  {
    const Frame& f = this->RC.F;
    CornerSteps steps;
    steps.Set(this->Dims, f.ColorInc);
    const unsigned char* base = f.ColorData + steps.Offset(c.Base);
    vec3 rgb(0.f); // (every component is set below; GCC's profile-guided build doubted it)
    for (int k = 0; k < 3; ++k)
    {
      float corner[8];
      Gather8(base + k, steps, 0, corner);
      rgb[k] = Trilinear(corner, c.Frac);
      if (jacobian)
      {
        const vec3 g = TrilinearGradient(corner, c.Frac);
        for (int a = 0; a < 3; ++a)
        {
          (*jacobian)[a][k] = g[a];
        }
      }
    }
    return rgb;
  }

  /// 1 - |M (rgb - centre)|^2 of o's RGB ellipsoid at a cell point: >= 0 inside (§3.1).
  float ColorField(const Cell& c, const RayCaster::Object& o) const
  {
    const vec3 u = o.ColorMetric * (this->RgbAt(c) - o.ColorCentre);
    return 1.f - glm::dot(u, u);
  }

  /// The surface of an RGB-ellipsoid object between two samples (§3.1): the quadric
  /// |u + s v|^2 = 1 of the colour segment between the samples' interpolated colours gives s in
  /// closed form (the entering, smaller root; a vanishing quadratic or linear term and a
  /// negative discriminant are guarded); bisection or Illinois then refine it on the
  /// trilinear colour field inside the bracket the estimate splits.
  dvec3 LocateColorSurface(const Sample& prev, const Sample& cur, const RayCaster::Object& o, Statistics& st) const
  {
    const RenderSettings& set = this->RC.F.Settings;
    const dvec3 p0 = prev.P, seg = cur.P - prev.P;
    if (set.Locator == SurfaceLocator::None)
    {
      return cur.P;
    }
    const vec3 c0 = this->RgbAt(prev.C), c1 = this->RgbAt(cur.C);
    const vec3 u = o.ColorMetric * (c0 - o.ColorCentre), v = o.ColorMetric * (c1 - c0);
    const double a = glm::dot(v, v), b = 2.0 * glm::dot(u, v), c = double(glm::dot(u, u)) - 1.0;
    double s = 1;
    if (c <= 0)
    {
      s = 0; // the previous sample is already inside (it lost a tie of the overlap rules)
    }
    else if (a > 1e-12 * (1.0 + std::fabs(c)))
    {
      const double disc = b * b - 4 * a * c;
      if (disc >= 0)
      {
        const double root = (-b - std::sqrt(disc)) / (2 * a);
        s = root >= 0 && root <= 1 ? root : 1;
      }
    }
    else if (b < 0)
    {
      s = std::min(1.0, -c / b);
    }
    if (set.Locator == SurfaceLocator::Linear || s <= 0 || s >= 1)
    {
      return p0 + s * seg;
    }
    auto field = [&](double t) -> double { return this->ColorField(LocateCell(p0 + t * seg, this->Dims), o); };
    const double fs = field(s);
    const double lo = fs >= 0 ? 0 : s, hi = fs >= 0 ? s : 1;
    auto sub = [&](double t) { return field(lo + t * (hi - lo)); };
    const double segLen = glm::length(seg) * (hi - lo);
    const double minWidth = segLen > 0 ? 1e-7 / segLen : 1.0;
    const RootResult r = set.Locator == SurfaceLocator::Bisection
      ? Bisect(sub, set.Tolerance, set.MaxRefinementSteps, minWidth)
      : Illinois(sub, sub(0.0), sub(1.0), set.Tolerance, set.MaxRefinementSteps, minWidth);
    st.RefinementSteps += r.Steps;
    return p0 + (lo + r.S * (hi - lo)) * seg;
  }

  /// Calls visit(n, object) for the 64 voxels of the 4x4x4 around the cell of base voxel
  /// `base` (clamped like Gather64; n = i + 4 j + 16 k) until visit returns true; returns
  /// whether one did. idx receives the clamped voxel indices along each axis.
  template <class Visit>
  bool ForEachBlockObject(const int base[3], int idx[3][4], Visit&& visit) const
  {
    const LabelView& lv = this->RC.F.Labels;
    for (int a = 0; a < 3; ++a)
    {
      for (int i = 0; i < 4; ++i)
      {
        idx[a][i] = std::min(std::max(base[a] - 1 + i, 0), lv.Dims[a] - 1);
      }
    }
    int n = 0;
    for (int k = 0; k < 4; ++k)
    {
      for (int j = 0; j < 4; ++j)
      {
        const L* row = this->Labels + idx[2][k] * lv.Inc[2] + idx[1][j] * lv.Inc[1];
        for (int i = 0; i < 4; ++i, ++n)
        {
          if (visit(n, ObjectOf(this->RC, row[idx[0][i] * lv.Inc[0]])))
          {
            return true;
          }
        }
      }
    }
    return false;
  }

  /// Calls visit(o) for each manual object (not a colour one) whose label is among the 56
  /// voxels of the 4x4x4 around the cell of base voxel `base` that are not its 8 corners, until
  /// visit returns true; returns whether one did. The candidates of WideIndicator.
  template <class Visit>
  bool ForEachRingManual(const int base[3], Visit&& visit) const
  {
    int idx[3][4];
    return this->ForEachBlockObject(base, idx, [&](int n, std::uint16_t o) {
      const int i = n & 3, j = (n >> 2) & 3, k = n >> 4;
      const bool corner = (i == 1 || i == 2) && (j == 1 || j == 2) && (k == 1 || k == 2);
      return !corner && o && this->Objects[o].Manual && !this->Objects[o].ColorClass && visit(o);
    });
  }

  /// The 4x4x4 block of o's binary indicator around a cell (clamped like Gather64).
  void IndicatorBlock(const Cell& c, std::uint16_t o, float block[64], int idx[3][4]) const
  {
    this->ForEachBlockObject(c.Base, idx, [&](int n, std::uint16_t x) {
      block[n] = x == o ? 1.f : 0.f;
      return false;
    });
  }

  /// The outward world normal of o's surface at x: the gray-level gradient of the classifying
  /// volume times `outward` (LocateSurface's), or (manual objects, vanishing gray gradient)
  /// minus the gradient of o's label indicator, which is 1 inside; for a colour object, the
  /// gradient of its colour field, which is below 1 inside.
  bool Normal(const dvec3& x, int volume, std::uint16_t o, float outward, vec3& n) const
  {
    const Frame& f = this->RC.F;
    const Cell c = LocateCell(x, this->Dims);
    if (volume == kColorVolume)
    {
      // grad |M (rgb - centre)|^2 = 2 J^T M^T M (rgb - centre), J the colour's Jacobian.
      const RayCaster::Object& obj = this->Objects[o];
      glm::mat3 jacobian;
      const vec3 u = obj.ColorMetric * (this->RgbAt(c, &jacobian) - obj.ColorCentre);
      const vec3 grad = glm::transpose(jacobian) * (glm::transpose(obj.ColorMetric) * u);
      if (WorldNormal(this->RC, grad, 1e-9f, n))
      {
        return true;
      }
      // A flat colour field there (a uniform colour): the label indicator's, as below.
    }
    const bool cd = f.Settings.Gradient == GradientMethod::CentralDifferences;
    const bool cubic = this->Ft.BSpline || f.Settings.Gradient == GradientMethod::BSpline;
    if (volume >= 0)
    {
      vec3 grad;
      float flat;
      if (cubic || cd)
      {
        GradientBlock& b = this->LastGradient;
        if (b.Volume != volume || b.Base[0] != c.Base[0] || b.Base[1] != c.Base[1] || b.Base[2] != c.Base[2])
        {
          Gather64(this->Gray[volume], f.Gray[volume].Dims, f.Gray[volume].Inc, c.Base, b.Values, b.Idx);
          b.Flat = FlatBound<64>(b.Values, this->RC.FlatGradient[volume]);
          b.Volume = volume;
          std::copy(c.Base, c.Base + 3, b.Base);
        }
        if (cd)
        {
          grad = CentralDifferenceGradient(b.Values, b.Idx, c.Frac);
        }
        else
        {
          BSpline(b.Values, c.Frac, &grad);
        }
        flat = b.Flat;
      }
      else
      {
        float corner[8];
        Gather8(this->Gray[volume], this->GraySteps[volume],
          this->GraySteps[volume].Offset(c.Base), corner);
        grad = TrilinearGradient(corner, c.Frac);
        flat = FlatBound<8>(corner, this->RC.FlatGradient[volume]);
      }
      if (WorldNormal(this->RC, outward * grad, flat, n))
      {
        return true;
      }
    }
    // The indicator of o over the 4x4x4 block (central differences) or the 2x2x2 cell.
    float block[64];
    int idx[3][4];
    this->IndicatorBlock(c, o, block, idx);
    vec3 grad;
    if (cd)
    {
      grad = CentralDifferenceGradient(block, idx, c.Frac);
    }
    else if (cubic)
    {
      BSpline(block, c.Frac, &grad);
    }
    else
    {
      float corner[8];
      for (int k = 0; k < 8; ++k)
      {
        corner[k] = block[16 * (1 + (k >> 2)) + 4 * (1 + ((k >> 1) & 1)) + 1 + (k & 1)];
      }
      grad = TrilinearGradient(corner, c.Frac);
    }
    return WorldNormal(this->RC, -grad, float(kFlatGradient), n);
  }
};

/// Classical discrete scan-conversion (the staircase of the paper's fig. 1, left): the ray
/// visits every voxel it crosses (Amanatides-Woo); a voxel belongs to an object by its label
/// and, for threshold objects, its own gray value; the surface is the voxel face the ray
/// enters, shaded with the gray-level gradient at the voxel centre (central differences).
template <class G, class L>
class VoxelDDA
{
public:
  VoxelDDA(const RayCaster& rc)
    : RC(rc)
  {
    const Frame& f = rc.F;
    for (int v = 0; v < f.NumberOfVolumes; ++v)
    {
      this->Gray[v] = static_cast<const G*>(f.Gray[v].Data);
    }
    this->Labels = static_cast<const L*>(f.Labels.Data);
    this->Dims = f.Labels.Dims;
    for (int a = 0; a < 3; ++a)
    {
      this->Lo[a] = -0.5;
      this->Hi[a] = this->Dims[a] - 0.5;
    }
  }

  void RenderPixel(int i, int j, const Buffers& out, Statistics& st) const
  {
    const Ray ray = MakeRay(this->RC, i, j, this->Lo, this->Hi);
    PixelResult px;
    ++st.Rays;
    st.ClippedRays += ray.Clipped;
    for (int s = 0; s < ray.NumberOfSegments && !this->March(ray, ray.Segments[s], px, st); ++s)
    {
    }
    px.Write(this->RC, out, std::size_t(j) * this->RC.F.Width + i);
  }

private:
  const RayCaster& RC;
  const G* Gray[Frame::MaxVolumes] = {}; // each object is classified on its own volume
  const L* Labels;
  const int* Dims;
  double Lo[3], Hi[3];

  template <class T>
  static T At(const T* d, const index_t inc[3], const int v[3])
  {
    return d[v[0] * inc[0] + v[1] * inc[1] + v[2] * inc[2]];
  }

  /// Visits the voxels of one segment; returns true when the pixel is opaque.
  bool March(const Ray& ray, const Segment& seg, PixelResult& px, Statistics& st) const
  {
    const Frame& f = this->RC.F;
    const dvec3 start = ray.Origin + seg.T0 * ray.Dir;
    int v[3], step[3];
    double tMax[3], tDelta[3];
    for (int a = 0; a < 3; ++a)
    {
      v[a] = std::min(std::max(int(std::floor(start[a] + 0.5)), 0), this->Dims[a] - 1);
      step[a] = ray.Dir[a] > 0 ? 1 : (ray.Dir[a] < 0 ? -1 : 0);
      tDelta[a] = step[a] ? std::fabs(1.0 / ray.Dir[a]) : std::numeric_limits<double>::infinity();
      tMax[a] = step[a] ? (v[a] + 0.5 * step[a] - ray.Origin[a]) / ray.Dir[a]
                        : std::numeric_limits<double>::infinity();
    }
    double tEnter = seg.T0;
    int enteredAxis = -1;
    const std::int64_t bound = std::int64_t(this->Dims[0]) + this->Dims[1] + this->Dims[2] + 3;
    for (std::int64_t n = 0; n < bound && tEnter <= seg.T1; ++n)
    {
      ++st.Samples;
      const std::uint16_t o = ObjectOf(this->RC, At(this->Labels, f.Labels.Inc, v));
      const RayCaster::Object& obj = this->RC.Objects[o];
      if (o && obj.Drawn &&
        (obj.ColorClass ? VoxelColorInside(this->RC, obj, v)
                        : (obj.Manual || InRange(obj, float(At(this->Gray[obj.Volume], f.Gray[obj.Volume].Inc, v))))))
      {
        ++st.Hits;
        const dvec3 x = ray.Origin + tEnter * ray.Dir;
        vec3 n = seg.EntryNormal; // a cut face where the segment starts inside
        if (enteredAxis >= 0 && !this->Normal(ray, v, enteredAxis, step, obj, n))
        {
          ++st.ZeroGradients;
          n = -vec3(ray.WorldDir);
        }
        const dvec3 world = TransformPoint(f.IndexToWorld, x);
        if (px.Add(this->RC, obj, obj.Color, world, n, ray, nullptr))
        {
          return true;
        }
      }
      const int a = tMax[0] < tMax[1] ? (tMax[0] < tMax[2] ? 0 : 2) : (tMax[1] < tMax[2] ? 1 : 2);
      tEnter = tMax[a];
      v[a] += step[a];
      enteredAxis = a;
      if (v[a] < 0 || v[a] >= this->Dims[a])
      {
        return false;
      }
      tMax[a] += tDelta[a];
    }
    return false;
  }

  bool Normal(const Ray& ray, const int v[3], int axis, const int step[3], const RayCaster::Object& obj, vec3& n) const
  {
    const bool manual = obj.Manual;
    const int volume = obj.Volume;
    vec3 grad(0.f);
    float values[6] = { 0, 0, 0, 0, 0, 0 }; // the differences' ends, for the flat bound
    if (manual)
    {
      if (axis < 0)
      {
        return false;
      }
      grad[axis] = float(step[axis]); // the face the ray entered
    }
    else
    {
      const Frame& f = this->RC.F;
      for (int a = 0; a < 3; ++a)
      {
        int lo[3] = { v[0], v[1], v[2] }, hi[3] = { v[0], v[1], v[2] };
        lo[a] = std::max(v[a] - 1, 0);
        hi[a] = std::min(v[a] + 1, this->Dims[a] - 1);
        if (hi[a] > lo[a])
        {
          const G* gray = this->Gray[volume];
          const index_t* inc = f.Gray[volume].Inc;
          values[2 * a] = float(At(gray, inc, hi));
          values[2 * a + 1] = float(At(gray, inc, lo));
          grad[a] = (values[2 * a] - values[2 * a + 1]) / float(hi[a] - lo[a]);
        }
      }
    }
    return WorldNormal(this->RC, grad,
      manual ? float(kFlatGradient) : FlatBound<6>(values, this->RC.FlatGradient[volume]), ray.WorldDir, n);
  }
};

/// Straightforward ray casting (fig. 16, top left): point samples along the ray, each
/// classified by the label and gray value of its nearest voxel; the surface is the first
/// such sample, shaded with the interpolated gray-level gradient there.
template <class G, class L>
class PointNearest
{
public:
  PointNearest(const RayCaster& rc)
    : RC(rc)
  {
    const Frame& f = rc.F;
    for (int v = 0; v < f.NumberOfVolumes; ++v)
    {
      this->Gray[v] = static_cast<const G*>(f.Gray[v].Data);
    }
    this->Labels = static_cast<const L*>(f.Labels.Data);
    this->Dims = f.Labels.Dims;
  }

  void RenderPixel(int i, int j, const Buffers& out, Statistics& st) const
  {
    const Ray ray = MakeRay(this->RC, i, j, this->RC.DomainLo, this->RC.DomainHi);
    PixelResult px;
    ++st.Rays;
    st.ClippedRays += ray.Clipped;
    for (int s = 0; s < ray.NumberOfSegments && !this->March(ray, ray.Segments[s], px, st); ++s)
    {
    }
    px.Write(this->RC, out, std::size_t(j) * this->RC.F.Width + i);
  }

private:
  const RayCaster& RC;
  const G* Gray[Frame::MaxVolumes] = {}; // each object is classified on its own volume
  const L* Labels;
  const int* Dims;

  /// Point samples of one segment; returns true when the pixel is opaque.
  bool March(const Ray& ray, const Segment& seg, PixelResult& px, Statistics& st) const
  {
    const Frame& f = this->RC.F;
    const double dt = f.Settings.SampleDistance;
    const std::int64_t k0 = std::int64_t(std::ceil(seg.T0 / dt));
    const std::int64_t k1 = std::min(std::int64_t(std::floor(seg.T1 / dt)), k0 + MaxSamplesPerRay);
    std::uint16_t previous = 0;
    for (std::int64_t k = k0; k <= k1 + 1; ++k)
    {
      ++st.Samples;
      // The last sample is the ray's end itself (volume exit or opaque geometry).
      const dvec3 p = ray.Origin + (k > k1 ? seg.T1 : double(k) * dt) * ray.Dir;
      int v[3];
      index_t lo = 0;
      for (int a = 0; a < 3; ++a)
      {
        v[a] = std::min(std::max(int(std::floor(p[a] + 0.5)), 0), this->Dims[a] - 1);
        lo += v[a] * f.Labels.Inc[a];
      }
      const std::uint16_t o = ObjectOf(this->RC, this->Labels[lo]);
      const RayCaster::Object& obj = this->RC.Objects[o];
      const VolumeView& gv = f.Gray[obj.Volume];
      const float g = float(this->Gray[obj.Volume][v[0] * gv.Inc[0] + v[1] * gv.Inc[1] + v[2] * gv.Inc[2]]);
      const bool inside = obj.ColorClass ? VoxelColorInside(this->RC, obj, v) : (obj.Manual || InRange(obj, g));
      const std::uint16_t cls = o && inside ? o : 0;
      if (cls && obj.Drawn && cls != previous)
      {
        ++st.Hits;
        const Cell c = LocateCell(p, this->Dims);
        float block[64];
        int idx[3][4];
        Gather64(this->Gray[obj.Volume], gv.Dims, gv.Inc, c.Base, block, idx);
        vec3 n;
        if (!WorldNormal(this->RC, CentralDifferenceGradient(block, idx, c.Frac),
              FlatBound<64>(block, this->RC.FlatGradient[obj.Volume]), ray.WorldDir, n))
        {
          ++st.ZeroGradients;
          n = -vec3(ray.WorldDir);
        }
        const dvec3 world = TransformPoint(f.IndexToWorld, p);
        if (px.Add(this->RC, obj, obj.Color, world, n, ray, nullptr))
        {
          return true;
        }
      }
      previous = cls;
    }
    return false;
  }
};

template <class K>
void RenderTileWith(const K& kernel, const Tile& tile, const Buffers& out, Statistics& st)
{
  for (int j = tile.Y0; j < tile.Y1; ++j)
  {
    for (int i = tile.X0; i < tile.X1; ++i)
    {
      kernel.RenderPixel(i, j, out, st);
    }
  }
}

template <class G, class L, class Features>
void ReclassifyTile(const RayCaster& rc, const Tile& tile, const Buffers& out, Statistics& st)
{
  Features features{};
  if constexpr (std::is_same<Features, Generic>::value)
  {
    // The reference decides everything at run time and takes the general path everywhere.
    features = Generic{ rc.F.Settings.Kernel == Reconstruction::CubicBSpline, true, true };
  }
  RenderTileWith(Reclassifier<G, L, Features>(rc, features), tile, out, st);
}

template <class G, class L>
void VoxelDDATile(const RayCaster& rc, const Tile& tile, const Buffers& out, Statistics& st)
{
  RenderTileWith(VoxelDDA<G, L>(rc), tile, out, st);
}

template <class G, class L>
void PointNearestTile(const RayCaster& rc, const Tile& tile, const Buffers& out, Statistics& st)
{
  RenderTileWith(PointNearest<G, L>(rc), tile, out, st);
}

/// Every kernel instantiation, for one pair of scalar types. The frame's features select one.
template <class G, class L>
RayCaster::TileKernel Select(const RenderSettings& s, bool bspline, bool manual, bool multi, const char*& name)
{
  if (s.Mode == RenderMode::VoxelDDA)
  {
    name = "VoxelDDA";
    return &VoxelDDATile<G, L>;
  }
  if (s.Mode == RenderMode::PointNearest)
  {
    name = "PointNearest";
    return &PointNearestTile<G, L>;
  }
  if (s.ReferenceKernel)
  {
    name = "Reclassify<Generic>";
    return &ReclassifyTile<G, L, Generic>;
  }
  static constexpr RayCaster::TileKernel table[8] = {
    &ReclassifyTile<G, L, Fixed<false, false, false>>,
    &ReclassifyTile<G, L, Fixed<false, false, true>>,
    &ReclassifyTile<G, L, Fixed<false, true, false>>,
    &ReclassifyTile<G, L, Fixed<false, true, true>>,
    &ReclassifyTile<G, L, Fixed<true, false, false>>,
    &ReclassifyTile<G, L, Fixed<true, false, true>>,
    &ReclassifyTile<G, L, Fixed<true, true, false>>,
    &ReclassifyTile<G, L, Fixed<true, true, true>>,
  };
  static const char* names[8] = { "Reclassify<Trilinear>", "Reclassify<Trilinear,MultiVolume>",
    "Reclassify<Trilinear,Manual>", "Reclassify<Trilinear,Manual,MultiVolume>",
    "Reclassify<BSpline>", "Reclassify<BSpline,MultiVolume>", "Reclassify<BSpline,Manual>",
    "Reclassify<BSpline,Manual,MultiVolume>" };
  const int index = (bspline ? 4 : 0) + (manual ? 2 : 0) + (multi ? 1 : 0);
  name = names[index];
  return table[index];
}

/// The kernel for a frame whose gray values are of type G (all label types, all features).
/// Instantiated once per gray type, each in its own translation unit.
template <class G>
RayCaster::TileKernel SelectForGray(
  const Frame& f, bool bspline, bool manual, bool multi, const char*& name)
{
  return DispatchLabel(f.Labels.Type, [&](auto l) {
    return Select<G, decltype(l)>(f.Settings, bspline, manual, multi, name);
  });
}

extern template RayCaster::TileKernel SelectForGray<std::uint8_t>(const Frame&, bool, bool, bool, const char*&);
extern template RayCaster::TileKernel SelectForGray<std::int16_t>(const Frame&, bool, bool, bool, const char*&);
extern template RayCaster::TileKernel SelectForGray<std::uint16_t>(const Frame&, bool, bool, bool, const char*&);
extern template RayCaster::TileKernel SelectForGray<float>(const Frame&, bool, bool, bool, const char*&);

} // namespace detail
} // namespace avol

#endif
