#include "vtkAttributedVolumeMapper.h"

#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeDisplay.h"

#include "vtkArrayDispatch.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDataArrayRange.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkIntArray.h"
#include "vtkLight.h"
#include "vtkLightCollection.h"
#include "vtkLinearTransform.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkInformationObjectBaseVectorKey.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLRenderPass.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPThreadLocal.h"
#include "vtkSMPTools.h"
#include "vtkSSAOPass.h"
#include "vtkDualDepthPeelingPass.h"
#include "vtkSmartPointer.h"
#include "vtkTimerLog.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkWeakPointer.h"

#include "avolRayCaster.h"
#include "avolSortedUnion.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <functional>
#include <iterator>
#include <limits>
#include <memory>
#include <mutex>
#include <system_error>
#include <thread>
#include <type_traits>
#include <new>
#include <vector>

vtkStandardNewMacro(vtkAttributedVolumeMapper);
vtkCxxSetObjectMacro(vtkAttributedVolumeMapper, ObjectTable, vtkAttributedObjectTable);
vtkCxxSetObjectMacro(vtkAttributedVolumeMapper, OracleImage, vtkImageData);

namespace
{
avol::dmat4 ToGlm(vtkMatrix4x4* m)
{
  avol::dmat4 g;
  for (int r = 0; r < 4; ++r)
  {
    for (int c = 0; c < 4; ++c)
    {
      g[c][r] = m->GetElement(r, c);
    }
  }
  return g;
}

/// Pieces of an array's values for the passes below (its range, its conversion): 2^21 values or
/// more each (a few milliseconds; smaller arrays are cut into one piece per thread), after each
/// of which a change of a large array reports its progress and can be stopped.
constexpr vtkIdType ArrayGrain = vtkIdType(1) << 21;
/// Values per piece of the sparse labels' passes (Compact): their distinct values (a sort) and
/// their ranks (a binary search among up to 2^24 values each), some 30 ms for 2^18 random
/// labels (runs of one label are quicker). ArrayGrain's pieces took a second there.
constexpr vtkIdType LabelGrain = vtkIdType(1) << 18;
/// At most this many values per chunk of the sparse labels' merge (Compact, UnionSplits): a fraction
/// of a millisecond.
constexpr std::size_t MergeGrain = std::size_t(1) << 15;

/// Whether all n values are finite (the checks of a frame's parameters).
bool AllFinite(const double* v, std::size_t n)
{
  return std::all_of(v, v + n, [](double x) { return std::isfinite(x); });
}

/// Whether value v counts for a range: not NaN, and finite if `finite` (as vtkDataArray's
/// GetRange and GetFiniteRange).
template <class T>
bool Counts(T v, bool finite)
{
  if constexpr (std::is_floating_point<T>::value)
  {
    return finite ? std::isfinite(v) : v == v;
  }
  else
  {
    (void)v, (void)finite;
    return true;
  }
}

/// Widens r to the values of T that count (Counts).
template <class T, class Values>
void Widen(const Values& values, bool finite, double r[2])
{
  T lo = std::numeric_limits<T>::max(), hi = std::numeric_limits<T>::lowest();
  bool any = false;
  for (const T v : values)
  {
    if (Counts(v, finite))
    {
      lo = v < lo ? v : lo;
      hi = v > hi ? v : hi;
      any = true;
    }
  }
  if (any)
  {
    r[0] = std::min(r[0], double(lo));
    r[1] = std::max(r[1], double(hi));
  }
}

/// The range of values [begin, end) of a one-component array, in r (merged: r only widens).
struct RangeWorker
{
  template <class A>
  void operator()(A* a, vtkIdType begin, vtkIdType end, bool finite, double r[2]) const
  {
    Widen<vtk::GetAPIType<A>>(vtk::DataArrayValueRange<1>(a, begin, end), finite, r);
  }
};

/// Values [begin, end) of a one-component array as scale x (value - offset), converted to Out
/// (as vtkDataArray::SetTuple1 of the double does), and the range of the results (finite ones)
/// in r (merged).
struct ConvertWorker
{
  template <class A, class Out>
  void operator()(A* a, vtkIdType begin, vtkIdType end, double scale, double offset, Out* out, double r[2]) const
  {
    using T = vtk::GetAPIType<A>;
    const auto values = vtk::DataArrayValueRange<1>(a, begin, end);
    Out* o = out + begin;
    for (const T v : values)
    {
      *o++ = static_cast<Out>(scale * (double(v) - offset));
    }
    struct Span
    {
      const Out *B, *E;
      const Out* begin() const { return B; }
      const Out* end() const { return E; }
    };
    Widen<Out>(Span{ out + begin, out + end }, true, r);
  }
};

/// The distinct values of labels [begin, end), sorted, in `out` (as integers: the labels' range
/// is checked to lie within a 32-bit integer first). A run of one label is taken once: label
/// maps are mostly runs (the background's, an organ's), which leaves little to sort.
struct DistinctWorker
{
  template <class A>
  void operator()(A* a, vtkIdType begin, vtkIdType end, std::vector<std::int64_t>& out) const
  {
    out.clear();
    for (const auto v : vtk::DataArrayValueRange<1>(a, begin, end))
    {
      const std::int64_t label = static_cast<std::int64_t>(v);
      if (out.empty() || label != out.back())
      {
        out.push_back(label);
      }
    }
    std::sort(out.begin(), out.end());
    out.erase(std::unique(out.begin(), out.end()), out.end());
    out.shrink_to_fit();
  }
};

/// Labels [begin, end) as their index among the sorted distinct values `ranks`, in out.
struct RankWorker
{
  template <class A>
  void operator()(A* a, vtkIdType begin, vtkIdType end, const std::vector<std::int64_t>& ranks, int* out) const
  {
    int* o = out + begin;
    std::int64_t last = 0;
    int rank = -1; // of `last`: runs of one label are common
    for (const auto v : vtk::DataArrayValueRange<1>(a, begin, end))
    {
      const std::int64_t label = static_cast<std::int64_t>(v);
      if (rank < 0 || label != last)
      {
        rank = int(std::lower_bound(ranks.begin(), ranks.end(), label) - ranks.begin());
        last = label;
      }
      *o++ = rank;
    }
  }
};

/// vtkArrayDispatch's arrays, or any other through the vtkDataArray API.
template <class Worker, class... Args>
void DispatchArray(vtkDataArray* a, const Worker& worker, Args&&... args)
{
  if (!vtkArrayDispatch::Dispatch::Execute(a, worker, args...))
  {
    worker(a, args...);
  }
}

/// The threads for a pass over array a: the frame's for arrays in plain memory that
/// vtkArrayDispatch reads; this thread alone for any other kind (another layout, an implicit
/// array), whose reads VTK does not promise to be thread-safe. (The progress reports stay.)
avol::Parallelism ThreadsFor(vtkDataArray* a, const avol::Parallelism& threads)
{
  if (a->HasStandardMemoryLayout() && vtkArrayDispatch::Dispatch::Execute(a, [](auto*) {}))
  {
    return threads;
  }
  avol::Parallelism serial = threads;
  serial.Run = nullptr;
  serial.RunPolling = nullptr;
  return serial;
}

/// How many pieces a pass over an array of n values is cut into (ArrayGrain).
int PiecesOf(vtkIdType n, const avol::Parallelism& threads)
{
  return threads.FinePieces(n, ArrayGrain);
}

/// `job(k, begin, end)` over the `pieces` pieces of an array of n values, divided among the
/// frame's threads and reporting to them. False if the progress callback stopped it.
bool ForPieces(vtkIdType n, int pieces, const avol::Parallelism& threads,
  const std::function<void(int, vtkIdType, vtkIdType)>& job)
{
  return threads.ForReporting(pieces, [&](int k) {
    job(k, vtkIdType(avol::Parallelism::Begin(k, pieces, n)), vtkIdType(avol::Parallelism::Begin(k + 1, pieces, n)));
  });
}

/// `job(begin, end, piece's range)` over the pieces of an array of n values (ForPieces); r is
/// the union of the pieces' ranges ({+inf, -inf}: no value counted). False if the progress
/// callback stopped it.
bool InPieces(vtkIdType n, const avol::Parallelism& threads, double r[2],
  const std::function<void(vtkIdType, vtkIdType, double[2])>& job)
{
  const int pieces = PiecesOf(n, threads);
  std::vector<std::array<double, 2>> ranges(std::size_t(pieces),
    std::array<double, 2>{ std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity() });
  const bool complete = ForPieces(n, pieces, threads, [&](int k, vtkIdType begin, vtkIdType end) {
    job(begin, end, ranges[std::size_t(k)].data());
  });
  r[0] = std::numeric_limits<double>::infinity();
  r[1] = -std::numeric_limits<double>::infinity();
  for (const std::array<double, 2>& p : ranges)
  {
    r[0] = std::min(r[0], p[0]);
    r[1] = std::max(r[1], p[1]);
  }
  return complete;
}

/// The range of a one-component array (finite values only, or all but NaN; none: {+inf,
/// -inf}), from its values, not from VTK's range cache: that holds while the array's MTime
/// does, and values written in place and announced by the image's Modified() leave it stale (a
/// label beyond the cached range was read outside the label lookup). The user's array and its
/// cache are left as they are. Once per change of the array, in pieces on the frame's threads;
/// false if the progress callback stopped it.
bool RangeOf(vtkDataArray* a, bool finite, double r[2], const avol::Parallelism& threads)
{
  return InPieces(a->GetNumberOfTuples(), ThreadsFor(a, threads), r,
    [a, finite](vtkIdType begin, vtkIdType end, double piece[2]) {
      DispatchArray(a, RangeWorker(), begin, end, finite, piece);
    });
}

/// An array as the core reads it: in place when its type and layout allow, else converted
/// (once per change of the source array).
struct ArrayView
{
  vtkDataArray* Source = nullptr;
  vtkMTimeType SourceTime = 0;
  vtkMTimeType HolderTime = 0; // of the image holding Source
  vtkSmartPointer<vtkDataArray> Converted;
  vtkDataArray* Read = nullptr; // what the view points into: Source or Converted
  double Offset = 0;               // gray values: Read = (Source - Offset) x Scale
  double Scale = 1;                // (a power of two)
  std::vector<std::int64_t> Ranks; // labels, when compacted: Read = index of Source in Ranks
  double ReadRange[2] = { 0, 0 };  // of Read (finite values for gray values)
  /// Why Source cannot be read (then Read is null), until it changes: the frames after a
  /// failed one report it again without another pass over the array.
  std::string Failure;

  /// Whether `source`, held by image `holder`, may have changed since the last call. Values
  /// written in place are announced either by the array's Modified() or, as often, by the
  /// image's (after SetScalarComponentFromDouble, or a write through GetScalarPointer): either
  /// counts. (An image's other changes, such as its spacing, count too: the view cannot tell.)
  /// The image's own time, not vtkImageData::GetMTime, which is also its arrays' newest: a
  /// change of the labels announced by their Modified() read the gray values again too.
  bool Update(vtkDataArray* source, vtkImageData* holder)
  {
    const vtkMTimeType holderTime = holder->vtkObject::GetMTime();
    if (source == this->Source && source->GetMTime() == this->SourceTime && holderTime == this->HolderTime &&
      (this->Read || !this->Failure.empty()))
    {
      return false;
    }
    this->Failure.clear();
    this->Source = source;
    this->SourceTime = source->GetMTime();
    this->HolderTime = holderTime;
    this->Converted = nullptr;
    this->Read = source;
    this->Offset = 0;
    this->Scale = 1;
    this->Ranks.clear();
    return true;
  }

  /// Read becomes a copy of Source of type Out (float or int), scale x (value - offset), and
  /// ReadRange the copy's range (finite values). In pieces on the frame's threads; false if
  /// the progress callback stopped it (the view is then to be forgotten).
  template <class Out>
  bool ConvertTo(const avol::Parallelism& threads, double scale = 1, double offset = 0)
  {
    static_assert(std::is_same<Out, float>::value || std::is_same<Out, int>::value, "float or int");
    using Array = std::conditional_t<std::is_same<Out, float>::value, vtkFloatArray, vtkIntArray>;
    vtkSmartPointer<Array> copy = vtkSmartPointer<Array>::New();
    const vtkIdType n = this->Source->GetNumberOfTuples();
    copy->SetNumberOfTuples(n);
    Out* out = copy->GetPointer(0);
    vtkDataArray* source = this->Source;
    if (!InPieces(n, ThreadsFor(source, threads), this->ReadRange, [=](vtkIdType begin, vtkIdType end, double piece[2]) {
          DispatchArray(source, ConvertWorker(), begin, end, scale, offset, out, piece);
        }))
    {
      return false;
    }
    this->Converted = copy;
    this->Read = this->Converted;
    this->Offset = offset;
    this->Scale = scale;
    return true;
  }

  /// Source cannot be read, for `why`: nothing of it is kept but its times and the reason.
  std::string Fail(const char* why)
  {
    this->Converted = nullptr;
    this->Read = nullptr;
    this->Ranks.clear();
    this->Failure = why;
    return this->Failure;
  }

  /// A value (an object's bound) in the units of Read.
  double ToRead(double value) const { return (value - this->Offset) * this->Scale; }

  /// What Compact came to.
  enum class Compaction
  {
    Done,
    TooManyLabels, // more than maxDistinct distinct values
    Stopped        // by the progress callback (the view is then to be forgotten)
  };

