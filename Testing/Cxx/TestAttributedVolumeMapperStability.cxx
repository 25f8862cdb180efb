// Stability of vtkAttributedVolumeMapper on the headless path (RenderToImage), through the VTK
// layer: every gray scalar type at its full range, values far from 0 with a small contrast in
// types with more digits than a float, NaN and +-Inf gray values, label types at
// their maximum, labels missing from the table, 65 535 labels in a ushort map, geometry
// extremes (origin 1e7, spacing 1e-4 and 1e4, CT-like 0.3 x 0.3 x 5, negative spacing, single
// slice, 2 x 2 x 2), arrays in another memory layout, bad input (clear error, no image, input
// untouched), bit-identical images for 1, 2 and 8 threads, and progress and abort (of the rays,
// and of the rebuild after a change of the data: the arrays, their conversion, the scan).
//
// Every image must pass CheckImage: no NaN/Inf in Color, Position, Normal, Depth; Depth in
// [0, 1]; a hit has a label of the table and a unit normal; a miss has zero
// position and normal. Where the scene is a sphere, every hit lies within a stated distance of it.
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkAOSDataArrayTemplate.h"
#include "vtkCallbackCommand.h"
#include "vtkMatrix4x4.h"
#include "vtkCamera.h"
#include "vtkCharArray.h"
#include "vtkLight.h"
#include "vtkPlane.h"
#include "vtkPlaneCollection.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkLongLongArray.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkSOADataArrayTemplate.h"
#include "vtkShortArray.h"
#include "vtkSignedCharArray.h"
#include "vtkSmartPointer.h"
#include "vtkTransform.h"
#include "vtkTypeInt64Array.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedIntArray.h"
#include "vtkUnsignedShortArray.h"
#include "vtkVolume.h"

#include "avolVTKTestUtilities.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <initializer_list>
#include <limits>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace
{
int Failures = 0;

#define EXPECT(cond, ...)                                                                          \
  do                                                                                               \
  {                                                                                                \
    if (!(cond))                                                                                   \
    {                                                                                              \
      ++Failures;                                                                                  \
      std::printf("FAILED %s:%d: %s: ", __FILE__, __LINE__, #cond);                                \
      std::printf(__VA_ARGS__);                                                                    \
      std::printf("\n");                                                                           \
    }                                                                                              \
  } while (0)

/// A sphere of radius R voxels around the grid's centre: gray value lo + (hi - lo) * s with s
/// the voxel's coverage-like ramp (1 inside, 0 outside, linear over one voxel), label 1 within
/// R + 2 voxels, 0 elsewhere. Values are written through SetComponent (any type).
struct Volume
{
  vtkSmartPointer<vtkImageData> Image = vtkSmartPointer<vtkImageData>::New();
  int Dims[3];
  double R;
  std::vector<char> NonFinite; // per voxel, filled by MarkNonFinite()
  int Reach = 1; // how many cells beyond a sample's own a non-finite voxel hides it (B-spline: 2)

  Volume(int nx, int ny, int nz, double radius, vtkDataArray* gray, vtkDataArray* labels, double lo,
    double hi, double labelInside = 1)
    : Dims{ nx, ny, nz }
    , R(radius)
  {
    this->Image->SetDimensions(nx, ny, nz);
    const vtkIdType n = vtkIdType(nx) * ny * nz;
    gray->SetName("Gray");
    gray->SetNumberOfComponents(1);
    gray->SetNumberOfTuples(n);
    labels->SetName("Labels");
    labels->SetNumberOfComponents(1);
    labels->SetNumberOfTuples(n);
    vtkIdType p = 0;
    for (int k = 0; k < nz; ++k)
      for (int j = 0; j < ny; ++j)
        for (int i = 0; i < nx; ++i, ++p)
        {
          const double r = std::sqrt(this->Dist2(i, j, k));
          const double s = std::min(1.0, std::max(0.0, radius - r + 0.5));
          gray->SetComponent(p, 0, lo * (1 - s) + hi * s); // hi - lo may overflow
          labels->SetComponent(p, 0, r <= radius + 2 ? labelInside : 0);
        }
    this->Image->GetPointData()->SetScalars(gray);
    this->Image->GetPointData()->AddArray(labels);
  }
  double Dist2(double i, double j, double k) const
  {
    const double c[3] = { 0.5 * (this->Dims[0] - 1), 0.5 * (this->Dims[1] - 1), 0.5 * (this->Dims[2] - 1) };
    return (i - c[0]) * (i - c[0]) + (j - c[1]) * (j - c[1]) + (k - c[2]) * (k - c[2]);
  }
  void MarkNonFinite()
  {
    vtkDataArray* g = this->Image->GetPointData()->GetScalars();
    this->NonFinite.resize(std::size_t(g->GetNumberOfTuples()));
    for (vtkIdType p = 0; p < g->GetNumberOfTuples(); ++p)
      this->NonFinite[std::size_t(p)] = !std::isfinite(g->GetComponent(p, 0));
  }
  /// Whether a non-finite voxel is within Reach cells of the cell holding index point x (a ray
  /// that enters the object through non-finite cells finds its surface at the first finite
  /// sample, within one sample distance past them; a B-spline's 4x4x4 support widens them).
  bool InNonFiniteCell(const double x[3]) const
  {
    if (this->NonFinite.empty())
      return false;
    int b[3];
    for (int a = 0; a < 3; ++a)
      b[a] = std::max(0, std::min(int(std::floor(x[a])), this->Dims[a] - 2));
    const int r = this->Reach;
    for (int k = std::max(b[2] - r, 0); k <= std::min(b[2] + 1 + r, this->Dims[2] - 1); ++k)
      for (int j = std::max(b[1] - r, 0); j <= std::min(b[1] + 1 + r, this->Dims[1] - 1); ++j)
        for (int i = std::max(b[0] - r, 0); i <= std::min(b[0] + 1 + r, this->Dims[0] - 1); ++i)
          if (this->NonFinite[std::size_t(i + this->Dims[0] * (j + std::size_t(this->Dims[1]) * k))])
            return true;
    return false;
  }
  /// Index-space distance of a world point from the sphere's surface; 0 for a point next to
  /// a non-finite voxel (no bound holds there but finiteness).
  double SurfaceDistance(const double w[3]) const
  {
    double x[3];
    this->Image->TransformPhysicalPointToContinuousIndex(w, x);
    if (this->InNonFiniteCell(x))
      return 0;
    return std::sqrt(this->Dist2(x[0], x[1], x[2])) - this->R;
  }
};

struct Renderer
{
  vtkNew<vtkAttributedObjectTable> Table;
  vtkNew<vtkAttributedVolumeMapper> Mapper;
  vtkNew<vtkVolume> Prop;
  vtkNew<vtkRenderer> Ren;
  vtkNew<avol::vtktest::ErrorObserver> Errors;

  Renderer()
  {
    this->Mapper->SetObjectTable(this->Table);
    this->Mapper->SetLabelArrayName("Labels");
    this->Mapper->AddObserver(vtkCommand::ErrorEvent, this->Errors);
    this->Prop->SetMapper(this->Mapper);
    this->Ren->AddVolume(this->Prop);
  }
  /// Object 1, "sphere", of range [lo, hi] in `image`, seen by Look.
  void Show(vtkImageData* image, double lo, double hi, bool parallel = true)
  {
    this->Table->SetObject(1, "sphere", lo, hi, 1, 0.8, 0.6);
    this->Mapper->SetInputDataObject(image);
    this->Look(image, parallel);
  }
  /// An oblique camera on the image's centre that sees all of it.
  void Look(vtkImageData* image, bool parallel = true)
  {
    double b[6];
    image->GetBounds(b);
    const double c[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
    const double d = std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) +
                       (b[5] - b[4]) * (b[5] - b[4])) + 1e-300;
    vtkCamera* cam = this->Ren->GetActiveCamera();
    cam->SetParallelProjection(parallel);
    cam->SetFocalPoint(c);
    cam->SetPosition(c[0] - 1.7 * d, c[1] - 0.9 * d, c[2] + 1.1 * d);
    cam->SetViewUp(0, 0, 1);
    cam->SetParallelScale(0.55 * d);
    cam->SetViewAngle(30);
    this->Ren->ResetCameraClippingRange(b);
  }
};

struct Result
{
  bool Rendered = false;
  int Hits = 0;
  double MaxSurfaceDistance = 0; // index space, over the hits
  double Worst[3] = { 0, 0, 0 };  // the world position of that hit
  vtkSmartPointer<vtkImageData> Image;
};

/// Renders, and checks what must hold for any input.
Result RenderAndCheck(Renderer& r, const std::string& what, int size = 48,
  const Volume* sphere = nullptr, vtkImageData* input = nullptr)
{
  Result res;
  res.Image = vtkSmartPointer<vtkImageData>::New();
  res.Rendered = r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, res.Image);
  if (!res.Rendered)
  {
    return res;
  }
  vtkPointData* pd = res.Image->GetPointData();
  auto* color = vtkUnsignedCharArray::SafeDownCast(pd->GetArray("Color"));
  auto* pos = vtkDoubleArray::SafeDownCast(pd->GetArray("Position"));
  auto* nrm = vtkFloatArray::SafeDownCast(pd->GetArray("Normal"));
  auto* lab = vtkIntArray::SafeDownCast(pd->GetArray("Label"));
  auto* dep = vtkFloatArray::SafeDownCast(pd->GetArray("Depth"));
  EXPECT(color && pos && nrm && lab && dep, "%s: the output arrays", what.c_str());
  if (!(color && pos && nrm && lab && dep))
  {
    return res;
  }
  (void)input;
  int bad = 0;
  for (vtkIdType p = 0; p < vtkIdType(size) * size; ++p)
  {
    const double* x = pos->GetPointer(3 * p);
    const float* n = nrm->GetPointer(3 * p);
    const float z = dep->GetValue(p);
    const int l = lab->GetValue(p);
    bool ok = std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]) && std::isfinite(n[0]) &&
      std::isfinite(n[1]) && std::isfinite(n[2]) && z >= 0 && z <= 1;
    if (l != 0 || z < 1)
    {
      ++res.Hits;
      const double len = std::sqrt(double(n[0]) * n[0] + double(n[1]) * n[1] + double(n[2]) * n[2]);
      ok = ok && std::fabs(len - 1) <= 1e-5 && r.Table->HasLabel(l) && z < 1;
      if (ok && sphere)
      {
        const double e = std::fabs(sphere->SurfaceDistance(x));
        if (e > res.MaxSurfaceDistance)
        {
          res.MaxSurfaceDistance = e;
          std::copy(x, x + 3, res.Worst);
        }
      }
    }
    else
    {
      ok = ok && x[0] == 0 && x[1] == 0 && x[2] == 0 && n[0] == 0 && n[1] == 0 && n[2] == 0;
    }
    if (!ok && bad++ < 3)
    {
      std::printf("FAILED %s: pixel %lld: label %d depth %g position %g %g %g normal %g %g %g\n",
        what.c_str(), static_cast<long long>(p), l, z, x[0], x[1], x[2], n[0], n[1], n[2]);
    }
  }
  Failures += bad > 0;
  return res;
}

/// A checksum of an array's values, to prove that rendering does not modify the input.
double Checksum(vtkDataArray* a)
{
  double s = 0;
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i)
  {
    const double v = a->GetComponent(i / a->GetNumberOfComponents(), int(i % a->GetNumberOfComponents()));
    s = s * 1.000001 + (std::isnan(v) ? 7.0 : (std::isinf(v) ? (v > 0 ? 11.0 : 13.0) : v * 1e-300));
  }
  return s;
}