  /// Labels whose values span too much for a dense lookup table become the index of their
  /// value among the distinct values of the map. In pieces on the frame's threads, reported
  /// (0.4, 0.1 and 0.5 of the share) and stoppable: each piece's distinct values, their union
  /// (pairs of lists merged in rounds, by chunks of MergeGrain values), then every label's rank.
  Compaction Compact(std::size_t maxDistinct, const avol::Parallelism& threads)
  {
    vtkDataArray* source = this->Source;
    const vtkIdType n = source->GetNumberOfTuples();
    const avol::Parallelism own = ThreadsFor(source, threads);
    int lists = own.FinePieces(n, LabelGrain);
    std::vector<std::vector<std::int64_t>> distinct(static_cast<std::size_t>(lists));
    if (!ForPieces(n, lists, own.Part(0.0, 0.4), [&distinct, source](int k, vtkIdType begin, vtkIdType end) {
          DispatchArray(source, DistinctWorker(), begin, end, distinct[std::size_t(k)]);
        }))
    {
      return Compaction::Stopped;
    }
    int rounds = 0;
    while ((1 << rounds) < lists)
    {
      ++rounds;
    }
    for (int round = 0; lists > 1; ++round)
    {
      // List 2p and list 2p + 1 become list p (an odd last one moves on as it is). Each pair's
      // union in chunks of at most MergeGrain values (UnionSplits: cut at values of both lists),
      // then copied together: the last rounds of long lists report and stop by chunks too, not
      // after one long merge.
      const int pairs = lists / 2;
      std::vector<std::vector<std::int64_t>> splits(static_cast<std::size_t>(pairs));
      std::vector<int> firstChunk(static_cast<std::size_t>(pairs) + 1, 0);
      for (int p = 0; p < pairs; ++p)
      {
        splits[std::size_t(p)] =
          avol::UnionSplits(distinct[std::size_t(2 * p)], distinct[std::size_t(2 * p + 1)], MergeGrain);
        firstChunk[std::size_t(p) + 1] = firstChunk[std::size_t(p)] + int(splits[std::size_t(p)].size()) + 1;
      }
      const int chunks = firstChunk[std::size_t(pairs)];
      std::vector<std::vector<std::int64_t>> unions(static_cast<std::size_t>(chunks));
      auto pairOf = [&firstChunk](int chunk) {
        return int(std::upper_bound(firstChunk.begin(), firstChunk.end(), chunk) - firstChunk.begin()) - 1;
      };
      const double lo = 0.4 + 0.1 * round / rounds, hi = 0.4 + 0.1 * (round + 1) / rounds;
      if (!own.Part(lo, lo + 0.8 * (hi - lo)).ForReporting(chunks, [&](int chunk) {
            const int p = pairOf(chunk);
            avol::UnionChunk(distinct[std::size_t(2 * p)], distinct[std::size_t(2 * p + 1)], splits[std::size_t(p)],
              std::size_t(chunk - firstChunk[std::size_t(p)]), unions[std::size_t(chunk)]);
          }))
      {
        return Compaction::Stopped;
      }
      // Each pair's list in place of its first: at chunk offsets, by chunks.
      std::vector<std::size_t> offset(static_cast<std::size_t>(chunks), 0);
      for (int p = 0; p < pairs; ++p)
      {
        std::size_t size = 0;
        for (int c = firstChunk[std::size_t(p)]; c < firstChunk[std::size_t(p) + 1]; ++c)
        {
          offset[std::size_t(c)] = size;
          size += unions[std::size_t(c)].size();
        }
        if (size > maxDistinct)
        {
          return Compaction::TooManyLabels;
        }
        distinct[std::size_t(2 * p)].assign(size, 0);
        distinct[std::size_t(2 * p + 1)] = std::vector<std::int64_t>();
      }
      if (!own.Part(lo + 0.8 * (hi - lo), hi).ForReporting(chunks, [&](int chunk) {
            std::vector<std::int64_t>& from = unions[std::size_t(chunk)];
            std::vector<std::int64_t>& to = distinct[std::size_t(2 * pairOf(chunk))];
            std::copy(from.begin(), from.end(), to.begin() + std::ptrdiff_t(offset[std::size_t(chunk)]));
            from = std::vector<std::int64_t>();
          }))
      {
        return Compaction::Stopped;
      }
      for (int p = 1; p < pairs; ++p) // (list 0 stays: a vector moved onto itself is emptied)
      {
        distinct[std::size_t(p)] = std::move(distinct[std::size_t(2 * p)]);
      }
      if (lists % 2)
      {
        distinct[std::size_t(pairs)] = std::move(distinct[std::size_t(lists - 1)]);
      }
      lists = pairs + lists % 2;
    }
    std::vector<std::int64_t> ranks = std::move(distinct[0]);
    if (ranks.size() > maxDistinct)
    {
      return Compaction::TooManyLabels;
    }
    vtkSmartPointer<vtkIntArray> copy = vtkSmartPointer<vtkIntArray>::New();
    copy->SetNumberOfTuples(n);
    int* out = copy->GetPointer(0);
    if (!ForPieces(n, own.FinePieces(n, LabelGrain), own.Part(0.5, 1.0), [&ranks, source, out](int, vtkIdType begin, vtkIdType end) {
          DispatchArray(source, RankWorker(), begin, end, ranks, out);
        }))
    {
      return Compaction::Stopped;
    }
    this->Converted = copy;
    this->ReadRange[0] = 0;
    this->ReadRange[1] = double(ranks.size()) - 1;
    this->Ranks = std::move(ranks);
    this->Read = this->Converted;
    return Compaction::Done;
  }

  /// The value the core sees for a label (any integer, negative too); false if the label does
  /// not occur in a compacted map.
  bool CoreLabel(std::int64_t label, std::int64_t& core) const
  {
    if (this->Ranks.empty())
    {
      core = label;
      return true;
    }
    const auto it = std::lower_bound(this->Ranks.begin(), this->Ranks.end(), label);
    core = std::int64_t(it - this->Ranks.begin());
    return it != this->Ranks.end() && *it == label;
  }
};

/// Gray values are processed in float: (value - offset) x scale. The offset is the middle of
/// the finite range for data a float does not hold exactly (double, and integers beyond 2^24)
/// whose range lies far from 0 (its middle beyond twice its width): a float keeps 24 bits of
/// the value, so CT numbers stored with an offset of 1e6, or 32-bit data near 2^31, kept only
/// their leading digits. Data whose finite values (after the offset) exceed 2^100 in magnitude
/// (beyond, differences of float values may overflow) are scaled by a power of two, exactly, to
/// a largest magnitude in [2^99, 2^100); data whose largest magnitude is below 2^-60 (where
/// float values lose their digits to underflow: 1e-300 becomes 0) to one in [1, 2) (or, for
/// the smallest doubles, as far as a double scale reaches). The objects' ranges are mapped with
/// them (ArrayView::ToRead): the classification does not change.
void GrayTransformFor(vtkDataArray* gray, const double r[2], double& offset, double& scale)
{
  offset = 0;
  scale = 1;
  // Floats, and integers up to 2^24, are exact in a float: those need no offset (it would
  // change the rounding of interpolated values, and the image, for nothing).
  const int type = gray->GetDataType();
  const bool exact = type == VTK_FLOAT ||
    (type != VTK_DOUBLE && std::max(std::fabs(r[0]), std::fabs(r[1])) <= 16777216.0);
  const double middle = 0.5 * r[0] + 0.5 * r[1], width = r[1] - r[0];
  if (!exact && r[0] <= r[1] && std::isfinite(middle) && std::isfinite(width) && std::fabs(middle) > 2 * width)
  {
    offset = middle;
  }
  const double m = std::max(std::fabs(r[0] - offset), std::fabs(r[1] - offset));
  if (!std::isfinite(m) || !(m > 0))
  {
    return;
  }
  if (m > std::ldexp(1.0, 100))
  {
    scale = std::ldexp(1.0, 100 - std::ilogb(m) - 1);
  }
  else if (m < std::ldexp(1.0, -60))
  {
    scale = std::ldexp(1.0, std::min(-std::ilogb(m), 1000));
  }
}

/// Whether two images sample the same points: the same dimensions, spacing and direction, and
/// the same world position of their first point, all up to rounding. Readers keep origins,
/// spacings and directions as floats (NIfTI), others as doubles or 6-digit text (DICOM): a
/// thousandth of a voxel, or 3e-7 of the coordinate's magnitude, for positions; a millionth,
/// relative, for spacings; 1e-5 for direction cosines.
bool SameGrid(vtkImageData* a, vtkImageData* b)
{
  int da[3], db[3], ea[6], eb[6];
  a->GetDimensions(da);
  b->GetDimensions(db);
  a->GetExtent(ea);
  b->GetExtent(eb);
  if (!std::equal(da, da + 3, db))
  {
    return false;
  }
  const double* sa = a->GetSpacing();
  const double* sb = b->GetSpacing();
  const double voxel = std::min({ std::fabs(sa[0]), std::fabs(sa[1]), std::fabs(sa[2]) });
  double pa[3], pb[3];
  const double ia[3] = { double(ea[0]), double(ea[2]), double(ea[4]) }, ib[3] = { double(eb[0]), double(eb[2]), double(eb[4]) };
  a->TransformContinuousIndexToPhysicalPoint(ia, pa);
  b->TransformContinuousIndexToPhysicalPoint(ib, pb);
  for (int i = 0; i < 3; ++i)
  {
    const double position = std::max(1e-3 * voxel, 3e-7 * std::max(std::fabs(pa[i]), std::fabs(pb[i])));
    if (!(std::fabs(sa[i] - sb[i]) <= 1e-6 * std::fabs(sa[i])) || !(std::fabs(pa[i] - pb[i]) <= position))
    {
      return false;
    }
    for (int j = 0; j < 3; ++j)
    {
      if (!(std::fabs(a->GetDirectionMatrix()->GetElement(i, j) - b->GetDirectionMatrix()->GetElement(i, j)) <= 1e-5))
      {
        return false;
      }
    }
  }
  return true;
}

bool InPlaceGray(int type, avol::ScalarType& out)
{
  switch (type)
  {
    case VTK_UNSIGNED_CHAR:
      out = avol::ScalarType::UInt8;
      return true;
    case VTK_SHORT:
      out = avol::ScalarType::Int16;
      return true;
    case VTK_UNSIGNED_SHORT:
      out = avol::ScalarType::UInt16;
      return true;
    case VTK_FLOAT:
      out = avol::ScalarType::Float32;
      return true;
    default:
      return false;
  }
}

bool InPlaceLabel(int type, avol::LabelType& out)
{
  switch (type)
  {
    case VTK_UNSIGNED_CHAR:
      out = avol::LabelType::UInt8;
      return true;
    case VTK_UNSIGNED_SHORT:
      out = avol::LabelType::UInt16;
      return true;
    case VTK_SHORT:
      out = avol::LabelType::Int16;
      return true;
    case VTK_INT:
      out = avol::LabelType::Int32;
      return true;
    default:
      return false;
  }
}

void SetView(const ArrayView& a, const int dims[3], const void*& data, int outDims[3], avol::index_t inc[3])
{
  const int nc = a.Read == a.Source ? a.Source->GetNumberOfComponents() : 1;
  data = a.Read->GetVoidPointer(0);
  for (int k = 0; k < 3; ++k)
  {
    outDims[k] = dims[k];
  }
  inc[0] = nc;
  inc[1] = avol::index_t(nc) * dims[0];
  inc[2] = avol::index_t(nc) * dims[0] * dims[1];
}
} // namespace

struct vtkAttributedVolumeMapper::Internals
{
  avol::RayCaster Caster;
  vtkNew<vtkAttributedVolumeDisplay> Display;
  ArrayView Gray[avol::Frame::MaxVolumes], Labels;
  bool SameGrayTypes = true; // all classification volumes of one scalar type (else all float)
  avol::Statistics Stats;
  std::string KernelName; // the last frame's kernel ("" until a frame is cast)
  /// The arrays and images a frame reads, held from its reading of them to its end (EndFrame).
  std::vector<vtkSmartPointer<vtkObject>> FrameHolds;
  /// Lets go of them when a frame function returns, however it returns.
  struct EndFrame
  {
    Internals& Impl;
    ~EndFrame() { this->Impl.FrameHolds.clear(); }
  };
  /// A frame begins: the last one's statistics go (a frame that fails reports none).
  void StartFrame(vtkAttributedVolumeMapper* m)
  {
    // A frame starts afresh, as VTK's pipeline resets the abort flag before an algorithm
    // executes.
    m->SetAbortExecute(0);
    this->Stats = avol::Statistics();
    this->KernelName.clear();
    m->LastRenderTime = 0;
    m->LastNumberOfThreads = 0;
    this->Started = false;
    this->Rebuilt = false;
  }
  // A frame's StartEvent comes before its first ProgressEvent: of the rebuild after a change
  // of the data, which reports the first half of the frame's progress (Rebuilt), or of the
  // rays. EndEvent follows if StartEvent was sent.
  bool Started = false, Rebuilt = false;
  void Begin(vtkAttributedVolumeMapper* m)
  {
    if (!this->Started)
    {
      this->Started = true;
      m->InvokeEvent(vtkCommand::StartEvent);
    }
  }
  void End(vtkAttributedVolumeMapper* m)
  {
    if (this->Started)
    {
      this->Started = false;
      m->InvokeEvent(vtkCommand::EndEvent);
    }
  }
  /// The rebuild's progress: the first half of the frame's; false when the user asked to
  /// abort (AbortExecute; not the window's abort check, which would drop the whole rebuild at
  /// each interactive frame).
  bool RebuildProgress(vtkAttributedVolumeMapper* m, double fraction)
  {
    this->Begin(m);
    this->Rebuilt = true;
    m->UpdateProgress(0.5 * fraction);
    return !m->GetAbortExecute();
  }
  std::vector<unsigned char> Color;
  std::vector<float> Depth, DepthLimit, WindowDepth;
  // What the last Render drew, for Pick: its renderer, viewport and image size.
  std::vector<double> Position;
  std::vector<float> Normal;
  std::vector<std::int32_t> Label;
  vtkRenderer* DrawnFor = nullptr;
  int DrawnViewport[4] = { 0, 0, 0, 0 }; // x, y, width, height in display pixels
  int DrawnSize[2] = { 0, 0 };
  double SecondsPerRay = 0; // the mapper's own time per ray (smoothed), for the interactive LOD