/// The bytes of every array RenderToImage writes, for bit-identity.
std::string ImageBytes(vtkImageData* image)
{
  std::string bytes;
  for (const char* a : { "Color", "Position", "Normal", "Label", "Depth" })
  {
    vtkDataArray* arr = image->GetPointData()->GetArray(a);
    if (!arr)
    {
      bytes.append("(no ").append(a).append(")");
      continue;
    }
    bytes.append(static_cast<const char*>(arr->GetVoidPointer(0)),
      std::size_t(arr->GetNumberOfValues()) * arr->GetDataTypeSize());
  }
  return bytes;
}

/// A frame with a ProgressEvent observer that throws once, at the first report in (Lo, Hi):
/// whether the exception came out of RenderToImage (and the observer fired).
bool ThrowsOutOfFrame(Renderer& r, int size, double lo, double hi)
{
  struct Thrower
  {
    double Lo, Hi;
    bool Armed;
    static void Call(vtkObject*, unsigned long, void* data, void* call)
    {
      const double f = *static_cast<double*>(call);
      Thrower& t = *static_cast<Thrower*>(data);
      if (t.Armed && f > t.Lo && f < t.Hi)
      {
        t.Armed = false;
        throw std::runtime_error("observer");
      }
    }
  } t{ lo, hi, true };
  vtkNew<vtkCallbackCommand> thrower;
  thrower->SetCallback(&Thrower::Call);
  thrower->SetClientData(&t);
  const unsigned long tag = r.Mapper->AddObserver(vtkCommand::ProgressEvent, thrower);
  bool thrown = false;
  try
  {
    vtkNew<vtkImageData> image;
    r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, image);
  }
  catch (const std::runtime_error&)
  {
    thrown = true;
  }
  r.Mapper->RemoveObserver(tag);
  return thrown && !t.Armed;
}

void CheckSphere(Renderer& r, const Volume& v, const std::string& what, double bound, int minHits = 150)
{
  const vtkMTimeType mtime = v.Image->GetMTime();
  const double sum = Checksum(v.Image->GetPointData()->GetScalars());
  const Result res = RenderAndCheck(r, what, 48, &v);
  EXPECT(res.Rendered, "%s: renders (error: %s)", what.c_str(), r.Errors->Message.c_str());
  EXPECT(res.Hits >= minHits, "%s: %d hits", what.c_str(), res.Hits);
  EXPECT(res.MaxSurfaceDistance <= bound, "%s: a hit %g voxel from the sphere (bound %g) at %g %g %g",
    what.c_str(), res.MaxSurfaceDistance, bound, res.Worst[0], res.Worst[1], res.Worst[2]);
  EXPECT(v.Image->GetMTime() == mtime && Checksum(v.Image->GetPointData()->GetScalars()) == sum,
    "%s: the input is unchanged", what.c_str());
  std::printf("%-48s %5d hits, max distance from the sphere %.4f voxel\n", what.c_str(), res.Hits,
    res.MaxSurfaceDistance);
}

// ---------------------------------------------------------------------------------------------
// Every gray type at its full range; the threshold at the middle of the range.
template <class A>
void FullRange(const char* name)
{
  using T = typename A::ValueType;
  const double lo = double(std::numeric_limits<T>::lowest()), hi = double(std::numeric_limits<T>::max());
  vtkNew<A> gray;
  vtkNew<vtkUnsignedCharArray> labels;
  Volume v(24, 24, 24, 7.3, gray, labels, lo, hi);
  Renderer r;
  const double mid = 0.5 * lo + 0.5 * hi;
  r.Show(v.Image, mid, hi);
  // Integer types: rounding of the ramp's values; the surface is at the 0.5 level.
  CheckSphere(r, v, std::string("full-range ") + name, 0.3);
}

// Labels at the maximum of their type.
template <class A>
void LabelAtMaximum(const char* name)
{
  using T = typename A::ValueType;
  const double top = double(std::numeric_limits<T>::max());
  vtkNew<vtkUnsignedCharArray> gray;
  vtkNew<A> labels;
  Volume v(24, 24, 24, 7.3, gray, labels, 0, 200, top);
  Renderer r;
  r.Table->SetObject(vtkIdType(top), "top label", 100, 255, 1, 0.8, 0.6);
  r.Mapper->SetInputDataObject(v.Image);
  r.Look(v.Image);
  const std::string what = std::string("label ") + std::to_string(static_cast<long long>(top)) + " (" + name + ")";
  if (top > VTK_INT_MAX)
  {
    // Documented: label values must fit a 32-bit signed integer; beyond, a clear error.
    vtkNew<vtkImageData> out;
    EXPECT(!r.Mapper->RenderToImage(r.Ren, r.Prop, 16, 16, out) && r.Errors->Errors == 1 &&
        r.Errors->Message.find("32-bit") != std::string::npos,
      "%s: refused with a clear error (got \"%s\")", what.c_str(), r.Errors->Message.c_str());
    std::printf("%-48s error: %s", what.c_str(), r.Errors->Message.c_str());
    return;
  }
  CheckSphere(r, v, what, 0.3);
}

// Gray values and labels in another memory layout (vtkSOADataArrayTemplate, which the mapper
// converts, as it does arrays of types it does not read in place): the image of the standard
// layout, bit for bit, and the arrays unchanged.
template <class G, class L>
void OtherLayout(const char* name)
{
  vtkNew<vtkAOSDataArrayTemplate<G>> gray;
  vtkNew<vtkAOSDataArrayTemplate<L>> labels;
  vtkNew<vtkSOADataArrayTemplate<G>> soaGray;
  vtkNew<vtkSOADataArrayTemplate<L>> soaLabels;
  Volume standard(24, 24, 24, 7.3, gray, labels, 0, 200), other(24, 24, 24, 7.3, soaGray, soaLabels, 0, 200);
  Renderer r;
  r.Show(standard.Image, 100, 200);
  vtkNew<vtkImageData> a, b;
  const bool first = r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, a) == 1;
  const double sums[2] = { Checksum(soaGray), Checksum(soaLabels) };
  r.Mapper->SetInputDataObject(other.Image);
  const bool second = r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, b) == 1;
  EXPECT(first && second && ImageBytes(a) == ImageBytes(b) && a->GetNumberOfPoints() == 48 * 48,
    "%s in the struct-of-arrays layout: the image of the standard layout", name);
  EXPECT(Checksum(soaGray) == sums[0] && Checksum(soaLabels) == sums[1], "%s: the input is unchanged", name);
  std::printf("%-48s the same image as the standard layout\n", (std::string(name) + ", SOA layout").c_str());
}

// Gray values that are all NaN: nothing classifies, the image is background, no error.
void AllNaN()
{
  vtkNew<vtkFloatArray> gray;
  vtkNew<vtkUnsignedCharArray> labels;
  Volume v(16, 16, 16, 5.3, gray, labels, 0, 200);
  gray->Fill(std::numeric_limits<float>::quiet_NaN());
  Renderer r;
  r.Show(v.Image, 100, 200);
  const Result res = RenderAndCheck(r, "all-NaN gray values", 32, &v);
  EXPECT(res.Rendered && res.Hits == 0 && r.Errors->Errors == 0,
    "all-NaN gray values: background without an error (%d hits, %d errors)", res.Hits, r.Errors->Errors);
  std::printf("%-48s background, no error\n", "all-NaN gray values");
}

// The oracle image (SetOracleImage, a benchmark aid): a frame with it renders the image of one
// without it; one whose output is the oracle image itself, or whose size differs from it, is
// refused with an error, and the oracle image is left as it was (RenderToImage emptied its
// output before it refused it, destroying the oracle's arrays).
void OracleImage()
{
  vtkNew<vtkUnsignedCharArray> gray, labels;
  Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
  Renderer r;
  r.Show(v.Image, 100, 200);
  vtkNew<vtkImageData> hints, withOracle;
  const bool rendered = r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, hints) == 1;
  const std::string before = rendered ? ImageBytes(hints) : std::string();
  r.Mapper->SetOracleImage(hints);
  EXPECT(rendered && r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, withOracle) == 1 &&
      ImageBytes(withOracle) == before && r.Errors->Errors == 0,
    "the oracle's frame renders the image of one without it");
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, hints) == 0 && r.Errors->Errors == 1 &&
      hints->GetNumberOfPoints() == 48 * 48 && ImageBytes(hints) == before,
    "a frame into the oracle image itself is refused, the oracle image unchanged (%d errors)", r.Errors->Errors);
  vtkNew<vtkImageData> other;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 40, 48, other) == 0 && r.Errors->Errors == 2 &&
      ImageBytes(hints) == before,
    "a frame of another size than the oracle's is refused (%d errors)", r.Errors->Errors);
  r.Mapper->SetOracleImage(nullptr);
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, hints) == 1 && ImageBytes(hints) == before &&
      r.Errors->Errors == 2,
    "without the oracle the same frame renders again");
  std::printf("%-48s refused into itself or at another size, unchanged\n", "the oracle image");
}

/// A 24^3 sphere of double gray values (read as a float copy) and byte labels, shown, rendered
/// by one thread: arrays of one piece, whose passes report the gray values' range at 0.025,
/// their conversion at 0.05, the labels' range at 0.075.
struct DoubleGraySphere
{
  vtkNew<vtkDoubleArray> Gray;
  vtkNew<vtkUnsignedCharArray> Labels;
  Volume V;
  Renderer R;
  DoubleGraySphere()
    : V(24, 24, 24, 7.3, Gray, Labels, 0, 200)
  {
    this->R.Show(this->V.Image, 100, 200);
    this->R.Mapper->SetNumberOfThreads(1);
  }
};

// Which arrays a frame reads again after a change, by the progress it reports
// (DoubleGraySphere's shares): after the labels' Modified() only the labels (the gray values, a float copy of
// double ones, were read again too: the image's MTime is its arrays' newest), after the gray
// values' only those, after the image's both. Each change rebuilds the macro-cells once and
// renders the image of the first frame.
void ChangedArraysOnly()
{
  DoubleGraySphere scene;
  Renderer& r = scene.R;
  vtkDoubleArray* gray = scene.Gray;
  vtkUnsignedCharArray* labels = scene.Labels;
  Volume& v = scene.V;
  vtkNew<vtkImageData> first;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, first) == 1, "double gray values render");
  const std::string image = ImageBytes(first);
  avol::vtktest::FrameEvents log(r.Mapper);
  auto reported = [&log](double f) {
    return std::any_of(log.Progress.begin(), log.Progress.end(), [f](double p) { return std::fabs(p - f) < 1e-12; });
  };
  struct Change
  {
    const char* What;
    vtkObject* Changed;
    bool Gray, Labels;
  };
  for (const Change& c : { Change{ "the labels' Modified()", labels, false, true },
         Change{ "the gray values' Modified()", gray, true, false }, Change{ "the image's Modified()", v.Image, true, true } })
  {
    c.Changed->Modified();
    log.Clear();
    const int builds = r.Mapper->GetNumberOfDataBuilds();
    vtkNew<vtkImageData> out;
    const bool rendered = r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, out) == 1;
    EXPECT(rendered && ImageBytes(out) == image && r.Mapper->GetNumberOfDataBuilds() == builds + 1 &&
        reported(0.025) == c.Gray && reported(0.05) == c.Gray && reported(0.075) == c.Labels && r.Errors->Errors == 0,
      "after %s: the gray values read %s, the labels %s, the macro-cells rebuilt once, the same image", c.What,
      reported(0.025) ? "again" : "not", reported(0.075) ? "again" : "not");
  }
  std::printf("%-48s only the changed arrays read again\n", "a change of one array");
}