  // The render windows' frames (StartEvent to EndEvent: every renderer and prop, drawing our
  // image, the swap), for the interactive image sample distance: what a window frame that drew
  // the volume spent beyond the mapper's own work (its renders up to their image's drawing)
  // does not shrink with the rays. One record per window the mapper renders in; a record ends
  // after WindowFramesToForget frames of its window in a row that did not render the mapper
  // (no observers left on windows it left; a volume hidden for a frame or two keeps its measure).
  struct WindowTiming
  {
    vtkWeakPointer<vtkRenderWindow> Window;
    unsigned long Tags[2] = { 0, 0 };
    std::chrono::steady_clock::time_point Start;
    bool InFrame = false;  // between the window's StartEvent and EndEvent
    bool Rendered = false; // this frame called the mapper's Render (complete or not)
    int FramesWithout = 0; // the window's frames in a row that did not
    double OwnSeconds = 0; // this frame: the mapper's renders, up to drawing their images
    double Pixels = 0;     // this frame: their viewports' pixels
    double Overhead = 0;   // the last frame that drew: its seconds beyond the mapper's own
    double LastPixels = 0; // the last frame that drew: its renders' viewport pixels
  };
  static constexpr int WindowFramesToForget = 8;
  std::vector<std::unique_ptr<WindowTiming>> Windows;
  vtkWeakPointer<vtkRenderWindow> LastWindow; // of the last Render

  /// The record of a window, observing it from now (this frame started before: not timed).
  WindowTiming& TimeWindow(vtkRenderWindow* window)
  {
    // A window that is gone took its observers with it.
    this->Windows.erase(std::remove_if(this->Windows.begin(), this->Windows.end(),
                          [](const std::unique_ptr<WindowTiming>& t) { return !t->Window; }),
      this->Windows.end());
    for (const std::unique_ptr<WindowTiming>& t : this->Windows)
    {
      if (t->Window == window)
      {
        return *t;
      }
    }
    this->Windows.emplace_back(new WindowTiming);
    WindowTiming& t = *this->Windows.back();
    vtkNew<vtkCallbackCommand> started, ended;
    started->SetClientData(&t);
    started->SetCallback([](vtkObject*, unsigned long, void* self, void*) {
      auto* in = static_cast<WindowTiming*>(self);
      in->Start = std::chrono::steady_clock::now();
      in->InFrame = true;
      in->Rendered = false;
      in->OwnSeconds = 0;
      in->Pixels = 0;
    });
    ended->SetClientData(&t);
    ended->SetCallback([](vtkObject* caller, unsigned long, void* self, void*) {
      auto* in = static_cast<WindowTiming*>(self);
      in->FramesWithout = in->InFrame && !in->Rendered ? in->FramesWithout + 1 : 0;
      if (in->FramesWithout >= WindowFramesToForget)
      {
        // The mapper is no longer drawn here: the record goes at the next TimeWindow (VTK keeps
        // a command alive while it executes, and restarts its walk of a modified list).
        caller->RemoveObserver(in->Tags[0]);
        caller->RemoveObserver(in->Tags[1]);
        in->Window = nullptr;
      }
      else if (in->InFrame && in->Pixels > 0)
      {
        const double frame = std::chrono::duration<double>(std::chrono::steady_clock::now() - in->Start).count();
        in->Overhead = std::max(frame - in->OwnSeconds, 0.0);
        in->LastPixels = in->Pixels;
      }
      in->InFrame = false;
    });
    t.Window = window;
    t.Tags[0] = window->AddObserver(vtkCommand::StartEvent, started);
    t.Tags[1] = window->AddObserver(vtkCommand::EndEvent, ended);
    return t;
  }
  void UntimeWindows()
  {
    for (const std::unique_ptr<WindowTiming>& t : this->Windows)
    {
      if (t->Window)
      {
        t->Window->RemoveObserver(t->Tags[0]);
        t->Window->RemoveObserver(t->Tags[1]);
      }
    }
    this->Windows.clear();
  }
  // The frames DrawnFor has started (its StartEvent), and the one the image was drawn in: a
  // later frame that did not draw this volume (hidden, removed, culled) left nothing of it
  // on screen to pick.
  vtkWeakPointer<vtkRenderer> Watched;
  unsigned long WatchTag = 0;
  unsigned long FramesStarted = 0, DrawnInFrame = 0;

  /// Counts the frames of the renderer drawn for (from now: this call is inside its frame).
  void WatchFrames(vtkRenderer* ren)
  {
    if (this->Watched != ren)
    {
      this->Unwatch();
      vtkNew<vtkCallbackCommand> started;
      started->SetClientData(this);
      started->SetCallback([](vtkObject* caller, unsigned long, void* self, void*) {
        // A hardware selection's passes (vtkPropPicker, vtkHardwareSelector) render the
        // renderer without changing the window's image: they do not count.
        if (!static_cast<vtkRenderer*>(caller)->GetSelector())
        {
          ++static_cast<Internals*>(self)->FramesStarted;
        }
      });
      this->WatchTag = ren->AddObserver(vtkCommand::StartEvent, started);
      this->Watched = ren;
    }
    this->DrawnInFrame = this->FramesStarted;
  }
  void Unwatch()
  {
    if (this->Watched)
    {
      this->Watched->RemoveObserver(this->WatchTag);
    }
    this->Watched = nullptr;
  }
  bool DrawnInLastFrameOf(vtkRenderer* ren) const
  {
    return ren && this->DrawnFor == ren && this->Watched == ren && this->DrawnInFrame == this->FramesStarted;
  }

  // Dual depth peeling of volumes (vtkRenderer::UseDepthPeelingForVolumes with translucent
  // geometry) renders the volume once per peel, into its own framebuffers with shaders of its
  // own, which a CPU image cannot take part in: drawn there, the volume came out striped and
  // tinted, and its rays were cast six times a frame. Instead the frame is rendered once,
  // after the peeling, at the renderer's EndEvent: over the translucent geometry, as without
  // the option (and as VTK's other volumes are without it). Every volume of the mapper the
  // renderer peeled (one mapper may serve several), each once.
  struct Deferral
  {
    vtkWeakPointer<vtkRenderer> Renderer;
    unsigned long Tag = 0;
    std::vector<vtkWeakPointer<vtkVolume>> Volumes;
  };
  std::vector<Deferral> Deferred;

  void Defer(vtkAttributedVolumeMapper* owner, vtkRenderer* ren, vtkVolume* vol)
  {
    auto d = std::find_if(this->Deferred.begin(), this->Deferred.end(), [ren](const Deferral& x) { return x.Renderer == ren; });
    if (d == this->Deferred.end())
    {
      vtkNew<vtkCallbackCommand> ended;
      ended->SetClientData(owner);
      ended->SetCallback([](vtkObject* caller, unsigned long, void* self, void*) {
        auto* mapper = static_cast<vtkAttributedVolumeMapper*>(self);
        Internals& in = *mapper->Impl;
        auto* r = static_cast<vtkRenderer*>(caller);
        auto it = std::find_if(in.Deferred.begin(), in.Deferred.end(), [r](const Deferral& x) { return x.Renderer == r; });
        if (it == in.Deferred.end())
        {
          return;
        }
        r->RemoveObserver(it->Tag);
        std::vector<vtkSmartPointer<vtkVolume>> volumes;
        for (vtkVolume* v : it->Volumes)
        {
          if (v)
          {
            volumes.emplace_back(v);
          }
        }
        in.Deferred.erase(it);
        for (vtkVolume* v : volumes)
        {
          mapper->Render(r, v);
        }
      });
      Deferral fresh;
      fresh.Renderer = ren;
      fresh.Tag = ren->AddObserver(vtkCommand::EndEvent, ended);
      this->Deferred.push_back(fresh);
      d = this->Deferred.end() - 1;
    }
    if (std::find(d->Volumes.begin(), d->Volumes.end(), vol) == d->Volumes.end())
    {
      d->Volumes.emplace_back(vol); // (a later peel of the same frame adds nothing)
    }
  }
  void Undefer()
  {
    for (Deferral& d : this->Deferred)
    {
      if (d.Renderer)
      {
        d.Renderer->RemoveObserver(d.Tag);
      }
    }
    this->Deferred.clear();
  }
  ~Internals()
  {
    this->Unwatch();
    this->UntimeWindows();
    this->Undefer();
  }
};

vtkAttributedVolumeMapper::vtkAttributedVolumeMapper()
  : Impl(new Internals)
{
  // 0: the image, 1: an optional label map, 2..4: optional classification volumes 1..3.
  this->SetNumberOfInputPorts(2 + avol::Frame::MaxVolumes - 1);
  this->SetInputArrayToProcess(
    0, 0, 0, vtkDataObject::FIELD_ASSOCIATION_POINTS, vtkDataSetAttributes::SCALARS);
  this->SetLabelArrayName("Labels");
  // The display's errors (a depth read or an upload failing, ...) are the mapper's: its
  // ErrorEvent observers see them.
  this->Impl->Display->SetReporter(this);
}

vtkAttributedVolumeMapper::~vtkAttributedVolumeMapper()
{
  this->SetObjectTable(nullptr);
  this->SetOracleImage(nullptr);
  this->SetLabelArrayName(nullptr);
  this->SetGrayArrayName(nullptr);
  this->SetColorArrayName(nullptr);
}

int vtkAttributedVolumeMapper::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkImageData");
  if (port >= 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

bool vtkAttributedVolumeMapper::IsLabelType(int type)
{
  switch (type)
  {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
      return true;
    default:
      return false;
  }
}

void vtkAttributedVolumeMapper::SetLabelMapConnection(vtkAlgorithmOutput* output)
{
  this->SetInputConnection(1, output);
}

void vtkAttributedVolumeMapper::SetLabelMapData(vtkImageData* labels)
{
  this->SetInputDataInternal(1, labels);
}

namespace
{
bool ValidClassificationVolume(vtkAttributedVolumeMapper* m, int volume)
{
  if (volume < 1 || volume >= avol::Frame::MaxVolumes)
  {
    vtkErrorWithObjectMacro(m, "Classification volume " << volume << " is not in 1.." << avol::Frame::MaxVolumes - 1
                                                       << " (volume 0 is the gray-value array).");
    return false;
  }
  return true;
}
} // namespace

void vtkAttributedVolumeMapper::SetClassificationArrayName(int volume, const char* name)
{
  if (ValidClassificationVolume(this, volume))
  {
    std::string& n = this->ClassificationArrayNames[volume];
    if (n != (name ? name : ""))
    {
      n = name ? name : "";
      this->Modified();
    }
  }
}

const char* vtkAttributedVolumeMapper::GetClassificationArrayName(int volume) const
{
  return volume >= 1 && volume < avol::Frame::MaxVolumes && !this->ClassificationArrayNames[volume].empty()
    ? this->ClassificationArrayNames[volume].c_str()
    : nullptr;
}

void vtkAttributedVolumeMapper::SetClassificationVolumeConnection(int volume, vtkAlgorithmOutput* output)
{
  if (ValidClassificationVolume(this, volume))
  {
    this->SetInputConnection(1 + volume, output);
  }
}

void vtkAttributedVolumeMapper::SetClassificationVolumeData(int volume, vtkImageData* image)
{
  if (ValidClassificationVolume(this, volume))
  {
    this->SetInputDataInternal(1 + volume, image);
  }
}

int vtkAttributedVolumeMapper::GetNumberOfClassificationVolumes()
{
  int n = 1;
  for (int v = 1; v < avol::Frame::MaxVolumes; ++v)
  {
    if (!this->ClassificationArrayNames[v].empty() || this->GetNumberOfInputConnections(1 + v) > 0)
    {
      n = v + 1;
    }
  }
  return n;
}

vtkMTimeType vtkAttributedVolumeMapper::GetMTime()
{
  vtkMTimeType t = this->Superclass::GetMTime();
  if (this->ObjectTable)
  {
    t = std::max(t, this->ObjectTable->GetMTime());
  }
  return t;
}

namespace
{
/// Everything of the VTK scene the core needs, gathered and validated in one place.
class FrameBuilder
{
public:
  /// `threads`: the frame's, for the passes over arrays read afresh (their ranges, their
  /// conversions), which report to it.
  FrameBuilder(vtkAttributedVolumeMapper* mapper, vtkAttributedVolumeMapper::Internals& impl,
    const avol::Parallelism& threads)
    : Mapper(mapper)
    , Impl(impl)
    , Threads(threads)
  {
  }

  /// Fills `frame` for an image of width x height at the given aspect; on failure returns a
  /// message (RayCaster::Aborted: stopped by the progress callback). Invalidates the caster's
  /// data caches when the arrays changed.
  std::string Build(vtkRenderer* ren, vtkVolume* vol, int width, int height, double aspect, avol::Frame& frame);

private:
  vtkAttributedVolumeMapper* Mapper;
  vtkAttributedVolumeMapper::Internals& Impl;
  const avol::Parallelism Threads;

  std::string Arrays(vtkImageData* image, vtkImageData* labelImage, avol::Frame& frame, bool& changed);
  std::string Lights(vtkRenderer* ren, avol::Frame& frame);
};

std::string FrameBuilder::Arrays(
  vtkImageData* image, vtkImageData* labelImage, avol::Frame& frame, bool& changed)
{
  vtkAttributedVolumeMapper* m = this->Mapper;
  int dims[3];
  image->GetDimensions(dims);
  const vtkIdType n = vtkIdType(dims[0]) * dims[1] * dims[2];
  if (n <= 0 || dims[0] < 1 || dims[1] < 1 || dims[2] < 1)
  {
    return "the input image is empty";
  }
  vtkDataArray* gray = nullptr;
  std::string asked = " (no active scalars)"; // what selected the gray values, for the error
  if (m->GetGrayArrayName())
  {
    asked = std::string(" named \"") + m->GetGrayArrayName() + "\"";
    gray = image->GetPointData()->GetArray(m->GetGrayArrayName());
  }
  else if (m->GetScalarMode() != VTK_SCALAR_MODE_DEFAULT)
  {
    // vtkVolumeMapper's own selection (SetScalarModeTo..., SelectScalarArray), as VTK's
    // volume mappers honour it.
    int cellFlag = 0;
    gray = vtkAbstractMapper::GetScalars(
      image, m->GetScalarMode(), m->GetArrayAccessMode(), m->GetArrayId(), m->GetArrayName(), cellFlag);
    if (gray && cellFlag)
    {
      return std::string("the scalar mode selects ") + (cellFlag == 1 ? "cell" : "field") +
        " data: the gray values must be point data";
    }
    if (!gray)
    {
      return "the input has no gray-value array selected by the scalar mode";
    }
  }
  else if (vtkInformation* info = m->GetInputArrayInformation(0))
  {
    // SetInputArrayToProcess(0, ...): by name or by attribute type, point data only.
    const int association = info->Has(vtkDataObject::FIELD_ASSOCIATION())
      ? info->Get(vtkDataObject::FIELD_ASSOCIATION())
      : vtkDataObject::FIELD_ASSOCIATION_POINTS;
    if (association != vtkDataObject::FIELD_ASSOCIATION_POINTS &&
      association != vtkDataObject::FIELD_ASSOCIATION_POINTS_THEN_CELLS)
    {
      return "input array 0 (SetInputArrayToProcess) has field association " + std::to_string(association) +
        ": the gray values must be point data (FIELD_ASSOCIATION_POINTS)";
    }
    if (info->Has(vtkDataObject::FIELD_NAME()))
    {
      gray = image->GetPointData()->GetArray(info->Get(vtkDataObject::FIELD_NAME()));
      asked = std::string(" named \"") + info->Get(vtkDataObject::FIELD_NAME()) + "\" (SetInputArrayToProcess)";
    }
    else if (info->Has(vtkDataObject::FIELD_ATTRIBUTE_TYPE()))
    {
      gray = image->GetPointData()->GetAttribute(info->Get(vtkDataObject::FIELD_ATTRIBUTE_TYPE()));
    }
  }
  if (!gray)
  {
    return "the input has no gray-value point array" + asked;
  }
  if (gray->GetNumberOfComponents() != 1)
  {
    // (Component 0 was read silently.) The RGB colour of §3.1 is SetColorArrayName's.
    return std::string("the gray-value array \"") + (gray->GetName() ? gray->GetName() : "") + "\" has " +
      std::to_string(gray->GetNumberOfComponents()) +
      " components: the gray values must be one (extract one, e.g. with vtkImageExtractComponents)";
  }
  vtkDataArray* labels = nullptr;
  vtkImageData* li = labelImage ? labelImage : image;
  if (labelImage && !SameGrid(labelImage, image))
  {
    return "the label map on input port 1 is not on the gray-value image's grid (dimensions, spacing, "
           "direction and the first point's position must match)";
  }
  const char* name = m->GetLabelArrayName();
  labels = name ? li->GetPointData()->GetArray(name) : nullptr;
  if (!labels && labelImage)
  {
    labels = labelImage->GetPointData()->GetScalars();
  }
  if (!labels)
  {
    return std::string("the input has no label point array named \"") + (name ? name : "") + "\"";
  }
  if (gray->GetNumberOfTuples() != n || labels->GetNumberOfTuples() != n)
  {
    return "the gray-value and label arrays must have one value per point of the image";
  }
  if (!vtkAttributedVolumeMapper::IsLabelType(labels->GetDataType()))
  {
    return std::string("the label array \"") + (labels->GetName() ? labels->GetName() : "") +
      "\" has the non-integer type " + labels->GetDataTypeAsString();
  }
  if (labels->GetNumberOfComponents() != 1)
  {
    return "the label array must have one component";
  }

  changed = false;
  // The classification volumes 1.. (paper §2.5.1): arrays of the input, or images on ports 2..
  vtkDataArray* volumes[avol::Frame::MaxVolumes] = { gray };
  vtkImageData* holders[avol::Frame::MaxVolumes] = { image }; // the images holding them
  const int numberOfVolumes = m->GetNumberOfClassificationVolumes();
  for (int v = 1; v < numberOfVolumes; ++v)
  {
    vtkImageData* source = image;
    std::string where = "the input";
    if (m->GetNumberOfInputConnections(1 + v) > 0)
    {
      if (m->GetInputAlgorithm(1 + v, 0))
      {
        m->GetInputAlgorithm(1 + v, 0)->Update();
      }
      source = vtkImageData::SafeDownCast(m->GetInputDataObject(1 + v, 0));
      where = "classification volume " + std::to_string(v) + "'s image";
      if (!source || !SameGrid(source, image))
      {
        return "classification volume " + std::to_string(v) +
          " is not an image on the gray-value image's grid (dimensions, spacing, direction and the first "
          "point's position must match)";
      }
    }
    const char* name = m->GetClassificationArrayName(v);
    holders[v] = source;
    volumes[v] = name ? source->GetPointData()->GetArray(name)
                      : (source != image ? source->GetPointData()->GetScalars() : nullptr);
    if (!volumes[v])
    {
      // (Volumes are numbered without gaps: one beyond it makes this one needed too.)
      const std::string needed = v + 1 < numberOfVolumes
        ? " (classification volume " + std::to_string(numberOfVolumes - 1) + " is set: volumes 1 to it are needed)"
        : std::string();
      return "classification volume " + std::to_string(v) + ": " + where + " has no point array" +
        (name ? std::string(" named \"") + name + "\"" : std::string(" (no array name set, no active scalars)")) +
        needed;
    }
    if (volumes[v]->GetNumberOfTuples() != n || volumes[v]->GetNumberOfComponents() != 1)
    {
      return "classification volume " + std::to_string(v) + " must have one value (one component) per point of the image";
    }
  }
  // The frame holds what it reads until it ends: an observer of its progress that removes an
  // array from its image (or the image from the pipeline) does not free memory the passes and
  // the rays read (a segmentation fault in the rebuild). The next frame sees the change.
  this->Impl.FrameHolds.clear();
  this->Impl.FrameHolds.emplace_back(li);
  this->Impl.FrameHolds.emplace_back(labels);
  for (int v = 0; v < numberOfVolumes; ++v) // (holders[0] is the image)
  {
    this->Impl.FrameHolds.emplace_back(holders[v]);
    this->Impl.FrameHolds.emplace_back(volumes[v]);
  }
  // The core reads all volumes with one scalar type: in place when they share one it reads.
  bool sameType = true;
  for (int v = 1; v < numberOfVolumes; ++v)
  {
    sameType &= volumes[v]->GetDataType() == gray->GetDataType();
  }
  const int arrays = numberOfVolumes + 1; // the gray values' and the labels'
  const bool retype = sameType != this->Impl.SameGrayTypes;
  this->Impl.SameGrayTypes = sameType;
  for (int v = 0; v < numberOfVolumes; ++v)
  {
    ArrayView& view = this->Impl.Gray[v];
    if (retype)
    {
      view = ArrayView();
    }
    if (view.Update(volumes[v], holders[v]))
    {
      changed = true;
      // Each array read afresh reports its share of the progress: its range, its conversion.
      const avol::Parallelism share = this->Threads.Part(double(v) / arrays, double(v + 1) / arrays);
      avol::ScalarType t;
      double offset, scale;
      if (!RangeOf(volumes[v], true, view.ReadRange, share.Part(0.0, 0.5)))
      {
        return avol::RayCaster::Aborted;
      }
      GrayTransformFor(volumes[v], view.ReadRange, offset, scale);
      if ((!sameType || !InPlaceGray(volumes[v]->GetDataType(), t) ||
            !volumes[v]->HasStandardMemoryLayout() || scale != 1 || offset != 0) &&
        !view.ConvertTo<float>(share.Part(0.5, 1.0), scale, offset))
      {
        return avol::RayCaster::Aborted;
      }
    }
  }
  for (int v = numberOfVolumes; v < avol::Frame::MaxVolumes; ++v)
  {
    changed |= this->Impl.Gray[v].Source != nullptr;
    this->Impl.Gray[v] = ArrayView();
  }
  if (this->Impl.Labels.Update(labels, li))
  {
    changed = true;
    avol::LabelType t;
    double* r = this->Impl.Labels.ReadRange; // (read in place: the source's)
    const avol::Parallelism share = this->Threads.Part(double(numberOfVolumes) / arrays, 1.0);
    if (!RangeOf(labels, false, r, share.Part(0.0, 0.5)))
    {
      return avol::RayCaster::Aborted;
    }
    if (r[0] < VTK_INT_MIN || r[1] > VTK_INT_MAX)
    {
      // The Label image reports labels as 32-bit integers.
      return this->Impl.Labels.Fail("label values beyond the range of a 32-bit integer are not supported");
    }
    if (r[1] - r[0] > double(1 << 24))
    {
      // A dense lookup table would be too large: the labels' ranks among the distinct values.
      switch (this->Impl.Labels.Compact(std::size_t(1) << 24, share.Part(0.5, 1.0)))
      {
        case ArrayView::Compaction::Done:
          break;
        case ArrayView::Compaction::TooManyLabels:
          return this->Impl.Labels.Fail("the label map holds more than 2^24 distinct labels");
        case ArrayView::Compaction::Stopped:
          return avol::RayCaster::Aborted;
      }
    }
    else if ((!InPlaceLabel(labels->GetDataType(), t) || !labels->HasStandardMemoryLayout()) &&
      !this->Impl.Labels.ConvertTo<int>(share.Part(0.5, 1.0)))
    {
      return avol::RayCaster::Aborted;
    }
  }
  else if (!this->Impl.Labels.Failure.empty())
  {
    return this->Impl.Labels.Failure; // (the same labels as the frame that failed on them)
  }

  for (int v = 0; v < numberOfVolumes; ++v)
  {
    avol::VolumeView& gv = frame.Gray[v];
    InPlaceGray(this->Impl.Gray[v].Read->GetDataType(), gv.Type);
    SetView(this->Impl.Gray[v], dims, gv.Data, gv.Dims, gv.Inc);
    gv.Range[0] = this->Impl.Gray[v].ReadRange[0];
    gv.Range[1] = this->Impl.Gray[v].ReadRange[1];
  }
  frame.NumberOfVolumes = numberOfVolumes;

  frame.ColorData = nullptr;
  frame.ColorComponents = 0;
  if (const char* cname = m->GetColorArrayName())
  {
    vtkDataArray* rgb = image->GetPointData()->GetArray(cname);
    if (!rgb)
    {
      return std::string("the input has no colour point array named \"") + cname + "\"";
    }
    const int nc = rgb->GetNumberOfComponents();
    if (rgb->GetDataType() != VTK_UNSIGNED_CHAR || (nc != 3 && nc != 4) || rgb->GetNumberOfTuples() != n ||
      !rgb->HasStandardMemoryLayout())
    {
      return std::string("the colour array \"") + cname +
        "\" must be unsigned char RGB or RGBA with one tuple per point";
    }
    frame.ColorData = static_cast<const unsigned char*>(rgb->GetVoidPointer(0));
    frame.ColorComponents = nc;
    frame.ColorInc[0] = nc;
    frame.ColorInc[1] = avol::index_t(nc) * dims[0];
    frame.ColorInc[2] = avol::index_t(nc) * dims[0] * dims[1];
  }

  avol::LabelView& lv = frame.Labels;
  InPlaceLabel(this->Impl.Labels.Read->GetDataType(), lv.Type);
  SetView(this->Impl.Labels, dims, lv.Data, lv.Dims, lv.Inc);
  lv.Range[0] = std::int64_t(this->Impl.Labels.ReadRange[0]);
  lv.Range[1] = std::int64_t(this->Impl.Labels.ReadRange[1]);
  return std::string();
}

/// Where a light is this frame, in world coordinates: where the renderer's light following
/// (vtkRenderer::UpdateLightsGeometryToFollowCamera, which only a window frame runs) puts
/// headlights and camera lights for the current camera, then the light's transform, as
/// vtkLight::GetTransformedPosition does. A headless frame, or one after the camera moved, is
/// lit as the window frame of that camera is, and the user's light is not changed.
void LightGeometry(vtkRenderer* ren, vtkLight* l, double p[3], double f[3])
{
  l->GetPosition(p);
  l->GetFocalPoint(f);
  vtkMatrix4x4* m = l->GetTransformMatrix();
  vtkCamera* cam = ren->GetActiveCamera();
  if (ren->GetLightFollowCamera() && cam)
  {
    if (l->LightTypeIsHeadlight())
    {
      cam->GetPosition(p);
      cam->GetFocalPoint(f);
    }
    else if (l->LightTypeIsCameraLight())
    {
      m = cam->GetCameraLightTransformMatrix();
    }
  }
  if (m)
  {
    for (double* q : { p, f })
    {
      double h[4] = { q[0], q[1], q[2], 1.0 };
      m->MultiplyPoint(h, h);
      for (int a = 0; a < 3; ++a)
      {
        q[a] = h[a];
      }
    }
  }
}

std::string FrameBuilder::Lights(vtkRenderer* ren, avol::Frame& frame)
{
  frame.Lights.clear();
  vtkLightCollection* lights = ren->GetLights();
  vtkCollectionSimpleIterator it;
  lights->InitTraversal(it);
  int index = -1; // in the renderer's collection
  bool switchedOn = false; // a light of intensity 0 is on: the renderer creates no headlight
  while (vtkLight* l = lights->GetNextLight(it))
  {
    ++index;
    switchedOn |= l->GetSwitch() != 0;
    if (!l->GetSwitch() || l->GetIntensity() <= 0)
    {
      continue;
    }
    avol::LightDesc d;
    double p[3], f[3], c[3];
    LightGeometry(ren, l, p, f);
    d.Positional = l->GetPositional() != 0;
    d.Position = avol::dvec3(p[0], p[1], p[2]);
    const avol::dvec3 dir = d.Position - avol::dvec3(f[0], f[1], f[2]);
    d.Direction = glm::length(dir) > 0 ? glm::normalize(dir) : avol::dvec3(0, 0, 1);
    const double k = l->GetIntensity();
    l->GetDiffuseColor(c);
    d.Color = avol::vec3(float(c[0] * k), float(c[1] * k), float(c[2] * k));
    l->GetSpecularColor(c);
    d.SpecularColor = avol::vec3(float(c[0] * k), float(c[1] * k), float(c[2] * k));
    d.ConeAngle = l->GetConeAngle();
    d.Exponent = l->GetExponent();
    l->GetAttenuationValues(d.Attenuation);
    const double values[] = { k, d.Position.x, d.Position.y, d.Position.z, f[0], f[1], f[2], d.Color.r, d.Color.g,
      d.Color.b, d.SpecularColor.r, d.SpecularColor.g, d.SpecularColor.b, d.ConeAngle, d.Exponent,
      d.Attenuation[0], d.Attenuation[1], d.Attenuation[2] };
    if (!AllFinite(values, std::size(values)))
    {
      return "light " + std::to_string(index) +
        " of the renderer has a parameter that is not finite (intensity, colour, position, focal point, cone angle, "
        "exponent or attenuation)";
    }
    if (d.Color.r < 0 || d.Color.g < 0 || d.Color.b < 0 || d.SpecularColor.r < 0 || d.SpecularColor.g < 0 ||
      d.SpecularColor.b < 0 || d.Exponent < 0 || d.Attenuation[0] < 0 || d.Attenuation[1] < 0 ||
      d.Attenuation[2] < 0)
    {
      return "light " + std::to_string(index) + " of the renderer has a negative colour, exponent or attenuation";
    }
    frame.Lights.push_back(d);
  }
  if (!switchedOn && ren->GetAutomaticLightCreation())
  {
    // The renderer creates its headlight on its first render when no light is on
    // (vtkOpenGLRenderer::UpdateLights); the headless path may come first.
    vtkCamera* cam = ren->GetActiveCamera();
    avol::LightDesc d;
    double p[3], f[3];
    cam->GetPosition(p);
    cam->GetFocalPoint(f);
    d.Position = avol::dvec3(p[0], p[1], p[2]);
    d.Direction = glm::normalize(d.Position - avol::dvec3(f[0], f[1], f[2]));
    frame.Lights.push_back(d);
  }
  return std::string();
}

std::string FrameBuilder::Build(vtkRenderer* ren, vtkVolume* vol, int width, int height,
  double aspect, avol::Frame& frame)
{
  vtkAttributedVolumeMapper* m = this->Mapper;
  if (!ren || !vol)
  {
    return "a renderer and a volume are required";
  }
  if (m->GetBlendMode() != vtkVolumeMapper::COMPOSITE_BLEND)
  {
    return "blend mode " + std::to_string(m->GetBlendMode()) +
      " is not supported: the mapper composites its objects' surfaces front to back (COMPOSITE_BLEND)";
  }
  if (m->GetNumberOfInputConnections(0) < 1 && !m->GetInputDataObject(0, 0))
  {
    return "no input";
  }
  if (m->GetInputAlgorithm(0, 0))
  {
    m->GetInputAlgorithm(0, 0)->Update();
  }
  vtkImageData* image = vtkImageData::SafeDownCast(m->GetInputDataObject(0, 0));
  vtkImageData* labelImage = nullptr;
  if (m->GetNumberOfInputConnections(1) > 0)
  {
    if (m->GetInputAlgorithm(1, 0))
    {
      m->GetInputAlgorithm(1, 0)->Update();
    }
    labelImage = vtkImageData::SafeDownCast(m->GetInputDataObject(1, 0));
  }
  if (!image)
  {
    return "the input is not a vtkImageData";
  }
  vtkAttributedObjectTable* table = m->GetObjectTable();
  if (!table)
  {
    return "no object table (SetObjectTable)";
  }
  // A negative spacing mirrors the grid along its axis, as a negative column of the direction
  // matrix does: both only enter the index-to-world matrix.
  const double* spacing = image->GetSpacing();
  for (int a = 0; a < 3; ++a)
  {
    if (!(spacing[a] != 0) || !std::isfinite(spacing[a]))
    {
      return "the image spacing must be non-zero and finite";
    }
  }
  if (!AllFinite(image->GetOrigin(), 3))
  {
    return "the image origin must be finite"; // (it was reported as a singular transform)
  }
  if (!(std::fabs(image->GetDirectionMatrix()->Determinant()) > 1e-12))
  {
    return "the image's direction matrix is singular or not finite";
  }
  bool dataChanged = false;
  std::string err;
  // A view may have recorded its new source before its range or conversion was done (out of
  // memory, stopped, an exception of a progress observer): all are forgotten, so that the next
  // frame reads the arrays afresh.
  auto forget = [this]
  {
    for (ArrayView& v : this->Impl.Gray)
    {
      v = ArrayView();
    }
    this->Impl.Labels = ArrayView();
    this->Impl.Caster.InvalidateData();
  };
  try
  {
    err = this->Arrays(image, labelImage, frame, dataChanged);
  }
  catch (...)
  {
    forget();
    throw;
  }
  if (err == avol::RayCaster::Aborted)
  {
    forget();
  }
  else if (dataChanged)
  {
    // At once, even if this frame fails below or in Prepare: the arrays' times are recorded
    // now, and the next frame would not see the change again.
    this->Impl.Caster.InvalidateData();
  }
  if (!err.empty())
  {
    return err;
  }

  // index (of the arrays) -> world: vtkVolume matrix x index-to-physical x extent offset.
  int ext[6];
  image->GetExtent(ext);
  vtkNew<vtkMatrix4x4> shift;
  shift->SetElement(0, 3, ext[0]);
  shift->SetElement(1, 3, ext[2]);
  shift->SetElement(2, 3, ext[4]);
  vtkNew<vtkMatrix4x4> i2w;
  vtkMatrix4x4::Multiply4x4(image->GetIndexToPhysicalMatrix(), shift, i2w);
  vtkMatrix4x4* user = vol->GetMatrix();
  if (!(user->GetElement(3, 0) == 0 && user->GetElement(3, 1) == 0 && user->GetElement(3, 2) == 0 &&
        user->GetElement(3, 3) == 1))
  {
    // (A projective one was taken as its affine part for the points but not for the bounds.)
    return "the volume's matrix must be affine (its last row 0 0 0 1)";
  }
  vtkMatrix4x4::Multiply4x4(user, i2w, i2w);
  frame.IndexToWorld = ToGlm(i2w);
  const double det = glm::determinant(frame.IndexToWorld);
  if (!(std::fabs(det) > 0) || !std::isfinite(det))
  {
    return "the volume's transform is singular";
  }
  frame.WorldToIndex = glm::inverse(frame.IndexToWorld);

  vtkCamera* cam = ren->GetActiveCamera();
  {
    // (Before the lights: a headlight follows the camera, and a NaN position was reported as
    // light 0's.)
    double geometry[11];
    cam->GetPosition(geometry);
    cam->GetFocalPoint(geometry + 3);
    cam->GetViewUp(geometry + 6);
    geometry[9] = cam->GetViewAngle();
    geometry[10] = cam->GetParallelScale();
    if (!AllFinite(geometry, std::size(geometry)))
    {
      return "the camera's position, focal point, view-up, view angle or parallel scale is not finite";
    }
  }
  double range[2];
  cam->GetClippingRange(range);
  if (!cam->GetParallelProjection() && !(range[0] > 0))
  {
    // (Behind the eye a perspective projection turns over: every depth came out as the far
    // plane's.)
    return "a perspective camera's near clipping plane must lie in front of it (a positive distance)";
  }
  frame.Camera.WorldToNdc = ToGlm(cam->GetCompositeProjectionTransformMatrix(aspect, -1, 1));
  // The inverse from the inverses of its factors, not of the product: when the near plane is
  // tiny against the eye's distance from the origin (VTK's ResetCameraClippingRange puts it at
  // 1e-20 when everything is behind the camera) the product's depth rows round to multiples
  // of each other, and its inverse is not finite, where the factors' inverses are.
  frame.Camera.NdcToWorld = glm::inverse(ToGlm(cam->GetViewTransformMatrix())) *
    glm::inverse(ToGlm(cam->GetProjectionTransformMatrix(aspect, -1, 1)));
  frame.Camera.Parallel = cam->GetParallelProjection() != 0;
  double cp[3];
  cam->GetPosition(cp);
  frame.Camera.Position = avol::dvec3(cp[0], cp[1], cp[2]);
  frame.Width = width;
  frame.Height = height;
  err = this->Lights(ren, frame);
  if (!err.empty())
  {
    return err;
  }

  frame.Objects.clear();
  const ArrayView& labels = this->Impl.Labels;
  const ArrayView* grayViews = this->Impl.Gray;
  for (int i = 0; i < table->GetNumberOfObjects(); ++i)
  {
    const vtkAttributedObjectTable::Entry* e = table->GetEntry(i);
    avol::ObjectDesc d;
    d.ReportedLabel = e->Label;
    if (!labels.CoreLabel(e->Label, d.Label))
    {
      continue; // a label absent from a compacted map: nothing of it can be drawn
    }
    // Ranges in the units of the values the core reads (see GrayTransformFor).
    if (e->Volume >= 0 && e->Volume < avol::Frame::MaxVolumes)
    {
      d.Lower = grayViews[e->Volume].ToRead(e->Lower);
      d.Upper = grayViews[e->Volume].ToRead(e->Upper);
    }
    else
    {
      d.Lower = e->Lower;
      d.Upper = e->Upper;
    }
    d.ColorClass = e->ColorClass;
    for (int a = 0; a < 3; ++a)
    {
      d.ColorCentre[a] = e->ColorCentre[a];
      for (int k = 0; k < 3; ++k)
      {
        d.ColorMetric[k][a] = e->ColorMetric[3 * a + k]; // glm: [column][row]
      }
    }
    d.Volume = e->Volume;
    d.Manual = e->Manual;
    d.Visible = e->Visible;
    for (int k = 0; k < 3; ++k)
    {
      d.Color[k] = float(e->Color[k]);
    }
    d.Opacity = float(e->Opacity);
    d.Ambient = float(e->Ambient);
    d.Diffuse = float(e->Diffuse);
    d.Specular = float(e->Specular);
    d.SpecularPower = float(e->SpecularPower);
    frame.Objects.push_back(d);
  }

  avol::RenderSettings& s = frame.Settings;
  s.Mode = avol::RenderMode(m->GetRenderMode());
  s.Kernel = avol::Reconstruction(m->GetInterpolation());
  s.Locator = avol::SurfaceLocator(m->GetSurfaceLocator());
  s.Gradient = avol::GradientMethod(m->GetGradientMethod());
  s.Attributes = avol::AttributeKernel(m->GetAttributeInterpolation());
  s.AttributeThreshold = m->GetAttributeThreshold();
  s.Tolerance = m->GetSurfaceTolerance();
  s.MaxRefinementSteps = m->GetMaximumRefinementSteps();
  s.ReferenceKernel = m->GetUseReferenceKernel() != 0;
  s.EmptySpaceSkipping = m->GetEmptySpaceSkipping() != 0;
  s.Shadows = m->GetShadows() != 0;
  s.ColorDepth = m->GetColorDepth();
  s.ProfileStages = m->GetStageTiming() != 0;

  // Clipping planes (world) and cropping (data coordinates, i.e. before the vtkVolume matrix).
  frame.ClippingPlanes.clear();
  if (vtkPlaneCollection* planes = m->GetClippingPlanes())
  {
    vtkCollectionSimpleIterator pit;
    planes->InitTraversal(pit);
    while (vtkPlane* plane = planes->GetNextPlane(pit))
    {
      double n[3], o[3];
      plane->GetNormal(n);
      plane->GetOrigin(o);
      avol::ClipPlane cp;
      cp.Normal = avol::dvec3(n[0], n[1], n[2]);
      if (!std::isfinite(glm::length(cp.Normal)) || !AllFinite(o, 3))
      {
        return "a clipping plane's normal or origin is not finite";
      }
      if (!(glm::length(cp.Normal) > 0))
      {
        return "a clipping plane has a zero normal";
      }
      cp.Offset = -glm::dot(cp.Normal, avol::dvec3(o[0], o[1], o[2]));
      if (vtkAbstractTransform* t = plane->GetTransform())
      {
        // vtkImplicitFunction's transform maps world points into the plane's coordinates
        // before it is evaluated: n . (A x + b - o) = (A^T n) . x + n . (b - o).
        vtkLinearTransform* linear = vtkLinearTransform::SafeDownCast(t);
        if (!linear)
        {
          return "a clipping plane's transform is not linear";
        }
        const avol::dmat4 m = ToGlm(linear->GetMatrix());
        const avol::dvec3 b(m[3]);
        cp.Offset += glm::dot(cp.Normal, b);
        cp.Normal = glm::transpose(avol::dmat3(m)) * cp.Normal;
        if (!(glm::length(cp.Normal) > 0) || !std::isfinite(glm::length(cp.Normal)) || !std::isfinite(cp.Offset))
        {
          return "a clipping plane's transform is singular or not finite";
        }
      }
      const double length = glm::length(cp.Normal);
      cp.Normal /= length;
      cp.Offset /= length;
      frame.ClippingPlanes.push_back(cp);
    }
  }
  frame.Cropping = m->GetCropping() != 0;
  m->GetCroppingRegionPlanes(frame.CroppingPlanes);
  if (frame.Cropping && !AllFinite(frame.CroppingPlanes, 6))
  {
    return "a cropping region plane is not finite";
  }
  if (frame.Cropping && !(frame.CroppingPlanes[0] <= frame.CroppingPlanes[1] &&
                           frame.CroppingPlanes[2] <= frame.CroppingPlanes[3] &&
                           frame.CroppingPlanes[4] <= frame.CroppingPlanes[5]))
  {
    return "the cropping region planes must come in order (xmin <= xmax, ymin <= ymax, zmin <= zmax)";
  }
  frame.CroppingRegionFlags = m->GetCroppingRegionFlags();
  frame.WorldToData = glm::inverse(ToGlm(vol->GetMatrix()));

  // Smallest voxel edge in world units.
  double voxel = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a)
  {
    if (frame.Labels.Dims[a] > 1)
    {
      voxel = std::min(voxel, glm::length(avol::dvec3(frame.IndexToWorld[a])));
    }
  }
  if (!std::isfinite(voxel))
  {
    voxel = glm::length(avol::dvec3(frame.IndexToWorld[0]));
  }
  if (m->GetAutoAdjustSampleDistances())
  {
    // The pixel footprint at the volume's centre (paper §2.4), within [voxel/32, voxel/2].
    const avol::dvec3 centre = avol::dvec3(frame.IndexToWorld *
      glm::dvec4(0.5 * (frame.Labels.Dims[0] - 1), 0.5 * (frame.Labels.Dims[1] - 1),
        0.5 * (frame.Labels.Dims[2] - 1), 1.0));
    double footprint;
    if (frame.Camera.Parallel)
    {
      footprint = 2.0 * cam->GetParallelScale() / height;
    }
    else
    {
      double dop[3];
      cam->GetDirectionOfProjection(dop);
      const double depth = std::max(glm::dot(centre - frame.Camera.Position, avol::dvec3(dop[0], dop[1], dop[2])), 0.0);
      footprint = 2.0 * depth * std::tan(vtkMath::RadiansFromDegrees(cam->GetViewAngle() * 0.5)) / height;
    }
    s.SampleDistance = std::min(std::max(footprint, voxel / 32.0), voxel / 2.0);
    if (!std::isfinite(s.SampleDistance) || !(s.SampleDistance > 0))
    {
      s.SampleDistance = voxel / 2.0;
    }
    // Very anisotropic voxels: no finer than half the samples a ray may take along the
    // volume's longest diagonal (Prepare refuses more than MaxSamplesPerRay); but never coarser
    // than half the smallest voxel edge where samples classify (the voxel DDA takes none): an
    // object a voxel thin vanished there, silently.
    const double diagonal = avol::LongestDiagonal(frame), fewest = diagonal / double(avol::MaxSamplesPerRay / 2);
    if (fewest > voxel / 2.0 && s.Mode != avol::RenderMode::VoxelDDA)
    {
      std::ostringstream why;
      why << "the voxels are too anisotropic for automatic sample distances: half the smallest voxel edge ("
          << voxel / 2.0 << ") would take more than 2^23 samples along the volume's longest diagonal ("
          << diagonal << "); set a sample distance (AutoAdjustSampleDistancesOff)";
      return why.str();
    }
    s.SampleDistance = std::max(s.SampleDistance, fewest);
  }
  else
  {
    s.SampleDistance = m->GetSampleDistance();
  }
  return std::string();
}

/// Whether a render pass of class T is drawing the volume (vtkOpenGLRenderPass::PreRender lists
/// the passes in the prop's keys until their PostRender: how VTK's own mappers learn of them).
template <class T>
bool DrawnByPass(vtkVolume* vol)
{
  vtkInformation* info = vol ? vol->GetPropertyKeys() : nullptr;
  vtkInformationObjectBaseVectorKey* key = vtkOpenGLRenderPass::RenderPasses();
  if (!info || !info->Has(key))
  {
    return false;
  }
  for (int i = 0; i < key->Length(info); ++i)
  {
    if (T::SafeDownCast(key->Get(info, i)))
    {
      return true;
    }
  }
  return false;
}

/// Whether the window's depth at the renderer may hold anything but the cleared far plane
/// when the volume renders: a prop of this renderer rendered before it in this frame (VTK
/// counts every prop that rendered, in any pass: opaque and translucent geometry, 2D actors
/// whose opaque pass draws 3D parts such as a caption's leader, volumes before this one), a
/// window or renderer that does not erase, a renderer that keeps the depth of the layers
/// before it, or a render pass (which keeps its own order and counts).
bool DepthMayHoldGeometry(vtkRenderer* ren)
{
  vtkRenderWindow* win = ren->GetRenderWindow();
  return !win || !win->GetErase() || !ren->GetErase() || ren->GetPreserveDepthBuffer() ||
    ren->GetPass() || ren->GetNumberOfPropsRendered() > 0;
}

/// f(), with running out of memory (a huge image, a huge volume) turned into a message, after
/// `cleanUp()`.
template <class F, class C = void (*)()>
std::string OrOutOfMemory(F&& f, C cleanUp = [] {})
{
  try
  {
    return f();
  }
  catch (const std::bad_alloc&)
  {
    cleanUp();
    return "out of memory";
  }
}

/// The threads of a frame's preparations (vtkSMPTools, at most as many as its rays get),
/// reporting to `progress`.
avol::Parallelism FrameThreads(int numberOfThreads, std::function<bool(double)> progress)
{
  avol::Parallelism parallel;
  parallel.Progress = std::move(progress);
  parallel.Workers = numberOfThreads > 0 ? numberOfThreads : vtkSMPTools::GetEstimatedNumberOfThreads();
  parallel.Run = [workers = parallel.Workers](int count, const std::function<void(int)>& task) {
    // As many work items as threads, each taking tasks from a counter (as Cast does): at most
    // `workers` run at once. An exception (out of memory) ends the tasks not yet taken and
    // is rethrown here: not every SMP backend carries one out of its threads.
    std::atomic<int> next(0);
    std::exception_ptr failure;
    std::mutex failed;
    vtkSMPTools::For(0, std::max(1, std::min(count, workers)), 1, [&](vtkIdType begin, vtkIdType end) {
      for (vtkIdType w = begin; w < end; ++w)
      {
        for (int t; (t = next++) < count;)
        {
          try
          {
            task(t);
          }
          catch (...)
          {
            const std::lock_guard<std::mutex> lock(failed);
            failure = failure ? failure : std::current_exception();
            next = count;
          }
        }
      }
    });
    if (failure)
    {
      std::rethrow_exception(failure);
    }
  };
  if (parallel.Workers > 1 && std::strcmp(vtkSMPTools::GetBackend(), "STDThread") == 0)
  {
    // VTK's STDThread backend runs every work item on its pool while the calling thread only
    // waits: the jobs that report are started from a helper thread, and the calling thread,
    // which the observers expect their events on, reports (and is asked to stop) meanwhile.
    parallel.RunPolling = [run = parallel.Run](int count, const std::function<void(int)>& task,
                            const std::function<void()>& poll) {
      std::mutex m;
      std::condition_variable changed;
      bool finished = false;
      std::exception_ptr failure;
      std::thread helper;
      try
      {
        helper = std::thread([&] {
          try
          {
            run(count, task);
          }
          catch (...)
          {
            failure = std::current_exception();
          }
          const std::lock_guard<std::mutex> lock(m);
          finished = true;
          changed.notify_one();
        });
      }
      catch (const std::system_error&)
      {
        run(count, task); // no thread to be had: the tasks run here, reported when done
        poll();
        return;
      }
      // An exception from poll() (an observer's) ends the reports, not the wait: the tasks
      // (the rest of which the stopped reports skip) hold references to this frame.
      std::exception_ptr reporting;
      auto report = [&] {
        if (!reporting)
        {
          try
          {
            poll();
          }
          catch (...)
          {
            reporting = std::current_exception();
          }
        }
      };
      std::unique_lock<std::mutex> lock(m);
      while (!finished)
      {
        changed.wait_for(lock, std::chrono::milliseconds(20));
        lock.unlock();
        report();
        lock.lock();
      }
      lock.unlock();
      helper.join();
      report();
      if (failure || reporting)
      {
        std::rethrow_exception(failure ? failure : reporting);
      }
    };
  }
  return parallel;
}

/// The share of a rebuild's progress that the passes over arrays read afresh report (their
/// ranges and conversions, FrameBuilder), about their share of a 512^3 change of the data's
/// time; the caster's Prepare reports the rest.
constexpr double ArraysShare = 0.2;

/// The caster's Prepare, its rebuilds divided among the frame's threads; out of memory, its
/// caches are rebuilt on the next frame.
std::string PrepareOrOutOfMemory(avol::RayCaster& caster,
  const avol::Frame& frame,
  const avol::Parallelism& threads)
{
  caster.SetParallelism(threads.Part(ArraysShare, 1.0));
  return OrOutOfMemory([&] { return caster.Prepare(frame); }, [&] { caster.InvalidateData(); });
}

/// Whether `data` is one of the mapper's inputs, on any port.
bool IsInputOf(vtkAttributedVolumeMapper* m, vtkDataObject* data)
{
  for (int port = 0; port < m->GetNumberOfInputPorts(); ++port)
  {
    for (int c = 0; c < std::max(m->GetNumberOfInputConnections(port), 1); ++c)
    {
      if (m->GetInputDataObject(port, c) == data)
      {
        return true;
      }
    }
  }
  return false;
}

/// Runs the prepared caster over the image in tiles, threaded, with progress (from `base`,
/// after a rebuild's, to 1) and abort.
///
/// Each batch of tile rows runs as `workers` vtkSMPTools work items that take tiles from a
/// shared counter, so at most `workers` threads render (VTK 9.1's TBB backend does not keep a
/// LocalScope's thread limit from one frame to the next) and the load balances itself: a
/// thread that drew cheap tiles (background) takes more. Tiles write disjoint pixels, so the
/// image does not depend on which thread renders which tile.
bool Cast(vtkAttributedVolumeMapper* m, avol::RayCaster& caster, int numberOfThreads,
  const avol::Buffers& out, avol::Statistics& stats, int& threadsUsed, vtkRenderWindow* window, double base)
{
  const avol::Frame& f = caster.GetFrame();
  constexpr int TileSize = 32; // 32 x 32 pixels: 4 % faster than 16 on the head (A/B), 64 slower
  const int tx = (f.Width + TileSize - 1) / TileSize, ty = (f.Height + TileSize - 1) / TileSize;
  const int tiles = tx * ty;
  const int workers = std::max(1,
    std::min(numberOfThreads > 0 ? numberOfThreads : vtkSMPTools::GetEstimatedNumberOfThreads(), tiles));
  // Progress is reported, and abort checked, between batches of tile rows, on this thread:
  // up to 10 batches of at least 64 tiles (each batch ends when its slowest tile does; 10
  // batches of a 512^2 frame cost 2-3 % against 4, A/B). A batch that runs longer than a
  // tenth of a second (a huge image, a tiny sample distance) pauses once its threads' current
  // tiles are done, reports, and goes on: every frame can be aborted within about that time.
  const int batches = std::max(1, std::min({ ty, 10, tiles / 64 }));
  vtkSMPThreadLocal<avol::Statistics> local;
  bool aborted = false;
  using Clock = std::chrono::steady_clock;
  for (int b = 0; b < batches && !aborted; ++b)
  {
    const int first = (b * ty / batches) * tx, last = ((b + 1) * ty / batches) * tx;
    std::atomic<int> next(first);
    while (!aborted && next.load() < last)
    {
      const Clock::time_point pause = Clock::now() + std::chrono::milliseconds(100);
      vtkSMPTools::For(0, workers, 1, [&](vtkIdType begin, vtkIdType end) {
        avol::Statistics& st = local.Local();
        for (vtkIdType w = begin; w < end; ++w)
        {
          // A tile taken from the counter is always rendered (the time is read before), and
          // each worker renders one at least: every pause reports progress.
          int t;
          for (bool one = true; (one || Clock::now() < pause) && (t = next++) < last; one = false)
          {
            // Down the batch's columns: the two threads' current tiles are rarely side by
            // side, where they would write the same cache lines of the output rows (3-7 %).
            const int rows = (last - first) / tx, u = t - first;
            const int x = (u / rows) * TileSize, y = (first / tx + u % rows) * TileSize;
            caster.RenderTile(avol::Tile{ x, y, x + TileSize, y + TileSize }, out, st);
          }
        }
      });
      m->UpdateProgress(base + (1.0 - base) * double(std::min(next.load(), last)) / tiles);
      // An abort asked for at the last report (1.0: every ray is cast) comes too late: the
      // frame is complete and is kept.
      const bool done = b + 1 == batches && next.load() >= last;
      aborted = !done && (m->GetAbortExecute() || (window && window->CheckAbortStatus()));
    }
  }
  stats = avol::Statistics();
  threadsUsed = 0;
  for (const avol::Statistics& st : local)
  {
    stats.Add(st);
    threadsUsed += st.Rays > 0;
  }
  return !aborted;
}
} // namespace