// Labels the mapper cannot read (a value beyond 32 bits): an error every frame, but the array
// is read once (the frames after it reported the error after another pass over it; with more
// than 2^24 distinct labels, after another sort and merge of them all); once the value is
// fixed and the labels Modified(), the frame renders.
void UnreadableLabelsReadOnce()
{
  vtkNew<vtkUnsignedCharArray> gray;
  vtkNew<vtkLongLongArray> labels;
  Volume v(20, 20, 20, 6.3, gray, labels, 0, 200);
  Renderer r;
  r.Show(v.Image, 100, 200);
  r.Mapper->SetNumberOfThreads(1);
  const long long kept = labels->GetValue(7);
  labels->SetValue(7, 1LL << 40);
  avol::vtktest::FrameEvents log(r.Mapper);
  bool readOnce = true, refused = true;
  for (int frame = 0; frame < 3; ++frame)
  {
    log.Clear();
    vtkNew<vtkImageData> out;
    refused &= r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, out) == 0 && r.Errors->Errors == frame + 1 &&
      r.Errors->Message.find("32-bit") != std::string::npos;
    const bool rangeRead =
      std::any_of(log.Progress.begin(), log.Progress.end(), [](double p) { return std::fabs(p - 0.075) < 1e-12; });
    readOnce &= rangeRead == (frame == 0);
  }
  EXPECT(refused && readOnce, "a label beyond 32 bits: an error each frame (%d), the labels read in the first only",
    r.Errors->Errors);
  labels->SetValue(7, kept);
  labels->Modified();
  vtkNew<vtkImageData> out;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, out) == 1 && r.Errors->Errors == 3,
    "the label fixed and Modified(): the frame renders");
  std::printf("%-48s an error each frame, the array read once\n", "a label beyond 32 bits");
}

// A ProgressEvent observer that removes an array the frame reads from its image, during the
// rebuild (observers must not render, but may change the data): the frame finishes with what it
// read (it freed the array under the passes: a segmentation fault), and the next one reports
// the missing array. Both the labels and the gray values.
void ArrayRemovedDuringTheFrame()
{
  for (const char* name : { "Labels", "Gray" })
  {
    vtkUnsignedCharArray* gray = vtkUnsignedCharArray::New();
    vtkUnsignedCharArray* labels = vtkUnsignedCharArray::New();
    Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
    // The image's point data holds the only references: removed, an array is freed unless the
    // frame holds it.
    gray->Delete();
    labels->Delete();
    Renderer r;
    r.Show(v.Image, 100, 200);
    vtkNew<vtkImageData> whole;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, whole) == 1, "the sphere renders");
    v.Image->Modified();
    const bool present = v.Image->GetPointData()->GetArray(name) != nullptr;
    struct Remover
    {
      vtkImageData* Image;
      const char* Name;
      bool Done = false;
    } remover{ v.Image, name };
    vtkNew<vtkCallbackCommand> observer;
    observer->SetClientData(&remover);
    observer->SetCallback([](vtkObject*, unsigned long, void* client, void*) {
      Remover& k = *static_cast<Remover*>(client);
      if (!k.Done)
      {
        k.Done = true;
        k.Image->GetPointData()->RemoveArray(k.Name);
      }
    });
    const unsigned long tag = r.Mapper->AddObserver(vtkCommand::ProgressEvent, observer);
    vtkNew<vtkImageData> out;
    const int got = r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, out);
    r.Mapper->RemoveObserver(tag);
    EXPECT(remover.Done && present && got == 1 && ImageBytes(out) == ImageBytes(whole) && r.Errors->Errors == 0,
      "the %s removed during the rebuild: the frame renders what it read", name);
    vtkNew<vtkImageData> next;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, next) == 0 && r.Errors->Errors == 1,
      "the %s removed: the next frame reports it (%s)", name, r.Errors->Message.c_str());
  }
  std::printf("%-48s the frame renders what it read, the next reports it\n", "an array removed during a frame");
}

// A conversion (double gray values, read as float) reports as a piece of the rebuild and stops
// at an abort; the next frame reads the arrays again and renders the image of a frame that was
// never stopped. One thread, arrays of one piece: the gray values' range reports 0.025, their
// conversion 0.05, the labels' range 0.075.
void ConversionAborts()
{
  DoubleGraySphere scene;
  Renderer& r = scene.R;
  Volume& v = scene.V;
  vtkNew<vtkImageData> full, cut, resumed;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, full) == 1, "double gray values render");
  avol::vtktest::FrameEvents log(r.Mapper);
  v.Image->Modified();
  log.Abort = true;
  log.AbortFrom = 0.03;
  const int builds = r.Mapper->GetNumberOfDataBuilds();
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, cut) == 0 && log.Progress.size() == 2 &&
      std::fabs(log.Progress[0] - 0.025) < 1e-12 && std::fabs(log.Progress[1] - 0.05) < 1e-12 &&
      r.Errors->Errors == 0 && cut->GetNumberOfPoints() == 0,
    "a frame aborted in the conversion returns 0, no error (%zu events, the last %g)", log.Progress.size(),
    log.Progress.empty() ? -1.0 : log.Progress.back());
  log.Clear();
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, resumed) == 1 && log.Progress.size() >= 3 &&
      std::fabs(log.Progress[1] - 0.05) < 1e-12 && r.Mapper->GetNumberOfDataBuilds() == builds + 1 &&
      ImageBytes(resumed) == ImageBytes(full),
    "the next frame converts again, rebuilds and renders the same image");
  std::printf("%-48s aborted at %s, then the same image\n", "a conversion of double gray values", "0.05");
}

/// The image RenderToImage makes of `dense` (its labels 1, 2, ... set up by show(renderer,
/// image, false)) with each drawn label l > 0 of its Label array replaced by sparse(l): the image
/// of the sparse map whose labels are sparse(l). `seen` receives the dense labels drawn (0 too).
/// Empty if the frame failed.
template <class Show, class Sparse>
std::string DenseReference(Show& show, vtkImageData* dense, Sparse sparse, std::set<double>& seen)
{
  Renderer r;
  show(r, dense, false);
  vtkNew<vtkImageData> out;
  if (r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, out) != 1)
  {
    return std::string();
  }
  vtkDataArray* drawn = out->GetPointData()->GetArray("Label");
  for (vtkIdType p = 0; p < drawn->GetNumberOfValues(); ++p)
  {
    const double l = drawn->GetComponent(p, 0);
    seen.insert(l);
    if (l > 0)
    {
      drawn->SetComponent(p, 0, sparse(l));
    }
  }
  return ImageBytes(out);
}

// Label values spanning more than 2^24 (a dense lookup would be too large) are read as their
// ranks among the map's distinct values: in pieces, reported and stoppable. 240 sparse labels
// -2^30 + 4096 k inside the sphere, k = 10 z + x % 10 (two pieces hold different ones), each
// in the table, and about 13 000 others outside, between them, in none: the image of the same map with labels 1 + k (but for the Label image, which
// reports the values themselves), with one thread and with two (whose pieces' values are
// merged). One thread, arrays of one piece: the gray values' range reports 0.025, the labels'
// range 0.075, their distinct values 0.085 and their ranks 0.1. A stop in either pass (and one
// with two threads) returns 0 without an error, and an exception of a progress observer comes
// out of the frame; the next frame reads the labels again and renders the same image.
void CompactionAborts()
{
  const int count = 240, first = -(1 << 30), stride = 4096; // (the dense labels are bytes)
  vtkNew<vtkUnsignedCharArray> gray, denseLabels;
  vtkNew<vtkIntArray> labels;
  Volume dense(24, 24, 24, 7.3, gray, denseLabels, 0, 200, 1);
  Volume v(24, 24, 24, 7.3, gray, labels, 0, 200, 1);
  for (vtkIdType p = 0; p < labels->GetNumberOfTuples(); ++p)
  {
    const int k = int(10 * (p / (24 * 24)) + p % 10);
    if (labels->GetValue(p))
    {
      denseLabels->SetValue(p, static_cast<unsigned char>(1 + k));
      labels->SetValue(p, first + stride * k);
    }
    else if (p > 0)
    {
      // Outside, labels of no object, each once, between the objects': 0 in the dense map.
      // (Voxel 0 keeps label 0: the values span 2^30.)
      labels->SetValue(p, first + stride * int(p % count) + 1 + int(p / count));
    }
  }
  auto show = [&](Renderer& r, vtkImageData* image, bool sparse) {
    for (int k = 0; k < count; ++k)
      r.Table->SetObject(sparse ? first + stride * k : 1 + k, "l", 100, 200, 1, 0.8 - 0.002 * k, 0.6);
    r.Mapper->SetInputDataObject(image);
    r.Look(image);
  };
  std::set<double> seen;
  const std::string reference =
    DenseReference(show, dense.Image, [&](double l) { return first + stride * (l - 1); }, seen);
  seen.erase(0.0);
  EXPECT(!reference.empty() && seen.size() > 50 && *seen.begin() <= 100 && *seen.rbegin() > 140,
    "labels 1 to 240 render (%zu of them drawn)", seen.size());
  Renderer r;
  show(r, v.Image, true);
  auto same = [&](int threads, const char* what) {
    r.Mapper->SetNumberOfThreads(threads);
    vtkNew<vtkImageData> image;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, image) == 1 && ImageBytes(image) == reference &&
        r.Errors->Errors == 0,
      "sparse labels, %d thread(s), %s: the image of dense ones", threads, what);
  };
  for (int threads : { 2, 1 })
  {
    v.Image->Modified();
    same(threads, "a change of the data");
  }
  avol::vtktest::FrameEvents log(r.Mapper);
  const double stops[2] = { 0.08, 0.09 };
  const char* passes[2] = { "distinct values", "ranks" };
  for (int k = 0; k < 2; ++k)
  {
    v.Image->Modified();
    log.Clear();
    log.Abort = true;
    log.AbortFrom = stops[k];
    const int builds = r.Mapper->GetNumberOfDataBuilds();
    vtkNew<vtkImageData> cut;
    const std::vector<double> expected = k == 0 ? std::vector<double>{ 0.025, 0.075, 0.085 }
                                                : std::vector<double>{ 0.025, 0.075, 0.085, 0.1 };
    const int got = r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, cut);
    bool reports = log.Progress.size() == expected.size();
    for (std::size_t e = 0; reports && e < expected.size(); ++e)
    {
      reports = std::fabs(log.Progress[e] - expected[e]) < 1e-12;
    }
    EXPECT(got == 0 && reports && r.Errors->Errors == 0 && cut->GetNumberOfPoints() == 0,
      "a frame stopped in the labels' %s returns 0, no error (%zu reports, the last %g)", passes[k],
      log.Progress.size(), log.Progress.empty() ? -1.0 : log.Progress.back());
    log.Clear();
    same(1, "after a stop");
    EXPECT(log.Progress.size() >= 4 && std::fabs(log.Progress[3] - 0.1) < 1e-12 &&
        r.Mapper->GetNumberOfDataBuilds() == builds + 1,
      "after a stop in the labels' %s the next frame reads them again", passes[k]);
  }
  // Two threads: a stop in the distinct values (reports up to 0.1: the labels' pieces).
  v.Image->Modified();
  log.Clear();
  log.Abort = true;
  log.AbortFrom = 0.076;
  r.Mapper->SetNumberOfThreads(2);
  vtkNew<vtkImageData> cut;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, cut) == 0 && r.Errors->Errors == 0 &&
      !log.Progress.empty() && log.Progress.back() > 0.075 && log.Progress.back() <= 0.1,
    "two threads: a frame stopped in the labels' ranks returns 0 (the last report %g)",
    log.Progress.empty() ? -1.0 : log.Progress.back());
  log.Clear();
  same(2, "after a stop");
  // Two threads: a stop in the merge of the two pieces' distinct values, which reports its
  // chunks' unions (the labels' share 0.4-0.48, 0.085-0.087 of the frame; here one chunk), then
  // their copy (up to 0.0875): before, one report at the merge's end (0.0875).
  // (CompactionMergeReports: many chunks, one by one.)
  v.Image->Modified();
  log.Clear();
  log.Abort = true;
  log.AbortFrom = 0.0851;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, cut) == 0 && r.Errors->Errors == 0 &&
      !log.Progress.empty() && log.Progress.back() > 0.085 && log.Progress.back() <= 0.087 + 1e-12,
    "two threads: a frame stopped in the merge of the labels' distinct values returns 0 (the last report %g)",
    log.Progress.empty() ? -1.0 : log.Progress.back());
  log.Clear();
  same(2, "after a stop in the merge");
  // An exception of a progress observer in the labels' range or their distinct values: out of
  // the frame, and the next frame (on the same, unmodified data) reads the labels again. (A
  // throw in the range, after a frame that had compacted the labels, left that frame's range
  // of ranks over the raw labels: the next frame read the object lookup beyond its end.)
  r.Mapper->SetNumberOfThreads(1);
  for (double lo : { 0.07, 0.08 })
  {
    v.Image->Modified();
    const char* where = lo < 0.075 ? "range" : "distinct values";
    EXPECT(ThrowsOutOfFrame(r, 48, lo, lo + 0.01), "an exception of a progress observer in the labels' %s comes out",
      where);
    same(1, lo < 0.075 ? "after an exception in the range" : "after an exception in the distinct values");
  }
  std::printf("%-48s the image of dense labels; stops, an exception\n", "240 labels -2^30 + 4096 k (ranks)");
}