int vtkAttributedVolumeMapper::RenderToImage(
  vtkRenderer* ren, vtkVolume* vol, int width, int height, vtkImageData* output)
{
  this->Impl->StartFrame(this);
  const Internals::EndFrame endFrame{ *this->Impl };
  if (!output)
  {
    vtkErrorMacro("RenderToImage needs an output image.");
    return 0;
  }
  if (IsInputOf(this, output))
  {
    vtkErrorMacro("RenderToImage's output image must not be one of the mapper's inputs.");
    return 0;
  }
  if (output == this->OracleImage)
  {
    // (Refused before the output is touched: it is the image the oracle reads.)
    vtkErrorMacro("RenderToImage's output image must not be its oracle image.");
    return 0;
  }
  // The arrays of a previous frame of the same size are written again (every pixel is), not
  // allocated anew: fresh memory costs page faults on every frame. Only arrays nobody else
  // holds (as vtkImageData::AllocateScalars): a caller that kept the last frame's arrays (a
  // ShallowCopy of the image, the array itself) keeps that frame.
  vtkPointData* previous = output->GetPointData();
  const vtkIdType pixels = vtkIdType(std::max(width, 0)) * std::max(height, 0);
  auto reuse = [previous, pixels](const char* name, int components, auto* typed) {
    using A = std::remove_pointer_t<decltype(typed)>;
    vtkSmartPointer<A> a = A::SafeDownCast(previous->GetArray(name));
    // Two references: the output's point data and `a`.
    if (!a || a->GetReferenceCount() > 2 || a->GetNumberOfComponents() != components ||
      a->GetNumberOfTuples() != pixels)
    {
      a = vtkSmartPointer<A>::New();
      a->SetName(name);
      a->SetNumberOfComponents(components);
      a->SetNumberOfTuples(pixels);
    }
    return a;
  };
  vtkSmartPointer<vtkUnsignedCharArray> color;
  vtkSmartPointer<vtkDoubleArray> position;
  vtkSmartPointer<vtkFloatArray> normal, depth;
  vtkSmartPointer<vtkIntArray> label;
  bool allocated = true;
  try
  {
    color = reuse("Color", 4, static_cast<vtkUnsignedCharArray*>(nullptr));
    position = reuse("Position", 3, static_cast<vtkDoubleArray*>(nullptr));
    normal = reuse("Normal", 3, static_cast<vtkFloatArray*>(nullptr));
    label = reuse("Label", 1, static_cast<vtkIntArray*>(nullptr));
    depth = reuse("Depth", 1, static_cast<vtkFloatArray*>(nullptr));
  }
  catch (const std::bad_alloc&)
  {
    allocated = false; // (VTK's arrays throw it in release builds; the error follows)
  }
  output->Initialize();
  if (width < 1 || height < 1)
  {
    vtkErrorMacro("RenderToImage: the image size must be positive, not " << width << " x " << height);
    return 0;
  }
  if (!allocated)
  {
    vtkErrorMacro("RenderToImage: out of memory for the arrays of a " << width << " x " << height << " image.");
    return 0;
  }
  avol::Frame frame;
  const avol::Parallelism threads = FrameThreads(
    this->NumberOfThreads, [this](double f) { return this->Impl->RebuildProgress(this, f); });
  const std::string err = OrOutOfMemory(
    [&]
    {
      return FrameBuilder(this, *this->Impl, threads.Part(0.0, ArraysShare))
        .Build(ren, vol, width, height, double(width) / height, frame);
    });
  std::string prep = err.empty() ? std::string() : err;
  if (prep.empty() && this->OracleImage)
  {
    vtkImageData* o = this->OracleImage;
    int dims[3];
    o->GetDimensions(dims);
    vtkDoubleArray* p = vtkDoubleArray::SafeDownCast(o->GetPointData()->GetArray("Position"));
    vtkFloatArray* d = vtkFloatArray::SafeDownCast(o->GetPointData()->GetArray("Depth"));
    if (dims[0] != width || dims[1] != height || !p || !d || p->GetNumberOfComponents() != 3 ||
      p->GetNumberOfTuples() != vtkIdType(width) * height || d->GetNumberOfTuples() != vtkIdType(width) * height)
    {
      prep = "the oracle image must be another image RenderToImage made at the same size";
    }
    else
    {
      frame.OraclePosition = p->GetPointer(0);
      frame.OracleDepth = d->GetPointer(0);
    }
  }
  if (prep.empty())
  {
    prep = PrepareOrOutOfMemory(this->Impl->Caster, frame, threads);
  }
  if (!prep.empty())
  {
    this->Impl->End(this);
    if (prep != avol::RayCaster::Aborted) // (asked for: not an error)
    {
      vtkErrorMacro("Cannot render: " << prep << ".");
    }
    else
    {
      output->Initialize();
    }
    return 0;
  }
  this->LastSampleDistance = frame.Settings.SampleDistance;

  output->SetDimensions(width, height, 1);

  avol::Buffers out;
  out.Color = color->GetPointer(0);
  out.Position = position->GetPointer(0);
  out.Normal = normal->GetPointer(0);
  out.Label = label->GetPointer(0);
  out.Depth = depth->GetPointer(0);
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  this->Impl->Begin(this);
  const bool complete = Cast(this, this->Impl->Caster, this->NumberOfThreads, out, this->Impl->Stats,
    this->LastNumberOfThreads, nullptr, this->Impl->Rebuilt ? 0.5 : 0.0);
  this->Impl->KernelName = this->Impl->Caster.GetKernelName();
  this->Impl->End(this);
  timer->StopTimer();
  this->LastRenderTime = timer->GetElapsedTime();
  if (!complete)
  {
    output->Initialize();
    return 0;
  }
  for (vtkDataArray* a : { static_cast<vtkDataArray*>(color), static_cast<vtkDataArray*>(position),
         static_cast<vtkDataArray*>(normal), static_cast<vtkDataArray*>(label), static_cast<vtkDataArray*>(depth) })
  {
    a->Modified();
  }
  vtkPointData* pd = output->GetPointData();
  pd->AddArray(color);
  pd->SetScalars(color);
  pd->AddArray(position);
  pd->AddArray(normal);
  pd->AddArray(label);
  pd->AddArray(depth);
  return 1;
}

void vtkAttributedVolumeMapper::Render(vtkRenderer* ren, vtkVolume* vol)
{
  const std::chrono::steady_clock::time_point entered = std::chrono::steady_clock::now();
  if (!ren || !vol)
  {
    this->Impl->StartFrame(this);
    this->Impl->DrawnFor = nullptr;
    vtkErrorMacro("Cannot render: a renderer and a volume are required.");
    return;
  }
  int vw, vh, vx, vy;
  ren->GetTiledSizeAndOrigin(&vw, &vh, &vx, &vy);
  if (vw < 1 || vh < 1)
  {
    return;
  }
  Internals& impl = *this->Impl;
  if (DrawnByPass<vtkDualDepthPeelingPass>(vol))
  {
    impl.Defer(this, ren, vol);
    return;
  }
  double isd = this->ImageSampleDistance;
  vtkRenderWindow* window = ren->GetRenderWindow();
  const double rate = window ? window->GetDesiredUpdateRate() : 0;
  Internals::WindowTiming* timing = window ? &impl.TimeWindow(window) : nullptr;
  impl.LastWindow = window;
  if (timing && timing->InFrame)
  {
    timing->Rendered = true;
  }
  const double viewportPixels = double(vw) * vh;
  if (this->AutoAdjustImageSampleDistance && rate > 1 && impl.SecondsPerRay > 0)
  {
    // Interaction: as many rays as fit into 90% of 1 / rate after the last window frame's
    // work beyond ours (the rest: the estimates' lag of one frame, the machine's noise); at
    // least 15% of it, when the window alone takes about its whole frame. Renders of this
    // mapper in several renderers or volumes of the window share it by their pixels.
    double budget = std::max(0.9 / rate - (timing ? timing->Overhead : 0.0), 0.15 / rate);
    if (timing && timing->LastPixels > viewportPixels)
    {
      budget *= viewportPixels / timing->LastPixels;
    }
    const double rays = budget / impl.SecondsPerRay;
    const double needed = std::sqrt(viewportPixels / std::max(rays, 1.0));
    isd = std::min(std::max(isd, needed), std::max(isd, this->MaximumImageSampleDistance));
  }
  const int width = std::max(1, int(std::lround(vw / isd)));
  const int height = std::max(1, int(std::lround(vh / isd)));
  this->LastImageSampleDistance = isd;

  impl.StartFrame(this);
  const Internals::EndFrame endFrame{ impl };
  avol::Frame frame;
  this->LastDepthRead = false;
  const avol::Parallelism threads = FrameThreads(
    this->NumberOfThreads, [this](double f) { return this->Impl->RebuildProgress(this, f); });
  std::string err = OrOutOfMemory(
    [&]
    {
      return FrameBuilder(this, impl, threads.Part(0.0, ArraysShare))
        .Build(ren, vol, width, height, double(vw) / vh, frame);
    });
  if (err.empty())
  {
    // Rays end at the opaque geometry already drawn: the window's depth at each ray's pixel.
    // Without anything drawn before the volume the depth is the cleared far plane, which
    // limits no ray: not read (2.5 ms of a 512^2 window frame on Mesa llvmpipe).
    int dw = 0, dh = 0;
    if (!DepthMayHoldGeometry(ren))
    {
      // Nothing to keep from a frame that read it: the buffers go (GetFrameMemorySize).
      std::vector<float>().swap(impl.WindowDepth);
      std::vector<float>().swap(impl.DepthLimit);
    }
    else if (impl.Display->ReadDepth(ren, impl.WindowDepth, dw, dh) && dw == vw && dh == vh)
    {
      impl.DepthLimit.resize(std::size_t(width) * height);
      for (int j = 0; j < height; ++j)
      {
        const int sj = std::min(int((j + 0.5) * vh / height), vh - 1);
        for (int i = 0; i < width; ++i)
        {
          const int si = std::min(int((i + 0.5) * vw / width), vw - 1);
          impl.DepthLimit[std::size_t(j) * width + i] = impl.WindowDepth[std::size_t(sj) * vw + si];
        }
      }
      frame.DepthLimit = impl.DepthLimit.data();
      this->LastDepthRead = true;
    }
    err = PrepareOrOutOfMemory(impl.Caster, frame, threads);
  }
  if (!err.empty())
  {
    impl.DrawnFor = nullptr; // nothing of this volume is on screen to pick
    impl.End(this);
    if (err != avol::RayCaster::Aborted) // (asked for: not an error)
    {
      vtkErrorMacro("Cannot render: " << err << ".");
    }
    return;
  }
  this->LastSampleDistance = frame.Settings.SampleDistance;
  const std::size_t pixels = std::size_t(width) * height;
  // Resized, not cleared: the cast writes every pixel of a complete frame, and an aborted
  // frame is neither drawn nor picked (DrawnFor stays null).
  impl.DrawnFor = nullptr;
  err = OrOutOfMemory([&] {
    impl.Color.resize(pixels * 4);
    impl.Depth.resize(pixels);
    impl.Position.resize(pixels * 3);
    impl.Normal.resize(pixels * 3);
    impl.Label.resize(pixels);
    return std::string();
  });
  if (!err.empty())
  {
    impl.End(this);
    vtkErrorMacro("Cannot render: " << err << " for a " << width << " x " << height << " image.");
    return;
  }
  avol::Buffers out;
  out.Color = impl.Color.data();
  out.Depth = impl.Depth.data();
  out.Position = impl.Position.data();
  out.Normal = impl.Normal.data();
  out.Label = impl.Label.data();
  vtkNew<vtkTimerLog> timer;
  timer->StartTimer();
  impl.Begin(this);
  const bool complete = Cast(this, impl.Caster, this->NumberOfThreads, out, impl.Stats, this->LastNumberOfThreads,
    ren->GetRenderWindow(), impl.Rebuilt ? 0.5 : 0.0);
  impl.KernelName = impl.Caster.GetKernelName();
  impl.End(this);
  timer->StopTimer();
  this->LastRenderTime = timer->GetElapsedTime();
  if (complete)
  {
    // The mapper's own time in this frame, from the start of Render (a rebuild after a change
    // of the data or the table included: it is not the window's, and does not recur), and
    // per ray (smoothed), for the interactive image sample distance.
    const double own = std::chrono::duration<double>(std::chrono::steady_clock::now() - entered).count();
    if (timing && timing->InFrame)
    {
      timing->OwnSeconds += own;
      timing->Pixels += viewportPixels;
    }
    const double perRay = own / double(pixels);
    impl.SecondsPerRay = impl.SecondsPerRay > 0 ? 0.5 * (impl.SecondsPerRay + perRay) : perRay;
    impl.Display->Draw(ren, impl.Color.data(), impl.Depth.data(), width, height, DrawnByPass<vtkSSAOPass>(vol));
    impl.DrawnFor = ren;
    impl.WatchFrames(ren);
    const int viewport[4] = { vx, vy, vw, vh };
    std::copy(viewport, viewport + 4, impl.DrawnViewport);
    impl.DrawnSize[0] = width;
    impl.DrawnSize[1] = height;
  }
}