// The merge of the sparse labels' distinct values, chunk by chunk. 81^3 voxels, each of its own
// label -2^30 + 64 p + 1 but for the sphere's, which carry 3 table labels among them (at about a
// quarter, a half and three quarters of the distinct values, so that their ranks count every
// chunk before them). The labels rise in scan order, as connected-component labelling numbers
// them: the array's two pieces (2^18 values or more each, one thread) hold disjoint ranges, and
// cuts at the first list's values alone left the whole second list, half the values, to one
// chunk. The 486 974 distinct values merge in chunks of at most 2^15 (UnionSplits; the unit
// test SortedUnion checks their sizes): their unions report 0.085 + 0.002 c / chunks of the
// frame, their copy the rest up to 0.0875, so a stop just after 0.085 ends the frame at the
// first chunk's report. Images: those of the same sphere with dense labels 1 to 3, with one thread and
// with two (whose chunks split among them), and after the stop.
void CompactionMergeReports()
{
  const int n = 81, first = -(1 << 30);
  const vtkIdType voxels = vtkIdType(n) * n * n;
  auto tableLabel = [&](int k) { return first + 64 * int(voxels * (k + 1) / 4); };
  vtkNew<vtkUnsignedCharArray> gray, denseLabels;
  vtkNew<vtkIntArray> labels;
  Volume dense(n, n, n, 20, gray, denseLabels, 0, 200, 1);
  Volume v(n, n, n, 20, gray, labels, 0, 200, 1);
  for (vtkIdType p = 0; p < labels->GetNumberOfTuples(); ++p)
  {
    const int k = int(p % 3);
    const bool inside = labels->GetValue(p) != 0;
    denseLabels->SetValue(p, static_cast<unsigned char>(inside ? 1 + k : 0));
    labels->SetValue(p, inside ? tableLabel(k) : first + 64 * int(p) + 1);
  }
  auto show = [&](Renderer& r, vtkImageData* image, bool sparse) {
    for (int k = 0; k < 3; ++k)
      r.Table->SetObject(sparse ? tableLabel(k) : 1 + k, "l", 100, 200, 1, 0.8 - 0.2 * k, 0.6);
    r.Mapper->SetInputDataObject(image);
    r.Look(image);
  };
  std::set<double> seen;
  const std::string reference = DenseReference(show, dense.Image, [&](double l) { return tableLabel(int(l) - 1); }, seen);
  EXPECT(!reference.empty() && seen.size() == 4, "dense labels: the 3 objects drawn (%zu labels seen)", seen.size());
  Renderer r;
  show(r, v.Image, true);
  for (int threads : { 1, 2 })
  {
    r.Mapper->SetNumberOfThreads(threads);
    v.Image->Modified();
    vtkNew<vtkImageData> image;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, image) == 1 && ImageBytes(image) == reference &&
        r.Errors->Errors == 0,
      "81^3 labels of their own, %d thread(s): the image of dense ones", threads);
  }
  r.Mapper->SetNumberOfThreads(1);
  avol::vtktest::FrameEvents log(r.Mapper);
  v.Image->Modified();
  log.Abort = true;
  log.AbortFrom = 0.08501;
  vtkNew<vtkImageData> cut;
  const int got = r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, cut);
  const double last = log.Progress.empty() ? -1.0 : log.Progress.back();
  // Chunks of at most 2^15 of the 486 974 values: 15 or more, the first one's report at most
  // 0.085 + 0.002 / 15 (it is 29 chunks, 0.08507; cuts at the first list's values made 14).
  EXPECT(got == 0 && r.Errors->Errors == 0 && last > 0.08501 && last <= 0.085 + 0.002 / 15,
    "a stop in the merge of the labels' distinct values ends the frame at its first chunk (the last report %.9g)", last);
  log.Clear();
  vtkNew<vtkImageData> again;
  EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 48, 48, again) == 1 && ImageBytes(again) == reference,
    "after a stop in the merge the next frame renders the image of dense labels");
  std::printf("%-48s the image of dense labels; the merge reports by chunks; a stop\n", "81^3 rising labels of their own (ranks)");
}

} // namespace