double vtkAttributedVolumeMapper::GetLastWindowOverhead() const
{
  for (const std::unique_ptr<Internals::WindowTiming>& t : this->Impl->Windows)
  {
    if (t->Window && t->Window == this->Impl->LastWindow)
    {
      return t->Overhead;
    }
  }
  return 0;
}

int vtkAttributedVolumeMapper::Pick(vtkRenderer* ren, double displayX, double displayY)
{
  const Internals& impl = *this->Impl;
  this->PickedLabel = 0;
  this->PickedHit = false;
  std::fill(this->PickedPosition, this->PickedPosition + 3, 0.0);
  std::fill(this->PickedNormal, this->PickedNormal + 3, 0.0);
  if (!impl.DrawnInLastFrameOf(ren) || !this->GetInputDataObject(0, 0))
  {
    return -1; // (without an input the volume is not rendered, nor its frame current)
  }
  const int* v = impl.DrawnViewport;
  // The pixel of the drawn image, the product first: whole-number coordinates give exact
  // quotients ((x / width) * width fell a rounding short of x, into the pixel to the left or
  // below).
  const double x = (displayX - v[0]) * impl.DrawnSize[0] / v[2], y = (displayY - v[1]) * impl.DrawnSize[1] / v[3];
  if (!(x >= 0 && x < impl.DrawnSize[0] && y >= 0 && y < impl.DrawnSize[1]))
  {
    return 0;
  }
  const int i = int(x), j = int(y);
  const std::size_t p = std::size_t(j) * impl.DrawnSize[0] + i;
  this->PickedLabel = impl.Label[p];
  this->PickedHit = impl.Depth[p] < 1.f;
  if (this->PickedHit)
  {
    for (int k = 0; k < 3; ++k)
    {
      this->PickedPosition[k] = impl.Position[3 * p + k];
      this->PickedNormal[k] = impl.Normal[3 * p + k];
    }
  }
  return this->PickedLabel;
}

const char* vtkAttributedVolumeMapper::GetPickedName() const
{
  if (!this->PickedHit || !this->ObjectTable || !this->ObjectTable->HasLabel(this->PickedLabel))
  {
    return "";
  }
  const char* name = this->ObjectTable->GetName(this->PickedLabel);
  return name ? name : "";
}
void vtkAttributedVolumeMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  this->Impl->Display->ReleaseGraphicsResources(win);
}

vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfRays() const
{
  return this->Impl->Stats.Rays;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfSamples() const
{
  return this->Impl->Stats.Samples;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfInterpolations() const
{
  return this->Impl->Stats.Interpolations;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfReclassifications() const
{
  return this->Impl->Stats.Reclassifications;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfAmbiguousSamples() const
{
  return this->Impl->Stats.AmbiguousSamples;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfAttributeInterpolations() const
{
  return this->Impl->Stats.AttributeInterpolations;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfRefinementSteps() const
{
  return this->Impl->Stats.RefinementSteps;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfHits() const
{
  return this->Impl->Stats.Hits;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfSkippedCells() const
{
  return this->Impl->Stats.SkippedCells;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetExtraMemorySize() const
{
  const Internals& impl = *this->Impl;
  vtkTypeUInt64 bytes = impl.Caster.GetCacheMemorySize();
  for (const ArrayView& v : impl.Gray)
  {
    bytes += v.Converted ? vtkTypeUInt64(v.Converted->GetActualMemorySize()) * 1024 : 0;
  }
  bytes += impl.Labels.Converted ? vtkTypeUInt64(impl.Labels.Converted->GetActualMemorySize()) * 1024 : 0;
  bytes += impl.Labels.Ranks.size() * sizeof(std::int64_t);
  return bytes + this->GetFrameMemorySize();
}

vtkTypeUInt64 vtkAttributedVolumeMapper::GetFrameMemorySize() const
{
  const Internals& impl = *this->Impl;
  const std::size_t floats =
    impl.Depth.size() + impl.DepthLimit.size() + impl.WindowDepth.size() + impl.Normal.size();
  return impl.Color.size() + floats * sizeof(float) + impl.Position.size() * sizeof(double) +
    impl.Label.size() * sizeof(std::int32_t);
}

vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfEmptySamples() const
{
  return this->Impl->Stats.EmptySamples;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfUnbracketedRoots() const
{
  return this->Impl->Stats.UnbracketedRoots;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfZeroGradients() const
{
  return this->Impl->Stats.ZeroGradients;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfShadowRays() const
{
  return this->Impl->Stats.ShadowRays;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfShadowSamples() const
{
  return this->Impl->Stats.ShadowSamples;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfColorFetches() const
{
  return this->Impl->Stats.ColorFetches;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfClippedRays() const
{
  return this->Impl->Stats.ClippedRays;
}
vtkTypeUInt64 vtkAttributedVolumeMapper::GetLastNumberOfCulledRays() const
{
  return this->Impl->Stats.CulledRays;
}

double vtkAttributedVolumeMapper::GetLastStageFraction(int stage) const
{
  const avol::Statistics& st = this->Impl->Stats;
  if (stage < 0 || stage >= NUMBER_OF_STAGES || st.ProfiledRays == 0)
  {
    return -1;
  }
  double total = 0;
  for (int k = 0; k < NUMBER_OF_STAGES; ++k)
  {
    total += double(st.StageCycles[k]);
  }
  return total > 0 ? double(st.StageCycles[stage]) / total : -1;
}

double vtkAttributedVolumeMapper::GetLastStageTime(int stage) const
{
  const double f = this->GetLastStageFraction(stage);
  return f < 0 ? -1 : f * this->LastRenderTime;
}

const char* vtkAttributedVolumeMapper::GetStageName(int stage)
{
  static const char* names[NUMBER_OF_STAGES] = { "ray traversal", "attribute determination",
    "interpolation", "gradient", "surface location", "shading", "shadows" };
  return stage >= 0 && stage < NUMBER_OF_STAGES ? names[stage] : "";
}
const char* vtkAttributedVolumeMapper::GetLastKernelName() const
{
  return this->Impl->KernelName.c_str();
}
int vtkAttributedVolumeMapper::GetNumberOfDataBuilds() const
{
  return this->Impl->Caster.GetDataBuilds();
}
int vtkAttributedVolumeMapper::GetNumberOfTableBuilds() const
{
  return this->Impl->Caster.GetTableBuilds();
}

// The clamped settings, as vtkSetClampMacro but refusing NaN (which the macro's clamp passes).
void vtkAttributedVolumeMapper::SetClamped(double& member, double value, double lo, double hi, const char* name)
{
  if (std::isnan(value))
  {
    vtkErrorMacro("Set" << name << ": not a number; it stays " << member << ".");
    return;
  }
  value = std::min(std::max(value, lo), hi);
  if (value != member)
  {
    member = value;
    this->Modified();
  }
}

void vtkAttributedVolumeMapper::SetPositive(double& member, double value, const char* name)
{
  if (!(value > 0) || !std::isfinite(value))
  {
    vtkErrorMacro("Set" << name << ": " << value << " is not a positive finite number; it stays " << member << ".");
    return;
  }
  if (value != member)
  {
    member = value;
    this->Modified();
  }
}

void vtkAttributedVolumeMapper::SetSurfaceTolerance(double t)
{
  this->SetPositive(this->SurfaceTolerance, t, "SurfaceTolerance");
}

void vtkAttributedVolumeMapper::SetSampleDistance(double d)
{
  this->SetPositive(this->SampleDistance, d, "SampleDistance");
}

void vtkAttributedVolumeMapper::SetImageSampleDistance(double d)
{
  this->SetClamped(this->ImageSampleDistance, d, 1.0, 16.0, "ImageSampleDistance");
}

void vtkAttributedVolumeMapper::SetMaximumImageSampleDistance(double d)
{
  this->SetClamped(this->MaximumImageSampleDistance, d, 1.0, 16.0, "MaximumImageSampleDistance");
}

void vtkAttributedVolumeMapper::SetColorDepth(double d)
{
  this->SetClamped(this->ColorDepth, d, 0.0, 16.0, "ColorDepth");
}

void vtkAttributedVolumeMapper::SetAttributeThreshold(double t)
{
  this->SetClamped(this->AttributeThreshold, t, 0.05, 0.55, "AttributeThreshold");
}

void vtkAttributedVolumeMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  static const char* modes[] = { "Reclassify", "VoxelDDA", "PointNearest" };
  static const char* interp[] = { "Trilinear", "CubicBSpline" };
  static const char* loc[] = { "None", "Linear", "Bisection", "Illinois" };
  os << indent << "ObjectTable: " << this->ObjectTable << "\n";
  os << indent << "OracleImage: " << this->OracleImage << "\n";
  os << indent << "GrayArrayName: " << (this->GrayArrayName ? this->GrayArrayName : "(active scalars)") << "\n";
  for (int v = 1; v < avol::Frame::MaxVolumes; ++v)
  {
    if (!this->ClassificationArrayNames[v].empty() || this->GetNumberOfInputConnections(1 + v) > 0)
    {
      os << indent << "ClassificationVolume " << v << ": array \"" << this->ClassificationArrayNames[v] << "\""
         << (this->GetNumberOfInputConnections(1 + v) > 0 ? " of a connected image" : " of the input") << "\n";
    }
  }
  os << indent << "LabelArrayName: " << (this->LabelArrayName ? this->LabelArrayName : "(none)") << "\n";
  os << indent << "RenderMode: " << modes[this->RenderMode] << "\n";
  os << indent << "Interpolation: " << interp[this->Interpolation] << "\n";
  os << indent << "SurfaceLocator: " << loc[this->SurfaceLocator] << "\n";
  os << indent << "SurfaceTolerance: " << this->SurfaceTolerance << "\n";
  os << indent << "MaximumRefinementSteps: " << this->MaximumRefinementSteps << "\n";
  static const char* gradients[] = { "Analytic", "CentralDifferences", "BSpline" };
  os << indent << "GradientMethod: " << gradients[this->GradientMethod] << "\n";
  os << indent << "AttributeInterpolation: "
     << (this->AttributeInterpolation == ATTRIBUTE_CUBIC_BSPLINE ? "CubicBSpline (4x4x4)" : "Trilinear (2x2x2)") << "\n";
  os << indent << "AttributeThreshold: " << this->AttributeThreshold << "\n";
  os << indent << "SampleDistance: " << this->SampleDistance << "\n";
  os << indent << "AutoAdjustSampleDistances: " << this->AutoAdjustSampleDistances << "\n";
  os << indent << "LastSampleDistance: " << this->LastSampleDistance << "\n";
  os << indent << "ImageSampleDistance: " << this->ImageSampleDistance << "\n";
  os << indent << "AutoAdjustImageSampleDistance: " << this->AutoAdjustImageSampleDistance << "\n";
  os << indent << "MaximumImageSampleDistance: " << this->MaximumImageSampleDistance << "\n";
  os << indent << "LastImageSampleDistance: " << this->LastImageSampleDistance << "\n";
  os << indent << "LastWindowOverhead: " << this->GetLastWindowOverhead() << " s\n";
  os << indent << "PickedLabel: " << this->PickedLabel << (this->PickedHit ? "" : " (no hit)") << "\n";
  os << indent << "PickedHit: " << this->PickedHit << "\n";
  os << indent << "PickedPosition: (" << this->PickedPosition[0] << ", " << this->PickedPosition[1] << ", "
     << this->PickedPosition[2] << ")\n";
  os << indent << "PickedNormal: (" << this->PickedNormal[0] << ", " << this->PickedNormal[1] << ", "
     << this->PickedNormal[2] << ")\n";
  os << indent << "EmptySpaceSkipping: " << this->EmptySpaceSkipping << "\n";
  os << indent << "UseReferenceKernel: " << this->UseReferenceKernel << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "LastNumberOfThreads: " << this->LastNumberOfThreads << "\n";
  os << indent << "Shadows: " << this->Shadows << "\n";
  os << indent << "ColorArrayName: " << (this->ColorArrayName ? this->ColorArrayName : "(none)") << "\n";
  os << indent << "ColorDepth: " << this->ColorDepth << "\n";
  os << indent << "StageTiming: " << this->StageTiming << "\n";
  os << indent << "LastKernel: " << this->GetLastKernelName() << "\n";
  os << indent << "LastRenderTime: " << this->LastRenderTime << "\n";
  os << indent << "LastDepthRead: " << this->LastDepthRead << "\n";
}