int TestAttributedVolumeMapperStability(int, char*[])
{
  // The SMP backend asked for at run time (the test is registered once per backend): VTK falls
  // back to its default for one it was not built with, and the test is skipped (125).
  if (const char* asked = std::getenv("VTK_SMP_BACKEND_IN_USE"))
  {
    if (std::strcmp(vtkSMPTools::GetBackend(), asked) != 0)
    {
      std::printf("SKIPPED: VTK was built without the SMP backend %s (in use: %s)\n", asked, vtkSMPTools::GetBackend());
      return 125;
    }
  }
  std::printf("%-48s %s\n", "SMP backend", vtkSMPTools::GetBackend());
  OtherLayout<float, unsigned short>("float gray, unsigned short labels");
  OtherLayout<double, int>("double gray, int labels");
  AllNaN();
  OracleImage();
  ChangedArraysOnly();
  UnreadableLabelsReadOnce();
  ArrayRemovedDuringTheFrame();
  ConversionAborts();
  CompactionAborts();
  CompactionMergeReports();

  FullRange<vtkUnsignedCharArray>("unsigned char");
  FullRange<vtkSignedCharArray>("signed char");
  FullRange<vtkShortArray>("short");
  FullRange<vtkUnsignedShortArray>("unsigned short");
  FullRange<vtkIntArray>("int");
  FullRange<vtkUnsignedIntArray>("unsigned int");
  FullRange<vtkFloatArray>("float");
  FullRange<vtkDoubleArray>("double");

  LabelAtMaximum<vtkUnsignedCharArray>("unsigned char");
  LabelAtMaximum<vtkUnsignedShortArray>("unsigned short");
  LabelAtMaximum<vtkShortArray>("short");
  LabelAtMaximum<vtkIntArray>("int");
  LabelAtMaximum<vtkUnsignedIntArray>("unsigned int");

  // NaN and +-Inf gray values: a shell of them around the sphere, and single NaN voxels on
  // its surface. Samples whose neighbourhood holds a non-finite value are not classified by
  // them: no NaN pixel, and hits stay on the sphere or its non-finite voxels' cells.
  for (const double bad : { std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(),
         -std::numeric_limits<double>::infinity() })
  {
    for (int type : { VTK_FLOAT, VTK_DOUBLE })
    {
      vtkSmartPointer<vtkDataArray> gray;
      gray.TakeReference(vtkDataArray::CreateDataArray(type));
      vtkNew<vtkUnsignedCharArray> labels;
      Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
      for (vtkIdType p = 0; p < gray->GetNumberOfTuples(); ++p)
      {
        const int i = int(p % 24), j = int(p / 24 % 24), k = int(p / 576);
        const double d = std::sqrt(v.Dist2(i, j, k));
        if (d > 10.5 || (p % 97 == 0 && std::fabs(d - 7.3) < 1))
        {
          gray->SetComponent(p, 0, bad);
        }
      }
      v.MarkNonFinite();
      Renderer r;
      r.Show(v.Image, 100, 1e30);
      // Every locator and both reconstructions (the linear step once gave NaN positions at an
      // infinite value: inf / inf).
      for (int locator = 0; locator < 3; ++locator)
      {
        for (bool bspline : { false, true })
        {
          if (locator == 0)
            r.Mapper->SetSurfaceLocatorToBisection();
          else if (locator == 1)
            r.Mapper->SetSurfaceLocatorToLinear();
          else
            r.Mapper->SetSurfaceLocatorToIllinois();
          if (bspline)
            r.Mapper->SetInterpolationToCubicBSpline();
          else
            r.Mapper->SetInterpolationToTrilinear();
          const std::string what = std::string(std::isnan(bad) ? "NaN" : (bad > 0 ? "+Inf" : "-Inf")) +
            " gray values (" + (type == VTK_FLOAT ? "float" : "double") + ", " +
            (locator == 0 ? "bisection" : (locator == 1 ? "linear" : "Illinois")) +
            (bspline ? ", B-spline)" : ")");
          // Hits in cells with a non-finite corner are only checked for finiteness.
          v.Reach = bspline ? 2 : 1;
          CheckSphere(r, v, what, bspline ? 0.45 : 0.3, 100);
        }
      }
    }
  }

  // Gray values far from 0 with a small contrast, in types with more digits than a float
  // keeps (24 bits): a CT stored with an offset of 1e8, doubles near -1e12, 32-bit integers
  // near 2^31 and 2^32. They were rounded to floats as they are: the contrast was lost (every
  // sample the same value, all inside or all outside), and the sphere was a block or nothing.
  {
    struct Far
    {
      const char* Name;
      int Type;
      double Lo, Hi;
    };
    const Far cases[] = {
      { "double at 1e8, contrast 2", VTK_DOUBLE, 1e8, 1e8 + 2 },
      { "double at -1e12, contrast 0.5", VTK_DOUBLE, -1e12, -1e12 + 0.5 },
      { "int at 2e9, contrast 40", VTK_INT, 2e9, 2e9 + 40 },
      { "unsigned int at 4e9, contrast 40", VTK_UNSIGNED_INT, 4e9, 4e9 + 40 },
    };
    for (const Far& far : cases)
    {
      vtkSmartPointer<vtkDataArray> gray;
      gray.TakeReference(vtkDataArray::CreateDataArray(far.Type));
      vtkNew<vtkUnsignedCharArray> labels;
      Volume v(24, 24, 24, 7.3, gray, labels, far.Lo, far.Hi);
      Renderer r;
      r.Show(v.Image, 0.5 * (far.Lo + far.Hi), far.Hi + 1000 * (far.Hi - far.Lo));
      CheckSphere(r, v, far.Name, 0.3);
    }
    // 32-bit integers a float holds exactly are read as they are: the image of the same values
    // as 16-bit integers, bit for bit.
    std::string bytes[2];
    int k = 0;
    for (int type : { VTK_SHORT, VTK_INT })
    {
      vtkSmartPointer<vtkDataArray> gray;
      gray.TakeReference(vtkDataArray::CreateDataArray(type));
      vtkNew<vtkUnsignedCharArray> labels;
      Volume v(24, 24, 24, 7.3, gray, labels, 1000, 1100);
      Renderer r;
      r.Show(v.Image, 1050, 30000);
      const Result res = RenderAndCheck(r, "int16 and int32 at 1000");
      bytes[k++] = res.Rendered && res.Hits > 100 ? ImageBytes(res.Image) : std::string();
    }
    EXPECT(!bytes[0].empty() && bytes[0] == bytes[1], "int32 values within 2^24: the image of int16");
  }

  // Labels missing from the table, and 65 535 distinct labels in a ushort map: the sphere
  // carries 1 + (voxel index % 65535), every label in the table with the same range.
  {
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedShortArray> labels;
    Volume v(48, 48, 48, 15.3, gray, labels, 0, 200);
    for (vtkIdType p = 0; p < labels->GetNumberOfTuples(); ++p)
    {
      if (labels->GetValue(p))
        labels->SetValue(p, static_cast<unsigned short>(1 + p % 65535));
    }
    Renderer r;
    for (int l = 1; l <= 65535; ++l)
      r.Table->SetObject(l, "l", 100, 255, 1, 0.8, 0.6);
    r.Mapper->SetInputDataObject(v.Image);
    r.Look(v.Image);
    CheckSphere(r, v, "65535 labels in a ushort map", 0.3);
    // Only the even labels in the table: the odd ones' voxels are unclassified, yet nothing
    // else changes (hits stay on the sphere).
    r.Table->RemoveAllObjects();
    for (int l = 2; l <= 65535; l += 2)
      r.Table->SetObject(l, "l", 100, 255, 1, 0.8, 0.6);
    CheckSphere(r, v, "half of the labels missing from the table", 0.3, 50);
  }

  // Geometry extremes.
  struct Geometry
  {
    const char* Name;
    double Origin[3], Spacing[3];
    int Dims[3];
    double Bound;
    int MinHits;
  };
  const Geometry geometries[] = {
    { "origin 1e7 mm", { 1e7, -1e7, 1e7 }, { 1, 1, 1 }, { 24, 24, 24 }, 0.3, 150 },
    { "spacing 1e-4", { 0, 0, 0 }, { 1e-4, 1e-4, 1e-4 }, { 24, 24, 24 }, 0.3, 150 },
    { "spacing 1e4", { 0, 0, 0 }, { 1e4, 1e4, 1e4 }, { 24, 24, 24 }, 0.3, 150 },
    { "spacing 0.3 x 0.3 x 5 (CT slices)", { -5, 3, 100 }, { 0.3, 0.3, 5 }, { 24, 24, 24 }, 0.3, 30 },
  };
  for (const Geometry& g : geometries)
  {
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(g.Dims[0], g.Dims[1], g.Dims[2], 7.3, gray, labels, 0, 200);
    v.Image->SetOrigin(g.Origin);
    v.Image->SetSpacing(g.Spacing);
    for (bool parallel : { true, false })
    {
      Renderer r;
      r.Show(v.Image, 100, 255, parallel);
      CheckSphere(r, v, std::string(g.Name) + (parallel ? ", parallel" : ", perspective"), g.Bound, g.MinHits);
    }
  }
  // A direction matrix with a vtkVolume user matrix.
  {
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
    const double c = std::cos(0.7), s = std::sin(0.7);
    const double dir[9] = { c, -s, 0, s * 0.6, c * 0.6, -0.8, s * 0.8, c * 0.8, 0.6 };
    v.Image->SetDirectionMatrix(dir);
    v.Image->SetSpacing(0.9, 1.1, 1.3);
    Renderer r;
    r.Table->SetObject(1, "sphere", 100, 255, 1, 0.8, 0.6);
    r.Mapper->SetInputDataObject(v.Image);
    vtkNew<vtkTransform> t;
    t->Translate(10, -4, 3);
    t->RotateWXYZ(25, 1, 2, 3);
    r.Prop->SetUserTransform(t);
    // The camera on the moved image: look at the transformed centre.
    double b[6];
    r.Prop->GetBounds(b);
    vtkNew<vtkImageData> box;
    box->SetOrigin(b[0], b[2], b[4]);
    box->SetDimensions(2, 2, 2);
    box->SetSpacing(b[1] - b[0], b[3] - b[2], b[5] - b[4]);
    r.Look(box);
    // Hits are in world space: bring them back through the user matrix for the distance.
    Result res = RenderAndCheck(r, "direction matrix + user matrix");
    EXPECT(res.Rendered && res.Hits > 30, "direction matrix + user matrix: %d hits", res.Hits);
    vtkNew<vtkMatrix4x4> inv;
    vtkMatrix4x4::Invert(r.Prop->GetMatrix(), inv);
    auto* pos = vtkDoubleArray::SafeDownCast(res.Image->GetPointData()->GetArray("Position"));
    auto* lab = vtkIntArray::SafeDownCast(res.Image->GetPointData()->GetArray("Label"));
    double worst = 0;
    for (vtkIdType p = 0; pos && lab && p < lab->GetNumberOfTuples(); ++p)
    {
      if (!lab->GetValue(p))
        continue;
      double x[4] = { pos->GetComponent(p, 0), pos->GetComponent(p, 1), pos->GetComponent(p, 2), 1 };
      inv->MultiplyPoint(x, x);
      worst = std::max(worst, std::fabs(v.SurfaceDistance(x)));
    }
    EXPECT(worst <= 0.3, "direction matrix + user matrix: a hit %g voxel from the sphere", worst);
    std::printf("%-48s %5d hits, max distance from the sphere %.4f voxel\n", "direction + user matrix",
      res.Hits, worst);
  }
  // Negative spacing mirrors the grid, as a negative direction column does: the two images
  // of the same points are the same, bit for bit, and their hits lie on the sphere where the
  // mirrored grid puts it (on the other side of the origin than the spacing's magnitude would).
  {
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(24, 20, 22, 6.1, gray, labels, 0, 200);
    vtkNew<vtkImageData> mirrored;
    mirrored->ShallowCopy(v.Image);
    mirrored->SetOrigin(3, -2, 5);
    mirrored->SetSpacing(1.1, 0.9, 1.0);
    mirrored->SetDirectionMatrix(-1, 0, 0, 0, 1, 0, 0, 0, -1);
    v.Image->SetOrigin(3, -2, 5);
    v.Image->SetSpacing(-1.1, 0.9, -1.0);
    std::string bytes[2];
    int k = 0;
    for (vtkImageData* image : { v.Image.Get(), mirrored.Get() })
    {
      Renderer r;
      r.Show(image, 100, 255, false);
      r.Ren->GetActiveCamera()->Azimuth(31);
      r.Ren->GetActiveCamera()->Elevation(17);
      const char* what = k ? "mirrored by the direction matrix" : "negative spacing along x and z";
      CheckSphere(r, v, what, 0.3, 100);
      const Result res = RenderAndCheck(r, what);
      bytes[k++] = res.Rendered ? ImageBytes(res.Image) : std::string();
    }
    EXPECT(!bytes[0].empty() && bytes[0] == bytes[1], "negative spacing: the image of the mirrored direction");
    std::printf("%-48s the same bytes as the mirrored direction matrix\n", "negative spacing");
  }
  // Degenerate grids: a single slice and 2 x 2 x 2 volumes; one-voxel objects.
  {
    for (const int nz : { 1, 2 })
    {
      vtkNew<vtkUnsignedCharArray> gray;
      vtkNew<vtkUnsignedCharArray> labels;
      Volume v(nz == 1 ? 16 : 2, nz == 1 ? 16 : 2, nz, 0.0, gray, labels, 0, 200);
      for (vtkIdType p = 0; p < gray->GetNumberOfTuples(); ++p)
      {
        gray->SetValue(p, p == (nz == 1 ? 7 * 16 + 7 : 0) ? 200 : 0); // one voxel
        labels->SetValue(p, 1);
      }
      Renderer r;
      r.Table->SetObject(1, "voxel", 100, 255, 1, 0.8, 0.6);
      r.Mapper->SetInputDataObject(v.Image);
      r.Look(v.Image, nz == 2);
      const std::string what = nz == 1 ? "single slice, one-voxel object" : "2 x 2 x 2 volume, one-voxel object";
      const Result res = RenderAndCheck(r, what);
      EXPECT(res.Rendered, "%s: renders (%s)", what.c_str(), r.Errors->Message.c_str());
      std::printf("%-48s %5d hits\n", what.c_str(), res.Hits);
      // The whole grid as one object: everything visible is the grid's own box/slab.
      r.Table->SetRange(1, 0, 255);
      const Result all = RenderAndCheck(r, what + ", all inside");
      EXPECT(all.Rendered && all.Hits > 0, "%s, all inside: %d hits", what.c_str(), all.Hits);
    }
  }

  // Bad input: a clear error, no image, nothing modified, and the next good frame renders.
  {
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
    Renderer r;
    r.Show(v.Image, 100, 255);
    struct Bad
    {
      const char* What;
      std::function<void()> Break, Repair;
      const char* Message;
    };
    vtkNew<vtkFloatArray> floatLabels;
    floatLabels->DeepCopy(labels);
    floatLabels->SetName("FloatLabels");
    v.Image->GetPointData()->AddArray(floatLabels);
    vtkNew<vtkIntArray> twoComponents;
    twoComponents->SetName("Pairs");
    twoComponents->SetNumberOfComponents(2);
    twoComponents->SetNumberOfTuples(labels->GetNumberOfTuples());
    twoComponents->Fill(1);
    v.Image->GetPointData()->AddArray(twoComponents);
    vtkNew<vtkImageData> smallLabels;
    smallLabels->SetDimensions(12, 12, 12);
    smallLabels->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
    // The same dimensions, other points: shifted, scaled, turned, another extent.
    vtkNew<vtkImageData> shiftedLabels, scaledLabels, turnedLabels, extentLabels;
    for (vtkImageData* l : { shiftedLabels.Get(), scaledLabels.Get(), turnedLabels.Get(), extentLabels.Get() })
    {
      l->SetDimensions(24, 24, 24);
      l->GetPointData()->SetScalars(labels);
    }
    shiftedLabels->SetOrigin(0.5, 0, 0);
    scaledLabels->SetSpacing(1, 2, 1);
    turnedLabels->SetDirectionMatrix(0, -1, 0, 1, 0, 0, 0, 0, 1);
    extentLabels->SetExtent(1, 24, 0, 23, 0, 23);
    const Bad cases[] = {
      { "no label array", [&] { r.Mapper->SetLabelArrayName("Nothing"); },
        [&] { r.Mapper->SetLabelArrayName("Labels"); }, "no label point array" },
      { "float labels", [&] { r.Mapper->SetLabelArrayName("FloatLabels"); },
        [&] { r.Mapper->SetLabelArrayName("Labels"); }, "non-integer type" },
      { "two-component labels", [&] { r.Mapper->SetLabelArrayName("Pairs"); },
        [&] { r.Mapper->SetLabelArrayName("Labels"); }, "one component" },
      { "label map on another grid", [&] { r.Mapper->SetLabelMapData(smallLabels); },
        [&] { r.Mapper->SetLabelMapData(nullptr); }, "grid" },
      { "label map with another origin", [&] { r.Mapper->SetLabelMapData(shiftedLabels); },
        [&] { r.Mapper->SetLabelMapData(nullptr); }, "grid" },
      { "label map with another spacing", [&] { r.Mapper->SetLabelMapData(scaledLabels); },
        [&] { r.Mapper->SetLabelMapData(nullptr); }, "grid" },
      { "label map with another direction", [&] { r.Mapper->SetLabelMapData(turnedLabels); },
        [&] { r.Mapper->SetLabelMapData(nullptr); }, "grid" },
      { "label map with another extent", [&] { r.Mapper->SetLabelMapData(extentLabels); },
        [&] { r.Mapper->SetLabelMapData(nullptr); }, "grid" },
      { "zero spacing along y", [&] { v.Image->SetSpacing(1, 0, 1); },
        [&] { v.Image->SetSpacing(1, 1, 1); }, "non-zero and finite" },
      { "infinite spacing along z", [&] { v.Image->SetSpacing(1, 1, std::numeric_limits<double>::infinity()); },
        [&] { v.Image->SetSpacing(1, 1, 1); }, "non-zero and finite" },
      // (A sample distance of its own: the automatic one refuses such voxels first, below.)
      { "spacing 1e-25 along x",
        [&] {
          v.Image->SetSpacing(1e-25, 1, 1);
          r.Mapper->AutoAdjustSampleDistancesOff();
        },
        [&] {
          v.Image->SetSpacing(1, 1, 1);
          r.Mapper->AutoAdjustSampleDistancesOn();
        },
        "precision" },
      { "spacing 1e-12 along x",
        [&] {
          v.Image->SetSpacing(1e-12, 1, 1);
          r.Mapper->AutoAdjustSampleDistancesOff();
        },
        [&] {
          v.Image->SetSpacing(1, 1, 1);
          r.Mapper->AutoAdjustSampleDistancesOn();
        },
        "precision" },
      { "spacing 1e-12 along x, automatic sample distances", [&] { v.Image->SetSpacing(1e-12, 1, 1); },
        [&] { v.Image->SetSpacing(1, 1, 1); }, "too anisotropic" },
      // (Automatic sample distances were coarsened past half a voxel: the sphere vanished.)
      { "spacing 1e7 along x", [&] { v.Image->SetSpacing(1e7, 1, 1); },
        [&] { v.Image->SetSpacing(1, 1, 1); }, "too anisotropic" },
      { "a sample distance needing 2^24 samples a ray",
        [&] {
          r.Mapper->AutoAdjustSampleDistancesOff();
          r.Mapper->SetSampleDistance(1e-6); // rays used to be cut short silently
        },
        [&] {
          r.Mapper->AutoAdjustSampleDistancesOn();
          r.Mapper->SetSampleDistance(1);
        },
        "too small for the volume" },
      { "a clipping plane with a NaN origin",
        [&] {
          vtkNew<vtkPlane> plane;
          plane->SetOrigin(std::nan(""), 0, 0);
          r.Mapper->AddClippingPlane(plane);
        },
        [&] { r.Mapper->RemoveAllClippingPlanes(); }, "not finite" },
      { "a light of NaN intensity",
        [&] {
          vtkNew<vtkLight> light;
          light->SetIntensity(std::nan(""));
          r.Ren->AddLight(light);
        },
        [&] { r.Ren->RemoveAllLights(); }, "light 0" },
      { "no input", [&] { r.Mapper->SetInputDataObject(nullptr); },
        [&] { r.Mapper->SetInputDataObject(v.Image); }, "" },
      { "classification volume 2 without volume 1", [&] { r.Mapper->SetClassificationArrayName(2, "Gray"); },
        [&] { r.Mapper->SetClassificationArrayName(2, nullptr); }, "volumes 1 to it are needed" },
      { "a NaN image origin", [&] { v.Image->SetOrigin(std::nan(""), 0, 0); },
        [&] { v.Image->SetOrigin(0, 0, 0); }, "origin must be finite" },
      { "a NaN camera position, with a headlight",
        [&] {
          vtkNew<vtkLight> head;
          head->SetLightTypeToHeadlight();
          r.Ren->AddLight(head);
          r.Ren->GetActiveCamera()->SetPosition(std::nan(""), 0, 0);
        },
        [&] {
          r.Ren->RemoveAllLights();
          r.Look(v.Image);
        },
        "camera's position" },
      // (Found by an exploratory test: each rendered without an error, and wrongly.)
      { "a perspective camera's near plane behind it",
        [&] {
          r.Ren->GetActiveCamera()->ParallelProjectionOff();
          r.Ren->GetActiveCamera()->SetClippingRange(-1, 200); // every depth came out as the far plane's
        },
        [&] { r.Look(v.Image); }, "near clipping plane" },
      { "a projective volume matrix",
        [&] {
          vtkNew<vtkMatrix4x4> projective;
          projective->SetElement(3, 3, 2); // the points took its affine part, the bounds all of it
          r.Prop->SetUserMatrix(projective);
        },
        [&] { r.Prop->SetUserMatrix(nullptr); }, "affine" },
      { "cropping planes out of order",
        [&] {
          r.Mapper->CroppingOn();
          r.Mapper->SetCroppingRegionPlanes(20, 4, 4, 20, 4, 20); // the centre region was empty
          r.Mapper->SetCroppingRegionFlagsToSubVolume();
        },
        [&] { r.Mapper->CroppingOff(); }, "in order" },
    };
    for (const Bad& b : cases)
    {
      const double sum = Checksum(gray) + Checksum(labels);
      b.Break();
      // (Some cases break the image itself: it must not change while the mapper renders it.)
      const vtkMTimeType mtime = v.Image->GetMTime();
      const int before = r.Errors->Errors;
      vtkNew<vtkImageData> out;
      const bool ok = r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, out);
      EXPECT(!ok, "%s: refused", b.What);
      EXPECT(r.Errors->Errors > before, "%s: an ErrorEvent", b.What);
      EXPECT(r.Errors->Message.find(b.Message) != std::string::npos, "%s: message \"%s\" names \"%s\"",
        b.What, r.Errors->Message.c_str(), b.Message);
      std::printf("%-48s error: %s", b.What, r.Errors->Message.c_str());
      EXPECT(Checksum(gray) + Checksum(labels) == sum && v.Image->GetMTime() == mtime, "%s: input unchanged",
        b.What);
      b.Repair();
      const Result res = RenderAndCheck(r, std::string("after ") + b.What, 48, &v);
      EXPECT(res.Rendered && res.Hits > 150, "after %s: renders again", b.What);
    }
    // Bad sizes and settings.
    vtkNew<vtkImageData> out;
    int before = r.Errors->Errors;
    EXPECT(!r.Mapper->RenderToImage(r.Ren, r.Prop, 0, 32, out) && r.Errors->Errors > before, "size 0 refused");
    before = r.Errors->Errors;
    EXPECT(!r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, nullptr) && r.Errors->Errors > before,
      "no output image refused");
    // NaN passes VTK's clamp macros (a NaN image sample distance made a 1x1 window image):
    // the clamped settings refuse it with an error and keep their value, without Modified.
    const vtkMTimeType mtime = r.Mapper->GetMTime();
    before = r.Errors->Errors;
    r.Mapper->SetImageSampleDistance(std::nan(""));
    r.Mapper->SetMaximumImageSampleDistance(std::nan(""));
    r.Mapper->SetColorDepth(std::nan(""));
    r.Mapper->SetAttributeThreshold(std::nan(""));
    EXPECT(r.Errors->Errors == before + 4 && r.Mapper->GetImageSampleDistance() == 1 &&
        r.Mapper->GetMaximumImageSampleDistance() == 4 && r.Mapper->GetColorDepth() == 1 &&
        r.Mapper->GetAttributeThreshold() == 0.5 && r.Mapper->GetMTime() == mtime &&
        r.Mapper->GetImageSampleDistanceMaxValue() == 16 && r.Mapper->GetColorDepthMinValue() == 0,
      "NaN clamped settings refused (%d errors)", r.Errors->Errors - before);
    r.Mapper->SetImageSampleDistance(100);
    r.Mapper->SetColorDepth(-1);
    EXPECT(r.Mapper->GetImageSampleDistance() == 16 && r.Mapper->GetColorDepth() == 0 && r.Mapper->GetMTime() > mtime,
      "out-of-range clamped settings are clamped");
    r.Mapper->SetImageSampleDistance(1);
    r.Mapper->SetColorDepth(1);
  }

  // A camera turned away from the volume: VTK's ResetCameraClippingRange then puts the near
  // plane at about 1e-20, where the composite projection's inverse is not finite and the near
  // plane's corners round to the eye. The frame is background without an error, and the
  // footprint still culls every ray (none is built), perspective and parallel.
  {
    vtkNew<vtkShortArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(40, 40, 40, 13.1, gray, labels, -1000, 1000);
    double nearest = 0;
    for (bool parallel : { false, true })
    {
      Renderer r;
      r.Show(v.Image, 0, 1000, parallel);
      vtkCamera* cam = r.Ren->GetActiveCamera();
      // Far from the origin, as an image in scanner coordinates is: the eye's distance swamps
      // the near plane's in the composite matrix.
      r.Prop->SetPosition(600, -400, 300);
      double p[3], f[3];
      cam->SetPosition(cam->GetPosition()[0] + 600, cam->GetPosition()[1] - 400, cam->GetPosition()[2] + 300);
      cam->SetFocalPoint(cam->GetFocalPoint()[0] + 600, cam->GetFocalPoint()[1] - 400, cam->GetFocalPoint()[2] + 300);
      cam->GetPosition(p);
      cam->GetFocalPoint(f);
      const double away[3] = { 2 * p[0] - f[0], 2 * p[1] - f[1], 2 * p[2] - f[2] };
      cam->SetFocalPoint(away);
      r.Ren->ResetCameraClippingRange();
      double range[2];
      cam->GetClippingRange(range);
      nearest = parallel ? nearest : range[0];
      const std::string what = std::string("turned away, ") + (parallel ? "parallel" : "perspective");
      const Result res = RenderAndCheck(r, what, 64);
      int background = 0;
      if (res.Rendered)
      {
        auto* dep = vtkFloatArray::SafeDownCast(res.Image->GetPointData()->GetArray("Depth"));
        for (vtkIdType k = 0; dep && k < dep->GetNumberOfValues(); ++k)
          background += dep->GetValue(k) >= 1.f;
      }
      EXPECT(res.Rendered && r.Errors->Errors == 0 && background == 64 * 64,
        "%s (near %g, far %g): background without an error (%d of %d pixels, %d errors)", what.c_str(),
        range[0], range[1], background, 64 * 64, r.Errors->Errors);
      EXPECT(r.Mapper->GetLastNumberOfCulledRays() == 64u * 64u, "%s: every ray culled (%llu)", what.c_str(),
        static_cast<unsigned long long>(r.Mapper->GetLastNumberOfCulledRays()));
    }
    std::printf("%-48s background, no error, every ray culled (near %g)\n", "camera turned away",
      nearest);
  }

  // Found in review, each once wrong: objects of negative labels are drawn; a frame that fails
  // after the data changed leaves no caches of the old data behind; the output image must not
  // be an input; tiny double values classify as their unscaled copy; colours and materials
  // that would shade an object black, silently, are refused.
  {
    for (int type : { VTK_SIGNED_CHAR, VTK_SHORT, VTK_INT, VTK_LONG_LONG })
    {
      auto labels = vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(type));
      vtkNew<vtkUnsignedCharArray> gray;
      Volume v(24, 24, 24, 7.3, gray, labels, 0, 200, -5);
      Renderer r;
      r.Table->SetObject(-5, "sphere", 100, 255, 1, 0.8, 0.6);
      r.Mapper->SetInputDataObject(v.Image);
      r.Look(v.Image);
      const Result res = RenderAndCheck(r, "label -5", 48, &v);
      EXPECT(res.Rendered && res.Hits > 150, "label -5 in a %s map: drawn (%d hits)", labels->GetDataTypeAsString(),
        res.Hits);
    }
    std::printf("%-48s drawn\n", "negative labels (char, short, int, long long)");
  }
  {
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
    const std::vector<unsigned char> sphere(gray->GetPointer(0), gray->GetPointer(0) + gray->GetNumberOfValues());
    gray->Fill(0);
    Renderer r;
    r.Show(v.Image, 100, 255);
    const Result empty = RenderAndCheck(r, "gray all 0");
    EXPECT(empty.Rendered && empty.Hits == 0, "gray all 0: nothing (%d hits)", empty.Hits);
    std::copy(sphere.begin(), sphere.end(), gray->GetPointer(0));
    gray->Modified();
    vtkNew<vtkPlane> flat;
    flat->SetNormal(0, 0, 0);
    r.Mapper->AddClippingPlane(flat);
    vtkNew<vtkImageData> out;
    const int before = r.Errors->Errors;
    EXPECT(!r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, out) && r.Errors->Errors > before,
      "a frame with a zero clipping normal fails");
    r.Mapper->RemoveAllClippingPlanes();
    const Result after = RenderAndCheck(r, "after a failed frame", 48, &v);
    EXPECT(after.Rendered && after.Hits > 150, "the frame after the failed one shows the new gray values (%d hits)",
      after.Hits);
    // The output image is the input: refused, and the input keeps its points and arrays.
    const int errors = r.Errors->Errors;
    EXPECT(!r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, v.Image) && r.Errors->Errors > errors,
      "the input as the output image refused");
    EXPECT(v.Image->GetNumberOfPoints() == 24 * 24 * 24 && v.Image->GetPointData()->GetArray("Labels") &&
        v.Image->GetPointData()->GetScalars() == gray.Get(),
      "the input as the output image: the input is untouched");
    std::printf("%-48s shows the new data; input as output refused\n", "a failed frame after a data change");
  }
  {
    // Scanner coordinates: a label map whose origin is the image's rounded to float (as a
    // NIfTI file stores it), and one with another extent over the same points, are on the
    // image's grid.
    vtkNew<vtkUnsignedCharArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(24, 24, 24, 7.3, gray, labels, 0, 200);
    v.Image->SetOrigin(-123.4567, 87.654, 1034.5);
    v.Image->SetSpacing(0.5, 0.5, 0.5);
    vtkNew<vtkImageData> rounded, shifted;
    rounded->SetDimensions(24, 24, 24);
    rounded->SetSpacing(0.5, 0.5, 0.5);
    rounded->SetOrigin(double(float(-123.4567)), double(float(87.654)), double(float(1034.5)));
    shifted->SetExtent(10, 33, 0, 23, 0, 23);
    shifted->SetSpacing(0.5, 0.5, 0.5);
    shifted->SetOrigin(-123.4567 - 5.0, 87.654, 1034.5);
    for (vtkImageData* l : { rounded.Get(), shifted.Get() })
    {
      l->GetPointData()->SetScalars(labels);
      Renderer r;
      r.Table->SetObject(1, "sphere", 100, 255, 1, 0.8, 0.6);
      r.Mapper->SetInputDataObject(v.Image);
      r.Mapper->SetLabelMapData(l);
      r.Look(v.Image);
      const Result res = RenderAndCheck(r, "label map on the same points");
      EXPECT(res.Rendered && res.Hits > 150, "a label map on the same points (%s): renders (%d hits; %s)",
        l == rounded.Get() ? "float origin" : "other extent", res.Hits, r.Errors->Message.c_str());
    }
    std::printf("%-48s accepted\n", "label maps with a float origin, another extent");
  }
  {
    // 1e-300 times the sphere's values (and its range): classified as the unscaled sphere.
    vtkNew<vtkDoubleArray> g1, g2;
    vtkNew<vtkUnsignedCharArray> l1, l2;
    Volume a(24, 24, 24, 7.3, g1, l1, 0, 200), b(24, 24, 24, 7.3, g2, l2, 0, 200);
    for (vtkIdType p = 0; p < g2->GetNumberOfValues(); ++p)
      g2->SetValue(p, g2->GetValue(p) * 1e-300);
    Renderer ra, rb;
    ra.Table->SetObject(1, "sphere", 100, 255, 1, 0.8, 0.6);
    rb.Table->SetObject(1, "sphere", 100e-300, 255e-300, 1, 0.8, 0.6);
    ra.Mapper->SetInputDataObject(a.Image);
    rb.Mapper->SetInputDataObject(b.Image);
    ra.Look(a.Image);
    rb.Look(b.Image);
    const Result ia = RenderAndCheck(ra, "gray values", 48, &a), ib = RenderAndCheck(rb, "gray values x 1e-300", 48, &b);
    int differ = 0;
    if (ia.Rendered && ib.Rendered)
    {
      auto* la = vtkIntArray::SafeDownCast(ia.Image->GetPointData()->GetArray("Label"));
      auto* lb = vtkIntArray::SafeDownCast(ib.Image->GetPointData()->GetArray("Label"));
      for (vtkIdType p = 0; p < la->GetNumberOfValues(); ++p)
        differ += la->GetValue(p) != lb->GetValue(p);
    }
    EXPECT(ia.Rendered && ib.Rendered && ia.Hits > 150 && ib.Hits == ia.Hits && differ == 0,
      "gray values x 1e-300: %d hits, unscaled %d, %d pixels differ", ib.Hits, ia.Hits, differ);
    std::printf("%-48s %d hits, as unscaled\n", "gray values x 1e-300", ib.Hits);
  }
  {
    vtkNew<vtkAttributedObjectTable> table;
    vtkNew<avol::vtktest::ErrorObserver> errors;
    table->AddObserver(vtkCommand::ErrorEvent, errors);
    table->SetObject(1, "sphere", 100, 255, 1, 0.8, 0.6);
    const double nan = std::nan("");
    EXPECT(table->SetObject(2, "nan colour", 0, 1, nan, 0, 0) < 0 && !table->HasLabel(2), "a NaN colour refused");
    EXPECT(table->SetManualObject(3, "negative colour", -0.5, 0, 0) < 0 && !table->HasLabel(3),
      "a negative colour refused");
    double before[4], after[4], rgb[3];
    table->GetMaterial(1, before);
    table->SetMaterial(1, nan, 0.9, 0.2, 10);
    table->SetMaterial(1, 0.1, -0.9, 0.2, 10);
    table->SetMaterial(1, 0.1, 0.9, 0.2, std::numeric_limits<double>::infinity());
    table->GetMaterial(1, after);
    EXPECT(std::equal(before, before + 4, after), "NaN, negative and infinite materials refused");
    table->SetColor(1, 0.2, nan, 0.2);
    table->GetColor(1, rgb);
    EXPECT(rgb[0] == 1 && rgb[1] == 0.8 && rgb[2] == 0.6, "a NaN colour change refused");
    const double orthonormal[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }, parallel[9] = { 1, 0, 0, 1, 0, 0, 0, 0, 1 };
    const double centre[3] = { 100, 50, 50 }, radii[3] = { 10, 10, 10 };
    table->SetColorEllipsoid(1, centre, radii, parallel);
    EXPECT(!table->GetColorClassified(1), "a colour ellipsoid with parallel axes refused");
    table->SetColorEllipsoid(1, centre, radii, orthonormal);
    EXPECT(table->GetColorClassified(1), "an orthonormal colour ellipsoid accepted");
    EXPECT(errors->Errors == 7, "one error for each refusal (%d)", errors->Errors);
    std::printf("%-48s refused with %d errors\n", "NaN or negative colours and materials", errors->Errors);
  }

  // Determinism: bit-identical images for 1, 2 and 8 threads, and between runs; with every
  // effect of the effects issue that changes the per-pixel work (shadows, transparency).
  {
    vtkNew<vtkShortArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(40, 40, 40, 13.1, gray, labels, -1000, 1000);
    Renderer r;
    r.Table->SetObject(1, "sphere", 0, 1000, 1, 0.8, 0.6);
    r.Table->SetOpacity(1, 0.6);
    r.Mapper->SetInputDataObject(v.Image);
    r.Mapper->ShadowsOn();
    r.Look(v.Image, false);
    std::vector<std::string> images;
    for (int threads : { 1, 2, 8, 2, 1 })
    {
      r.Mapper->SetNumberOfThreads(threads);
      const Result res = RenderAndCheck(r, "threads " + std::to_string(threads), 96, &v);
      EXPECT(res.Rendered && res.Hits > 500, "threads %d: renders (%d hits)", threads, res.Hits);
      // The limit holds (a VTK 9.1 TBB LocalScope alone lost it after one frame).
      EXPECT(r.Mapper->GetLastNumberOfThreads() >= 1 && r.Mapper->GetLastNumberOfThreads() <= threads,
        "threads %d: %d threads rendered", threads, r.Mapper->GetLastNumberOfThreads());
      images.push_back(ImageBytes(res.Image));
    }
    // The same output image passed again (its arrays are reused, not reallocated), after a
    // frame of another scene wrote other values into them: the same bytes as a fresh image.
    vtkNew<vtkImageData> reused;
    r.Table->SetOpacity(1, 1.0);
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 96, 96, reused) == 1, "a frame into the reused image");
    r.Table->SetOpacity(1, 0.6);
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 96, 96, reused) == 1, "a second frame into it");
    images.push_back(ImageBytes(reused));
    for (std::size_t i = 1; i < images.size(); ++i)
      EXPECT(images[i] == images[0], "run %zu differs from the single-threaded image", i);
    // A caller that keeps a frame (a ShallowCopy, or an array of it) keeps it: the next frame
    // into the same image writes new arrays, as vtkImageData::AllocateScalars would.
    {
      vtkNew<vtkImageData> kept;
      kept->ShallowCopy(reused);
      vtkSmartPointer<vtkDataArray> depth = reused->GetPointData()->GetArray("Depth");
      r.Table->SetOpacity(1, 1.0);
      EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 96, 96, reused) == 1, "a frame of another scene");
      EXPECT(ImageBytes(kept) == images[0], "a shallow copy of the last frame is unchanged by the next");
      EXPECT(reused->GetPointData()->GetArray("Depth") != depth.Get(), "the next frame's depth is a new array");
      EXPECT(ImageBytes(reused) != images[0], "the next frame is the other scene");
      r.Table->SetOpacity(1, 0.6);
      // Held by nobody else, the arrays are written again, not allocated anew.
      vtkDataArray* own = reused->GetPointData()->GetArray("Depth");
      EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 96, 96, reused) == 1, "a frame into the image again");
      EXPECT(reused->GetPointData()->GetArray("Depth") == own, "arrays nobody else holds are reused");
      EXPECT(ImageBytes(reused) == images[0], "and the frame is right");
    }
    std::printf("%-48s %zu runs bit-identical (the last into a reused output image)\n", "threads 1, 2, 8, 2, 1",
      images.size());
  }

  // Progress and abort. A frame sends StartEvent, ProgressEvents rising to 1, EndEvent. An
  // observer that sets AbortExecute at the first progress event stops the frame: RenderToImage
  // returns 0 and leaves the output empty, without an error (the user asked for it). The next
  // frame starts afresh (the flag is reset, as VTK's pipeline resets it) and renders the same
  // image as before.
  {
    vtkNew<vtkShortArray> gray;
    vtkNew<vtkUnsignedCharArray> labels;
    Volume v(40, 40, 40, 13.1, gray, labels, -1000, 1000);
    Renderer r;
    r.Show(v.Image, 0, 1000, false);
    avol::vtktest::FrameEvents log(r.Mapper);
    const int size = 512; // 256 tiles of 32^2: progress in 4 batches
    auto bytesOf = [](vtkImageData* image) {
      vtkDataArray* c = image->GetPointData()->GetArray("Color");
      return c ? std::string(static_cast<const char*>(c->GetVoidPointer(0)), std::size_t(c->GetNumberOfValues()))
               : std::string();
    };
    vtkNew<vtkImageData> full;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, full) == 1, "the full frame renders");
    EXPECT(log.Starts == 1 && log.Ends == 1, "one StartEvent and one EndEvent (%d, %d)", log.Starts, log.Ends);
    EXPECT(log.Rising(3), "%zu progress events rising to 1 (last %g)", log.Progress.size(),
      log.Progress.empty() ? -1.0 : log.Progress.back());
    const int errors = r.Errors->Errors;
    const std::size_t events = log.Progress.size();
    log.Clear();
    log.Abort = true;
    vtkNew<vtkImageData> stopped;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, stopped) == 0, "an aborted frame returns 0");
    EXPECT(stopped->GetNumberOfPoints() == 0 && !stopped->GetPointData()->GetArray("Color"),
      "an aborted frame leaves the output empty (%lld points)", static_cast<long long>(stopped->GetNumberOfPoints()));
    EXPECT(log.Progress.size() == 1 && log.Progress[0] < 1.0, "it stops at the first check (%zu events)",
      log.Progress.size());
    EXPECT(r.Errors->Errors == errors, "an abort is not an error");
    log.Abort = false;
    vtkNew<vtkImageData> again;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, again) == 1, "the next frame renders in full");
    EXPECT(bytesOf(again) == bytesOf(full) && !bytesOf(full).empty(), "the next frame is the full frame's image");
    // A frame whose only report is its last (1.0: a small image, one batch) is complete when
    // the abort comes: it is kept (it was thrown away).
    vtkNew<vtkImageData> small, late;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, small) == 1, "a small frame renders");
    log.Clear();
    log.Abort = true;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 32, 32, late) == 1 && log.Progress.size() == 1 &&
        log.Progress[0] == 1.0,
      "an abort at the last progress event (1.0) keeps the complete frame (%zu events)", log.Progress.size());
    EXPECT(bytesOf(late) == bytesOf(small) && !bytesOf(small).empty(), "the kept frame is the frame");
    // A slow frame of one batch (64 tiles; a sample distance of 1/500 voxel, no skipping: 1.5 s
    // of work on two threads) still reports progress while it runs and stops at the first check.
    r.Mapper->AutoAdjustSampleDistancesOff();
    r.Mapper->SetSampleDistance(1.0 / 500);
    r.Mapper->EmptySpaceSkippingOff();
    log.Clear();
    log.Abort = true;
    vtkNew<vtkImageData> slow;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, 256, 256, slow) == 0, "an aborted slow frame returns 0");
    EXPECT(log.Progress.size() == 1 && log.Progress[0] < 1.0,
      "a slow frame of one batch stops at its first progress event (%zu events, at %g)", log.Progress.size(),
      log.Progress.empty() ? -1.0 : log.Progress[0]);
    r.Mapper->AutoAdjustSampleDistancesOn();
    r.Mapper->EmptySpaceSkippingOn();
    // After a change of the data, the frame first reads the changed arrays (their ranges) and
    // rebuilds the macro-cells and the objects' gray ranges, which report the first half of
    // its progress (below 0.5; the arrays up to 0.1; the rays then report from 0.5 on) within
    // the same StartEvent and EndEvent. An abort there stops the rebuild: 0, an empty output,
    // no error; the next frame goes on and renders the image. The rebuild's reports come from
    // the calling thread, after its pieces; with a backend whose calling thread only waits for
    // its workers (VTK's STDThread), every 20 ms while they run and when they end.
    auto reportsBelow = [&log](double limit) {
      return long(std::count_if(log.Progress.begin(), log.Progress.end(), [limit](double f) { return f < limit; }));
    };
    const int builds = r.Mapper->GetNumberOfDataBuilds();
    v.Image->Modified();
    log.Clear();
    vtkNew<vtkImageData> rebuilt;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, rebuilt) == 1, "the frame after a data change renders");
    const long rebuilding = reportsBelow(0.5);
    // (the first report comes before the scan is counted as a build: from the arrays)
    EXPECT(log.Rising(3) && reportsBelow(0.1 + 1e-12) >= 1 && log.BuildsAt[0] == builds &&
        long(log.Progress.size()) > rebuilding,
      "the rebuild reports the first half of the progress, the arrays first (%ld of %zu events)", rebuilding,
      log.Progress.size());
    EXPECT(log.Starts == 1 && log.Ends == 1, "one StartEvent and one EndEvent with the rebuild (%d, %d)", log.Starts,
      log.Ends);
    EXPECT(bytesOf(rebuilt) == bytesOf(full), "and the image is the same");
    // Stopped at the rebuild's first report, in the arrays.
    v.Image->Modified();
    log.Clear();
    log.Abort = true;
    vtkNew<vtkImageData> cut, resumed;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, cut) == 0, "a frame aborted in its rebuild returns 0");
    EXPECT(log.Progress.size() == 1 && log.Progress[0] <= 0.1 && log.BuildsAt[0] == builds + 1 &&
        cut->GetNumberOfPoints() == 0,
      "it stops at the rebuild's first report, in the arrays, the output empty (%zu events)", log.Progress.size());
    EXPECT(log.Starts == 1 && log.Ends == 1 && r.Errors->Errors == errors, "its events paired, no error");
    EXPECT(r.Mapper->GetNumberOfDataBuilds() == builds + 1, "nothing was built");
    log.Clear();
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, resumed) == 1 &&
        r.Mapper->GetNumberOfDataBuilds() == builds + 2 && reportsBelow(0.1 + 1e-12) >= 1,
      "the next frame reads the arrays again, rebuilds and renders");
    EXPECT(bytesOf(resumed) == bytesOf(full), "the image after an aborted rebuild is the same");
    // With one thread every piece reports; each array here is one piece (below 2^21 values).
    // The arrays' ranges report 0.025 and 0.075 (the gray values', the labels'), the scan of
    // the two arrays 0.22 and 0.34, the activation of the macro-cells 0.36, 0.368, 0.376 and
    // 0.38 (the cells' activity, the leaps' two passes, the boxes), the gray ranges 0.5.
    r.Mapper->SetNumberOfThreads(1);
    auto exactly = [&log](std::initializer_list<double> expected) {
      bool same = log.Progress.size() == expected.size();
      std::size_t k = 0;
      for (double e : expected)
        same = same && std::fabs(log.Progress[k++] - e) < 1e-12;
      return same;
    };
    // Stopped in the scan: the next frame scans again, without reading the arrays again.
    v.Image->Modified();
    log.Clear();
    log.Abort = true;
    log.AbortFrom = 0.101;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, cut) == 0 && exactly({ 0.025, 0.075, 0.22 }),
      "a frame aborted in the scan returns 0 (%zu events, the last %g)", log.Progress.size(),
      log.Progress.empty() ? -1.0 : log.Progress.back());
    EXPECT(r.Mapper->GetNumberOfDataBuilds() == builds + 2, "the aborted scan is not counted as a build");
    log.Clear();
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, resumed) == 1 &&
        r.Mapper->GetNumberOfDataBuilds() == builds + 3 && reportsBelow(0.1 + 1e-12) == 0 &&
        log.Progress.size() >= 3 && std::fabs(log.Progress[0] - 0.22) < 1e-12 && bytesOf(resumed) == bytesOf(full),
      "the next frame scans again (from 0.22), not the arrays, and renders the same image");
    // Stopped in the activation, or in the objects' gray ranges: the next frame keeps the
    // scan, activates the cells again and makes the gray ranges again (without a change of the
    // data, the activation is the first quarter of the rebuild: 0.15, 0.17, 0.19, 0.2; the gray
    // ranges 0.5), and renders the same image.
    const std::pair<double, std::vector<double>> stops[2] = {
      { 0.341, { 0.025, 0.075, 0.22, 0.34, 0.36 } },
      { 0.381, { 0.025, 0.075, 0.22, 0.34, 0.36, 0.368, 0.376, 0.38, 0.5 } },
    };
    const char* where[2] = { "the activation", "the gray ranges" };
    for (int k = 0; k < 2; ++k)
    {
      v.Image->Modified();
      log.Clear();
      log.Abort = true;
      log.AbortFrom = stops[k].first;
      const std::vector<double>& expected = stops[k].second;
      EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, cut) == 0 &&
          log.Progress.size() == expected.size() &&
          std::equal(expected.begin(), expected.end(), log.Progress.begin(),
            [](double e, double got) { return std::fabs(got - e) < 1e-12; }),
        "a frame aborted in %s returns 0 (%zu events, the last %g)", where[k], log.Progress.size(),
        log.Progress.empty() ? -1.0 : log.Progress.back());
      EXPECT(r.Mapper->GetNumberOfDataBuilds() == builds + 4 + k, "(the scan before was complete)");
      log.Clear();
      EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, resumed) == 1 &&
          r.Mapper->GetNumberOfDataBuilds() == builds + 4 + k && log.Progress.size() >= 5 &&
          std::fabs(log.Progress[0] - 0.15) < 1e-12 && std::fabs(log.Progress[3] - 0.2) < 1e-12 &&
          std::fabs(log.Progress[4] - 0.5) < 1e-12 && bytesOf(resumed) == bytesOf(full),
        "after a stop in %s the next frame keeps the scan, activates the cells and makes the gray ranges "
        "again, and renders the same image",
        where[k]);
    }
    // A change of the table alone (here a hidden object shown again: the gray ranges stay)
    // reports the activation as the whole rebuild: 0.3, 0.38, 0.46, 0.5. Stopped there, the
    // next frame activates the cells again and renders the image of the table.
    r.Table->SetVisibility(1, false);
    vtkNew<vtkImageData> hidden;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, hidden) == 1 && bytesOf(hidden) != bytesOf(full),
      "a frame with an object hidden");
    r.Table->SetVisibility(1, true);
    log.Clear();
    log.Abort = true;
    log.AbortFrom = 0.31;
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, cut) == 0 && exactly({ 0.3, 0.38 }),
      "a frame aborted in the activation after a change of the table returns 0 (%zu events, the last %g)",
      log.Progress.size(), log.Progress.empty() ? -1.0 : log.Progress.back());
    log.Clear();
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, resumed) == 1 && log.Progress.size() >= 5 &&
        std::fabs(log.Progress[0] - 0.3) < 1e-12 && std::fabs(log.Progress[3] - 0.5) < 1e-12 &&
        bytesOf(resumed) == bytesOf(full),
      "the next frame activates the cells again and renders the image of the table shown again");
    // An exception of a progress observer in the activation (its first report, 0.36) or in the
    // gray ranges (0.5) after a change of the data: out of the frame, and the next frame, on
    // the same data, makes the table's part again and renders the same image.
    for (const std::pair<double, double>& at : { std::make_pair(0.355, 0.365), std::make_pair(0.49, 0.51) })
    {
      const char* in = at.first < 0.38 ? "the activation" : "the gray ranges";
      v.Image->Modified();
      EXPECT(ThrowsOutOfFrame(r, size, at.first, at.second), "an exception of a progress observer in %s comes out", in);
      log.Clear();
      EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, resumed) == 1 && bytesOf(resumed) == bytesOf(full) &&
          !log.Progress.empty() && std::fabs(log.Progress[0] - 0.15) < 1e-12,
        "after an exception in %s the next frame activates the cells again (first report %g, not 0.15) and "
        "renders the same image",
        in, log.Progress.empty() ? -1.0 : log.Progress[0]);
    }
    // The same in the gray ranges of a table whose labels changed (an object of a label the data
    // lacks: activation 0.15 to 0.2, the ranges 0.5); the table before then renders its image.
    // (Half-made ranges change only tolerances, not this image: the core test
    // Sphere.TheTablesPartStoppedOrThrownIsMadeAgain checks the ranges themselves.)
    r.Table->SetObject(2, "absent", 0, 1000, 0.2, 0.4, 0.9);
    EXPECT(ThrowsOutOfFrame(r, size, 0.49, 0.51),
      "an exception of a progress observer in the gray ranges of a changed table comes out");
    r.Table->RemoveObject(2);
    EXPECT(r.Mapper->RenderToImage(r.Ren, r.Prop, size, size, resumed) == 1 && bytesOf(resumed) == bytesOf(full),
      "the table before renders its image again after the exception");
    r.Mapper->SetNumberOfThreads(0);
    std::printf("%-48s %zu progress events; aborted after the first; a rebuild reports %ld\n", "progress and abort",
      events, rebuilding);
  }

  if (Failures)
  {
    std::printf("%d failures\n", Failures);
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
