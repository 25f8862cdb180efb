// attributedvolume-accuracy-benchmark: what accuracy costs in time.
//
// Renders the phantoms of Testing/ACCURACY.md (partial-volume spheres R = 4..32, an oblique plane, a
// torus, a thin helix as partial-volume and as manual segmentation, nested shells with touching
// and with gap ranges) in a magnified view (several pixels per voxel, paper fig. 8/9) and at
// about one pixel per voxel, plus the Colin27 head (time and picture only), with every setting
// of vtkAttributedVolumeMapper and with VTK's own routes in the same run and at the same image
// size: vtkFixedPointVolumeRayCastMapper with a step opacity, vtkGPUVolumeRayCastMapper in
// label-map mode, the 3D Slicer surface route (discrete flying edges, windowed sinc, normals)
// and flying edges on the gray volume. Each row is measured against the phantom's exact ground
// truth with the shared metrics of Testing/Common/avolAccuracy.h.
//
// Writes into the output folder: accuracy-time.md (the tables), accuracy-time.csv (one line per
// scene, view and setting, read by plot.py) and side-by-side pictures (classical |
// reclassified | peers). Frame times: median of the timed frames, the rows of a view
// interleaved frame by frame so that a change of the machine's load affects them alike.
//
//   attributedvolume-accuracy-benchmark [--smoke] [--output DIR] [--frames N] [--no-peers]
//                                       [--no-head] [--only SUBSTRING]
//
// --smoke: seconds; the R = 16 sphere only, 128^2; exits non-zero unless the best
// reclassification setting has RMS <= 0.05 voxel, the classical voxel DDA is at least 5x worse
// and every row has numbers (or, for a VTK peer, a reason why not). Never a time bound.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAnalyticPhantomSourceInternals.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkActor.h"
#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkDirectory.h"
#include "vtkDiscreteFlyingEdges3D.h"
#include "vtkFixedPointVolumeRayCastMapper.h"
#include "vtkFloatArray.h"
#include "vtkFlyingEdges3D.h"
#include "vtkGPUVolumeRayCastMapper.h"
#include "vtkImageData.h"
#include "vtkLookupTable.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataNormals.h"
#include "vtkPropCollection.h"
#include "vtkProperty.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVersion.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"
#include "vtkWindowedSincPolyDataFilter.h"

#include "avolScenes.h"
#include "avolTiming.h"
#include "avolVTKTestUtilities.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <functional>
#include <limits>
#include <memory>
#include <sstream>
#include <string>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace
{
using avol::timing::Clock;
using avol::timing::Median;
using avol::timing::Ms;
const double NaN = std::numeric_limits<double>::quiet_NaN();

// ---- Stage times (paper §3.3) ----------------------------------------------------------------
// The mapper's sampled stage timing (StageTiming, one ray in 16), measured in one extra frame
// after the timed ones so that the profiling does not enter the frame times.
constexpr bool kHaveStages = true;
constexpr int kStages = vtkAttributedVolumeMapper::NUMBER_OF_STAGES;
const char* const kStageNames[kStages] = { "traversal", "attributes", "interpolation", "gradient",
  "surface", "shading", "shadows" };

void AddStageTimes(vtkAttributedVolumeMapper* m, std::array<double, kStages>& sum)
{
  for (int s = 0; s < kStages; ++s)
  {
    sum[s] += std::max(0.0, m->GetLastStageTime(s));
  }
}

// ---- What one rendering gave, pixel by pixel (bottom row first) -------------------------------
struct Image
{
  int W = 0, H = 0;
  std::vector<double> Position;   // 3 per pixel, world; empty: the renderer gives no depth
  std::vector<float> Normal;      // 3 per pixel; empty: none
  std::vector<int> Label;         // 0: miss
  std::vector<unsigned char> Rgb; // 3 per pixel, over black
};

// ---- Exact truth per pixel (for the image-based lower bound of the normal error and the
// coverage of renderers without depth) ---------------------------------------------------------
struct Truth
{
  std::vector<char> Hit;
  std::vector<int> Label;
  std::vector<glm::dvec3> Normal;
  int TrueHits = 0;
  glm::dvec3 ToLight{ 0, 0, 1 }; // the headlight: from the focal point toward the camera
};

Truth ComputeTruth(const avol::phantom::Scene& scene, const avol::accuracy::Camera& cam,
  const std::function<bool(int)>& visible, glm::dvec3 toLight)
{
  Truth t;
  const std::size_t n = std::size_t(cam.Width) * cam.Height;
  t.Hit.assign(n, 0);
  t.Label.assign(n, 0);
  t.Normal.assign(n, glm::dvec3(0));
  t.ToLight = toLight;
  vtkSMPTools::For(0, cam.Height, [&](vtkIdType j0, vtkIdType j1) {
    for (vtkIdType j = j0; j < j1; ++j)
    {
      for (int i = 0; i < cam.Width; ++i)
      {
        glm::dvec3 o, d;
        double len;
        cam.Ray(i, int(j), o, d, len);
        avol::phantom::Hit h;
        const std::size_t p = std::size_t(j) * cam.Width + i;
        if (scene.FirstHit(o, d, 0.0, len, visible, h))
        {
          t.Hit[p] = 1;
          t.Label[p] = h.label;
          t.Normal[p] = h.normal;
        }
      }
    }
  });
  for (char h : t.Hit)
  {
    t.TrueHits += h;
  }
  return t;
}

/// Coverage error (%) of Testing/ACCURACY.md for renderers that give no depth (hit/miss and label only).
double CoverageFromTruth(const Truth& t, const Image& img)
{
  int errors = 0;
  for (std::size_t p = 0; p < t.Hit.size(); ++p)
  {
    errors += (t.Hit[p] != 0) != (img.Label[p] != 0) || (t.Hit[p] && t.Label[p] != img.Label[p]);
  }
  return t.TrueHits ? 100.0 * errors / t.TrueHits : 0.0;
}

/// Lower bound of the normal error from a diffuse-only white headlight image: the intensity is
/// cos(theta) of the angle between the normal and the light, so |theta_rendered - theta_true| is
/// a lower bound of the angle between the rendered and the true normal (Testing/ACCURACY.md). 8-bit
/// intensities put a floor of about 0.2 degrees under it.
void NormalLowerBound(const Truth& t, const Image& img, double& mean, double& p95)
{
  std::vector<double> err;
  for (std::size_t p = 0; p < t.Hit.size(); ++p)
  {
    if (!t.Hit[p] || img.Label[p] != t.Label[p])
    {
      continue;
    }
    const double c = std::min(1.0, std::max(0.0, img.Rgb[3 * p] / 255.0));
    const double ct = std::min(1.0, std::max(0.0, glm::dot(t.Normal[p], t.ToLight)));
    err.push_back(std::fabs(std::acos(c) - std::acos(ct)) * 180.0 / glm::pi<double>());
  }
  mean = p95 = NaN;
  if (!err.empty())
  {
    double s = 0;
    for (double e : err)
    {
      s += e;
    }
    mean = s / err.size();
    p95 = avol::accuracy::Percentile(err, 0.95);
  }
}

/// Testing/ACCURACY.md's metrics of an image with depth (avol::accuracy::Measure). Without normals the
/// normal figures of the report are meaningless (the light direction is passed instead).
avol::accuracy::Report MeasureImage(const avol::phantom::Scene& scene,
  const avol::accuracy::Camera& cam, const Image& img, double voxel,
  const std::function<bool(int)>& visible, glm::dvec3 toLight)
{
  avol::accuracy::Rendered r;
  r.Width = img.W;
  r.Height = img.H;
  r.Position = img.Position.data();
  r.Label = img.Label.data();
  std::vector<float> dummy;
  if (img.Normal.empty())
  {
    dummy.resize(3 * std::size_t(img.W) * img.H);
    for (std::size_t p = 0; p < dummy.size() / 3; ++p)
    {
      for (int k = 0; k < 3; ++k)
      {
        dummy[3 * p + k] = float(toLight[k]);
      }
    }
    r.Normal = dummy.data();
  }
  else
  {
    r.Normal = img.Normal.data();
  }
  return avol::accuracy::Measure(scene, cam, r, voxel, visible);
}

/// Position and normal error at the vertices of a mesh against the exact surface of `label`
/// (what Testing/ACCURACY.md's table gives for the mesh routes). The orientation of the mesh's normals
/// is taken as a whole (flipped if most point inward).
avol::accuracy::Report MeasureVertices(
  const avol::phantom::Scene& scene, vtkPolyData* mesh, int label, double voxel)
{
  avol::accuracy::Report r;
  const vtkIdType n = mesh->GetNumberOfPoints();
  vtkDataArray* normals = mesh->GetPointData()->GetNormals();
  if (n == 0)
  {
    return r;
  }
  std::vector<double> pos(n), dots(n);
  vtkSMPTools::For(0, n, [&](vtkIdType b, vtkIdType e) {
    for (vtkIdType i = b; i < e; ++i)
    {
      double x[3];
      mesh->GetPoint(i, x);
      const glm::dvec3 p(x[0], x[1], x[2]);
      pos[i] = std::fabs(scene.SignedDistance(p, label)) / voxel;
      if (normals)
      {
        double m[3];
        normals->GetTuple(i, m);
        dots[i] = glm::dot(glm::normalize(glm::dvec3(m[0], m[1], m[2])), scene.Normal(p, label));
      }
    }
  });
  double s2 = 0;
  for (double p : pos)
  {
    s2 += p * p;
  }
  r.Hits = int(n);
  r.PositionRms = std::sqrt(s2 / n);
  r.PositionMax = *std::max_element(pos.begin(), pos.end());
  r.PositionP95 = avol::accuracy::Percentile(pos, 0.95);
  if (normals)
  {
    double sd = 0;
    for (double d : dots)
    {
      sd += d;
    }
    const double sign = sd < 0 ? -1.0 : 1.0;
    std::vector<double> ang(n);
    double sa = 0;
    for (vtkIdType i = 0; i < n; ++i)
    {
      ang[i] = std::acos(std::min(1.0, std::max(-1.0, sign * dots[i]))) * 180.0 / glm::pi<double>();
      sa += ang[i];
    }
    r.NormalMean = sa / n;
    r.NormalP95 = avol::accuracy::Percentile(ang, 0.95);
  }
  else
  {
    r.NormalMean = r.NormalP95 = NaN;
  }
  return r;
}

// ---- Settings (rows) ------------------------------------------------------------------------
enum class Kind
{
  Mapper,
  FixedPoint,
  GPU,
  SlicerMesh,
  GrayMesh,
  RawDiscreteMesh
};

struct Row
{
  std::string Name;
  std::string Group; // classical, locator, interpolation, gradient, sample distance, attribute, peer
  Kind What = Kind::Mapper;
  std::function<void(vtkAttributedVolumeMapper*, double voxel)> Apply;
  bool ManualOnly = false; // rows of the attribute interpolation of manual objects
};

/// The reference setting every mapper row varies one thing of: reclassification, trilinear
/// values, bisection to 1e-3, B-spline gradient, 0.5 voxel between samples.
void Base(vtkAttributedVolumeMapper* m, double voxel)
{
  m->SetRenderModeToReclassify();
  m->SetInterpolationToTrilinear();
  m->SetSurfaceLocatorToBisection();
  m->SetSurfaceTolerance(1e-3);
  m->SetMaximumRefinementSteps(30);
  m->SetGradientMethod(vtkAttributedVolumeMapper::GRADIENT_BSPLINE);
  m->SetAttributeInterpolationToTrilinear();
  m->AutoAdjustSampleDistancesOff();
  m->SetSampleDistance(0.5 * voxel);
}

std::vector<Row> MakeRows()
{
  using M = vtkAttributedVolumeMapper;
  std::vector<Row> rows;
  auto add = [&rows](const std::string& name, const std::string& group,
               std::function<void(M*, double)> change, bool manualOnly = false) {
    Row r;
    r.Name = name;
    r.Group = group;
    r.ManualOnly = manualOnly;
    r.Apply = [change](M* m, double voxel) {
      Base(m, voxel);
      if (change)
      {
        change(m, voxel);
      }
    };
    rows.push_back(r);
  };
  add("classical voxel DDA", "classical", [](M* m, double) { m->SetRenderModeToVoxelDDA(); });
  add("point sampling, nearest label", "classical",
    [](M* m, double) { m->SetRenderModeToPointNearest(); });
  add("reclass., locator none", "locator", [](M* m, double) { m->SetSurfaceLocatorToNone(); });
  add("reclass., linear", "locator", [](M* m, double) { m->SetSurfaceLocatorToLinear(); });
  for (double eps : { 1e-1, 1e-2, 1e-3, 1e-4 })
  {
    char name[64];
    std::snprintf(name, sizeof(name), "reclass., bisection %.0e%s", eps, eps == 1e-3 ? " (base)" : "");
    add(name, "locator", [eps](M* m, double) { m->SetSurfaceTolerance(eps); });
  }
  add("reclass., Illinois 1e-3", "locator", [](M* m, double) { m->SetSurfaceLocatorToIllinois(); });
  add("reclass., Illinois 1e-4", "locator", [](M* m, double) {
    m->SetSurfaceLocatorToIllinois();
    m->SetSurfaceTolerance(1e-4);
  });
  add("cubic B-spline values", "interpolation",
    [](M* m, double) { m->SetInterpolationToCubicBSpline(); });
  add("cubic B-spline, Illinois 1e-4", "interpolation", [](M* m, double) {
    m->SetInterpolationToCubicBSpline();
    m->SetSurfaceLocatorToIllinois();
    m->SetSurfaceTolerance(1e-4);
  });
  add("gradient analytic", "gradient",
    [](M* m, double) { m->SetGradientMethod(M::GRADIENT_ANALYTIC); });
  add("gradient central differences", "gradient",
    [](M* m, double) { m->SetGradientMethod(M::GRADIENT_CENTRAL_DIFFERENCES); });
  for (double d : { 2.0, 1.0, 0.25 })
  {
    char name[64];
    std::snprintf(name, sizeof(name), "sample distance %g voxel", d);
    add(name, "sample distance", [d](M* m, double voxel) { m->SetSampleDistance(d * voxel); });
  }
  // Attribute interpolation of manual objects (paper §2.5): the paper's 2^3 trilinear indicator
  // and its suggested 4^3 cubic B-spline indicator.
  add("attribute: 2^3 trilinear indicator", "attribute", nullptr, true);
  add("attribute: 4^3 B-spline indicator", "attribute",
    [](M* m, double) { m->SetAttributeInterpolationToCubicBSpline(); }, true);

  auto peer = [&rows](const std::string& name, Kind k) {
    Row r;
    r.Name = name;
    r.Group = "peer";
    r.What = k;
    rows.push_back(r);
  };
  peer("VTK FixedPoint ray cast, step TF", Kind::FixedPoint);
  peer("VTK GPU ray cast, label map", Kind::GPU);
  peer("Slicer: discrete FE + sinc(20, 0.01) + normals", Kind::SlicerMesh);
  peer("flying edges on gray at threshold", Kind::GrayMesh);
  peer("discrete FE, no smoothing", Kind::RawDiscreteMesh);
  return rows;
}

// ---- Results ------------------------------------------------------------------------------------
struct Result
{
  std::string Scene, View, Row, Group;
  int W = 0, H = 0;
  double PixelsPerVoxel = NaN;
  double FrameMs = NaN, Ratio = NaN, ExtractMs = NaN;
  double PosRms = NaN, PosP95 = NaN, PosMax = NaN, NormalMean = NaN, NormalP95 = NaN;
  double LbMean = NaN, LbP95 = NaN, Coverage = NaN, Jitter = NaN;
  bool AtVertices = false;
  bool HasStages = false;
  std::array<double, kStages> StagePercent{};
  bool Available = true;
  std::string Note;
};

// ---- The OpenGL side (VTK peers) -------------------------------------------------------------
/// One offscreen render window shared by the peers (one prop visible at a time). Background
/// blue: the FixedPoint mapper gives no depth, its hits are the grey pixels.
struct GL
{
  vtkNew<vtkRenderWindow> Window;
  vtkNew<vtkRenderer> Renderer;
  std::string Problem; // why there is no OpenGL (empty: there is)
  std::string RendererString;

  GL()
  {
    if (!std::getenv("DISPLAY"))
    {
      this->Problem = "no X display (run under xvfb-run -a)";
      return;
    }
    this->Window->SetOffScreenRendering(1);
    this->Window->SetMultiSamples(0);
    this->Window->AddRenderer(this->Renderer);
    this->Renderer->SetBackground(0, 0, 1);
    this->Window->SetSize(64, 64);
    this->Window->Render();
    const char* caps = this->Window->ReportCapabilities();
    if (caps)
    {
      std::istringstream in(caps);
      std::string line;
      while (std::getline(in, line))
      {
        if (line.find("OpenGL renderer string:") != std::string::npos)
        {
          this->RendererString = line.substr(line.find(':') + 1);
          while (!this->RendererString.empty() && this->RendererString[0] == ' ')
          {
            this->RendererString.erase(0, 1);
          }
        }
      }
    }
  }
  bool Ok() const { return this->Problem.empty(); }

  void Show(vtkProp* prop)
  {
    vtkPropCollection* props = this->Renderer->GetViewProps();
    vtkCollectionSimpleIterator it;
    props->InitTraversal(it);
    while (vtkProp* p = props->GetNextProp(it))
    {
      p->SetVisibility(p == prop);
    }
  }

  /// Renders with a copy of `cam` at w x h; returns the frame time (render + glFinish), ms.
  double Render(vtkCamera* cam, int w, int h)
  {
    if (this->Window->GetSize()[0] != w || this->Window->GetSize()[1] != h)
    {
      this->Window->SetSize(w, h);
    }
    this->Renderer->GetActiveCamera()->DeepCopy(cam);
    const Clock::time_point t0 = Clock::now();
    this->Window->Render();
    this->Window->WaitForCompletion();
    return Ms(t0, Clock::now());
  }

  void ReadRgba(int w, int h, std::vector<unsigned char>& rgba)
  {
    vtkNew<vtkUnsignedCharArray> a;
    this->Window->GetRGBACharPixelData(0, 0, w - 1, h - 1, 0, a);
    rgba.assign(a->GetPointer(0), a->GetPointer(0) + 4 * std::size_t(w) * h);
  }

  void ReadDepth(int w, int h, std::vector<float>& z)
  {
    vtkNew<vtkFloatArray> a;
    this->Window->GetZbufferData(0, 0, w - 1, h - 1, a);
    z.assign(a->GetPointer(0), a->GetPointer(0) + std::size_t(w) * h);
  }
};

/// World positions from window depths (1 = none) through the camera's pixel rays.
void Unproject(const avol::accuracy::Camera& cam, const float* depth, Image& img)
{
  img.Position.assign(3 * std::size_t(img.W) * img.H, 0.0);
  for (int j = 0; j < img.H; ++j)
  {
    for (int i = 0; i < img.W; ++i)
    {
      const std::size_t p = std::size_t(j) * img.W + i;
      if (depth[p] >= 1.f)
      {
        continue;
      }
      const double x = 2.0 * (i + 0.5) / img.W - 1.0, y = 2.0 * (j + 0.5) / img.H - 1.0;
      const glm::dvec4 h = cam.NdcToWorld * glm::dvec4(x, y, 2.0 * depth[p] - 1.0, 1.0);
      for (int k = 0; k < 3; ++k)
      {
        img.Position[3 * p + k] = h[k] / h.w;
      }
    }
  }
}

vtkSmartPointer<vtkPiecewiseFunction> Step(double threshold, double lo, double hi)
{
  auto f = vtkSmartPointer<vtkPiecewiseFunction>::New();
  const double eps = 1e-4 * std::max(hi - lo, 1.0);
  f->AddPoint(std::min(lo, threshold - 2 * eps), 0.0);
  f->AddPoint(threshold - eps, 0.0);
  f->AddPoint(threshold, 1.0);
  f->AddPoint(std::max(hi, threshold + eps), 1.0);
  return f;
}

vtkSmartPointer<vtkColorTransferFunction> Flat(double r, double g, double b, double lo, double hi)
{
  auto c = vtkSmartPointer<vtkColorTransferFunction>::New();
  c->AddRGBPoint(lo, r, g, b);
  c->AddRGBPoint(hi, r, g, b);
  return c;
}

/// The material every renderer uses in the measured views: white, diffuse only (the image is
/// then cos(theta) to the headlight).
const double kAmbient = 0.0, kDiffuse = 1.0;

/// What the VTK peers need of a scene.
struct PeerInput
{
  vtkSmartPointer<vtkImageData> Gray;    // scalars for the ray casters and flying edges
  vtkSmartPointer<vtkImageData> Labels;  // unsigned char label map (scalars)
  double Threshold = 0;                  // step of the opacity / iso-value on Gray
  std::vector<int> VisibleLabels;        // drawn labels (label-map TFs, discrete FE)
  std::function<void(int, double[3])> Color; // per label
  vtkSmartPointer<vtkMatrix4x4> UserMatrix;   // of the volume / actors (nullptr: identity)
  bool GrayMeshAvailable = true;
  std::string GrayMeshProblem;
  double Voxel = 1;
  double Ambient = kAmbient, Diffuse = kDiffuse;
};

struct Mesh
{
  vtkSmartPointer<vtkPolyData> Data;
  double ExtractMs = NaN;
};

Mesh Extract(Kind kind, const PeerInput& in, int repeats)
{
  Mesh best;
  std::vector<double> times;
  for (int r = 0; r < repeats; ++r)
  {
    const Clock::time_point t0 = Clock::now();
    vtkSmartPointer<vtkPolyData> out;
    if (kind == Kind::GrayMesh)
    {
      vtkNew<vtkFlyingEdges3D> fe;
      fe->SetInputData(in.Gray);
      fe->SetValue(0, in.Threshold);
      fe->ComputeNormalsOn();
      fe->ComputeScalarsOff();
      fe->Update();
      out = fe->GetOutput();
    }
    else
    {
      vtkNew<vtkDiscreteFlyingEdges3D> fe;
      fe->SetInputData(in.Labels);
      for (std::size_t k = 0; k < in.VisibleLabels.size(); ++k)
      {
        fe->SetValue(int(k), in.VisibleLabels[k]);
      }
      fe->ComputeNormalsOff();
      fe->ComputeGradientsOff();
      fe->ComputeScalarsOn();
      vtkNew<vtkWindowedSincPolyDataFilter> sinc;
      vtkNew<vtkPolyDataNormals> normals;
      // As 3D Slicer's binary labelmap -> closed surface rule with smoothing factor 0.5.
      sinc->SetInputConnection(fe->GetOutputPort());
      sinc->SetNumberOfIterations(20);
      sinc->SetPassBand(0.01);
      sinc->BoundarySmoothingOff();
      sinc->FeatureEdgeSmoothingOff();
      sinc->SetFeatureAngle(120.0);
      sinc->NonManifoldSmoothingOn();
      sinc->NormalizeCoordinatesOn();
      normals->SetInputConnection(
        kind == Kind::SlicerMesh ? sinc->GetOutputPort() : fe->GetOutputPort());
      normals->ConsistencyOn();
      normals->SplittingOff();
      normals->ComputePointNormalsOn();
      normals->Update();
      out = normals->GetOutput();
    }
    times.push_back(Ms(t0, Clock::now()));
    best.Data = out;
  }
  best.ExtractMs = Median(times);
  return best;
}

/// The peers of one scene: props in the shared window, built once per scene.
struct Peers
{
  GL* Gl = nullptr;
  PeerInput In;
  vtkNew<vtkVolume> FixedVolume, GPUVolume;
  vtkNew<vtkFixedPointVolumeRayCastMapper> Fixed;
  vtkSmartPointer<vtkGPUVolumeRayCastMapper> GPU;
  std::string GPUProblem;
  Mesh Meshes[3]; // Slicer, gray, raw discrete
  vtkNew<vtkActor> Actors[3];

  static int MeshIndex(Kind k) { return k == Kind::SlicerMesh ? 0 : k == Kind::GrayMesh ? 1 : 2; }

  ~Peers()
  {
    if (this->Gl && this->Gl->Ok())
    {
      this->Gl->Renderer->RemoveAllViewProps();
      this->Fixed->ReleaseGraphicsResources(this->Gl->Window);
      if (this->GPU)
      {
        this->GPU->ReleaseGraphicsResources(this->Gl->Window);
      }
    }
  }

  void Setup(GL* gl, const PeerInput& in, int extractRepeats, bool grayLutColors)
  {
    this->Gl = gl;
    this->In = in;
    if (!gl->Ok())
    {
      return;
    }
    double range[2];
    in.Gray->GetScalarRange(range);
    const double lo = std::min(range[0], 0.0), hi = std::max(range[1], in.Threshold + 1);

    // FixedPoint: step opacity at the threshold on the gray values, shaded, white.
    vtkNew<vtkVolumeProperty> fp;
    fp->ShadeOn();
    fp->SetAmbient(in.Ambient);
    fp->SetDiffuse(in.Diffuse);
    fp->SetSpecular(0);
    fp->SetInterpolationTypeToLinear();
    fp->SetScalarOpacity(Step(in.Threshold, lo, hi));
    fp->SetColor(Flat(1, 1, 1, lo, hi));
    this->Fixed->SetInputData(in.Gray);
    this->Fixed->AutoAdjustSampleDistancesOff();
    this->Fixed->SetSampleDistance(0.5 * in.Voxel);
    this->Fixed->SetInteractiveSampleDistance(0.5 * in.Voxel);
    this->Fixed->SetImageSampleDistance(1.0);
    this->FixedVolume->SetMapper(this->Fixed);
    this->FixedVolume->SetProperty(fp);
    if (in.UserMatrix)
    {
      this->FixedVolume->SetUserMatrix(in.UserMatrix);
    }
    gl->Renderer->AddVolume(this->FixedVolume);

    // GPU, label-map mode: label 0 uses the default functions (transparent), each drawn label
    // its own step on the gray values (vtkVolumeProperty::SetLabelScalarOpacity, VTK 9.1).
    this->GPU = vtkSmartPointer<vtkGPUVolumeRayCastMapper>::New();
    vtkNew<vtkVolumeProperty> gp;
    gp->ShadeOn();
    gp->SetAmbient(in.Ambient);
    gp->SetDiffuse(in.Diffuse);
    gp->SetSpecular(0);
    gp->SetInterpolationTypeToLinear();
    vtkNew<vtkPiecewiseFunction> zero;
    zero->AddPoint(lo, 0.0);
    zero->AddPoint(hi, 0.0);
    gp->SetScalarOpacity(zero);
    gp->SetColor(Flat(1, 1, 1, lo, hi));
    for (int label : in.VisibleLabels)
    {
      double rgb[3] = { 1, 1, 1 };
      if (in.Color)
      {
        in.Color(label, rgb);
      }
      gp->SetLabelScalarOpacity(label, Step(in.Threshold, lo, hi));
      gp->SetLabelColor(label, Flat(rgb[0], rgb[1], rgb[2], lo, hi));
    }
    this->GPU->SetInputData(in.Gray);
    this->GPU->SetMaskInput(in.Labels);
    this->GPU->SetMaskTypeToLabelMap();
    this->GPU->SetMaskBlendFactor(1.0);
    this->GPU->AutoAdjustSampleDistancesOff();
    this->GPU->SetSampleDistance(float(0.5 * in.Voxel));
    this->GPU->SetUseJittering(0);
    this->GPU->RenderToImageOn();
    this->GPU->SetDepthImageScalarTypeToFloat();
    this->GPUVolume->SetMapper(this->GPU);
    this->GPUVolume->SetProperty(gp);
    if (in.UserMatrix)
    {
      this->GPUVolume->SetUserMatrix(in.UserMatrix);
    }
    gl->Renderer->AddVolume(this->GPUVolume);
    if (!this->GPU->IsRenderSupported(gl->Window, gp))
    {
      this->GPUProblem = "vtkGPUVolumeRayCastMapper::IsRenderSupported is false on " +
        (gl->RendererString.empty() ? std::string("this OpenGL") : gl->RendererString);
    }

    // The surface routes.
    vtkNew<vtkLookupTable> lut;
    if (grayLutColors)
    {
      lut->SetNumberOfTableValues(256);
      lut->SetTableRange(0, 255);
      for (int l = 0; l < 256; ++l)
      {
        double rgb[3] = { 1, 1, 1 };
        if (in.Color)
        {
          in.Color(l, rgb);
        }
        lut->SetTableValue(l, rgb[0], rgb[1], rgb[2], 1.0);
      }
      lut->Build();
    }
    for (Kind k : { Kind::SlicerMesh, Kind::GrayMesh, Kind::RawDiscreteMesh })
    {
      const int i = MeshIndex(k);
      if (k == Kind::GrayMesh && !in.GrayMeshAvailable)
      {
        continue;
      }
      this->Meshes[i] = Extract(k, in, extractRepeats);
      vtkNew<vtkPolyDataMapper> pm;
      pm->SetInputData(this->Meshes[i].Data);
      pm->SetScalarVisibility(grayLutColors && k != Kind::GrayMesh);
      if (grayLutColors)
      {
        pm->SetLookupTable(lut);
        pm->SetScalarRange(0, 255);
        pm->SetColorModeToMapScalars();
      }
      this->Actors[i]->SetMapper(pm);
      vtkProperty* p = this->Actors[i]->GetProperty();
      p->SetColor(1, 1, 1);
      p->SetAmbient(in.Ambient);
      p->SetDiffuse(in.Diffuse);
      p->SetSpecular(0);
      if (in.UserMatrix)
      {
        this->Actors[i]->SetUserMatrix(in.UserMatrix);
      }
      gl->Renderer->AddActor(this->Actors[i]);
    }
  }

  std::string Unavailable(Kind k) const
  {
    if (!this->Gl || !this->Gl->Ok())
    {
      return this->Gl ? this->Gl->Problem : "peers off (--no-peers)";
    }
    if (k == Kind::GPU && !this->GPUProblem.empty())
    {
      return this->GPUProblem;
    }
    if (k == Kind::GrayMesh && !this->In.GrayMeshAvailable)
    {
      return this->In.GrayMeshProblem;
    }
    return std::string();
  }

  vtkProp* PropOf(Kind k)
  {
    switch (k)
    {
      case Kind::FixedPoint:
        return this->FixedVolume;
      case Kind::GPU:
        return this->GPUVolume;
      default:
        return this->Actors[MeshIndex(k)];
    }
  }

  /// Renders one frame of a peer; fills `out` (labels: `label` where hit) when given. Returns
  /// the frame time: the window frame (Render + glFinish) of the OpenGL peers, whose work is
  /// the window's; the renderer's time of the FixedPoint mapper, whose work is done on the CPU
  /// within Render, like our headless frame (without the window's own OpenGL work).
  double Render(Kind k, vtkCamera* cam, int w, int h, int label, Image* out)
  {
    this->Gl->Show(this->PropOf(k));
    const double frame = this->Gl->Render(cam, w, h);
    const double ms = k == Kind::FixedPoint ? 1000.0 * this->Gl->Renderer->GetLastRenderTimeInSeconds() : frame;
    if (!out)
    {
      return ms;
    }
    out->W = w;
    out->H = h;
    const std::size_t n = std::size_t(w) * h;
    out->Label.assign(n, 0);
    out->Rgb.assign(3 * n, 0);
    out->Position.clear();
    out->Normal.clear();
    std::vector<unsigned char> rgba;
    std::vector<float> depth;
    const avol::accuracy::Camera c = avol::vtktest::CameraOf(this->Gl->Renderer, w, h);
    if (k == Kind::GPU)
    {
      vtkNew<vtkImageData> color, z;
      this->GPU->GetColorImage(color);
      this->GPU->GetDepthImage(z);
      int cd[3], zd[3];
      color->GetDimensions(cd);
      z->GetDimensions(zd);
      if (cd[0] != w || cd[1] != h || zd[0] != w || zd[1] != h || !color->GetPointData()->GetScalars() ||
        !z->GetPointData()->GetScalars())
      {
        return ms;
      }
      vtkDataArray* ca = color->GetPointData()->GetScalars();
      vtkDataArray* za = z->GetPointData()->GetScalars();
      depth.resize(n);
      for (std::size_t p = 0; p < n; ++p)
      {
        const double a = ca->GetNumberOfComponents() > 3 ? ca->GetComponent(p, 3) : 255;
        const bool hit = a > 127 && za->GetComponent(p, 0) < 1.0;
        depth[p] = hit ? float(za->GetComponent(p, 0)) : 1.f;
        out->Label[p] = hit ? label : 0;
        for (int q = 0; q < 3; ++q)
        {
          out->Rgb[3 * p + q] = hit ? (unsigned char)std::lround(ca->GetComponent(p, q)) : 0;
        }
      }
      Unproject(c, depth.data(), *out);
      return ms;
    }
    this->Gl->ReadRgba(w, h, rgba);
    if (k == Kind::FixedPoint)
    {
      for (std::size_t p = 0; p < n; ++p)
      {
        const unsigned char* q = &rgba[4 * p];
        const bool hit = int(q[2]) - int(q[0]) < 100; // grey, not the blue background
        out->Label[p] = hit ? label : 0;
        for (int e = 0; e < 3; ++e)
        {
          out->Rgb[3 * p + e] = hit ? q[e] : 0;
        }
      }
      return ms;
    }
    this->Gl->ReadDepth(w, h, depth);
    for (std::size_t p = 0; p < n; ++p)
    {
      const bool hit = depth[p] < 1.f;
      out->Label[p] = hit ? label : 0;
      for (int e = 0; e < 3; ++e)
      {
        out->Rgb[3 * p + e] = hit ? rgba[4 * p + e] : 0;
      }
    }
    Unproject(c, depth.data(), *out);
    return ms;
  }
};

// ---- The mapper side ------------------------------------------------------------------------
double RenderMapper(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol, int w, int h,
  Image* out, std::array<double, kStages>* stages)
{
  vtkNew<vtkImageData> img;
  const Clock::time_point t0 = Clock::now();
  const int ok = m->RenderToImage(ren, vol, w, h, img);
  const double ms = Ms(t0, Clock::now());
  if (!ok)
  {
    return NaN;
  }
  if (stages)
  {
    AddStageTimes(m, *stages);
  }
  if (out)
  {
    const avol::accuracy::Rendered r = avol::vtktest::RenderedOf(img);
    const std::size_t n = std::size_t(w) * h;
    out->W = w;
    out->H = h;
    out->Position.assign(r.Position, r.Position + 3 * n);
    out->Normal.assign(r.Normal, r.Normal + 3 * n);
    out->Label.assign(r.Label, r.Label + n);
    out->Rgb.assign(3 * n, 0);
    const unsigned char* c =
      vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetArray("Color"))->GetPointer(0);
    for (std::size_t p = 0; p < n; ++p)
    {
      for (int k = 0; k < 3; ++k)
      {
        out->Rgb[3 * p + k] = (unsigned char)((c[4 * p + k] * c[4 * p + 3] + 127) / 255);
      }
    }
  }
  return ms;
}

// ---- Pictures ---------------------------------------------------------------------------------
bool SavePanels(const std::vector<const Image*>& panels, const std::string& path)
{
  if (panels.empty())
  {
    return false;
  }
  const int gap = 4, h = panels[0]->H;
  int w = 0;
  for (const Image* p : panels)
  {
    w += p->W + gap;
  }
  w -= gap;
  vtkNew<vtkImageData> img;
  img->SetDimensions(w, h, 1);
  img->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  unsigned char* d = static_cast<unsigned char*>(img->GetScalarPointer());
  std::fill(d, d + 3 * std::size_t(w) * h, 255);
  int x0 = 0;
  for (const Image* p : panels)
  {
    for (int j = 0; j < std::min(h, p->H); ++j)
    {
      for (int i = 0; i < p->W; ++i)
      {
        for (int k = 0; k < 3; ++k)
        {
          const std::size_t s = 3 * (std::size_t(j) * p->W + i) + k;
          d[3 * (std::size_t(j) * w + x0 + i) + k] = p->Rgb.empty() ? 0 : p->Rgb[s];
        }
      }
    }
    x0 += p->W + gap;
  }
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputData(img);
  writer->SetFileName(path.c_str());
  writer->Write();
  return writer->GetErrorCode() == 0;
}

// ---- Scenes -------------------------------------------------------------------------------------
struct PhantomSpec
{
  std::string Name, Key;
  std::function<void(vtkAnalyticPhantomSource*)> Make;
  std::function<void(vtkAttributedObjectTable*)> Table;
  int Label = 1;
  double Threshold = 100;
  bool Manual = false;
  bool Plane = false;
};

std::vector<PhantomSpec> MakePhantoms(bool smoke)
{
  std::vector<PhantomSpec> s;
  auto object = [](vtkAttributedObjectTable* t) { t->SetObject(1, "object", 100, 255, 1, 1, 1); };
  for (double r : { 4.0, 8.0, 16.0, 32.0 })
  {
    if (smoke && r != 16.0)
    {
      continue;
    }
    PhantomSpec p;
    p.Name = "sphere R=" + std::to_string(int(r)) + " (PV)";
    p.Key = "sphere" + std::to_string(int(r));
    p.Make = [r](vtkAnalyticPhantomSource* src) {
      const int n = r > 28 ? 80 : 64;
      src->SetDimensions(n, n, n);
      src->SetPresetToSphere(r);
    };
    p.Table = object;
    s.push_back(p);
  }
  if (smoke)
  {
    return s;
  }
  PhantomSpec plane;
  plane.Name = "oblique plane (PV)";
  plane.Key = "plane";
  plane.Make = [](vtkAnalyticPhantomSource* src) { src->SetPresetToObliquePlane(); };
  plane.Table = object;
  plane.Plane = true;
  s.push_back(plane);
  PhantomSpec torus;
  torus.Name = "torus R=22 r=6 (PV)";
  torus.Key = "torus";
  torus.Make = [](vtkAnalyticPhantomSource* src) { src->SetPresetToTorus(); };
  torus.Table = object;
  s.push_back(torus);
  PhantomSpec helix;
  helix.Name = "helix tube r=1 (PV)";
  helix.Key = "helix";
  helix.Make = [](vtkAnalyticPhantomSource* src) { src->SetPresetToHelix(1.0); };
  helix.Table = object;
  s.push_back(helix);
  PhantomSpec manual;
  manual.Name = "helix, manual 1-voxel path";
  manual.Key = "manualhelix";
  manual.Make = [](vtkAnalyticPhantomSource* src) { src->SetPresetToManualHelix(); };
  manual.Table = [](vtkAttributedObjectTable* t) { t->SetManualObject(1, "helix", 1, 1, 1); };
  manual.Manual = true;
  manual.Threshold = 0.5; // on the label indicator, for the peers
  s.push_back(manual);
  // Manual segmentations of a sphere and an oblique plane: labels from the voxel centres, gray
  // values without a boundary (Testing/ACCURACY.md's manual phantoms).
  PhantomSpec manualSphere = manual;
  manualSphere.Name = "sphere R=8, manual labels";
  manualSphere.Key = "manualsphere";
  manualSphere.Make = [](vtkAnalyticPhantomSource* src) {
    src->SetManual(true);
    src->SetPresetToSphere(8);
  };
  manualSphere.Table = [](vtkAttributedObjectTable* t) { t->SetManualObject(1, "sphere", 1, 1, 1); };
  s.push_back(manualSphere);
  PhantomSpec manualPlane = manualSphere;
  manualPlane.Name = "oblique plane, manual labels";
  manualPlane.Key = "manualplane";
  manualPlane.Make = [](vtkAnalyticPhantomSource* src) {
    src->SetManual(true);
    src->SetPresetToObliquePlane();
  };
  manualPlane.Table = [](vtkAttributedObjectTable* t) { t->SetManualObject(1, "half space", 1, 1, 1); };
  manualPlane.Plane = true;
  s.push_back(manualPlane);
  // Nested shells (levels 80, 160, 240; radii 24, 16, 8): the middle shell seen through the
  // hidden outer one. Touching ranges meet at the level midpoints; gap ranges leave
  // unclassified gray values between the objects (paper fig. 3), same surfaces.
  for (bool gap : { false, true })
  {
    PhantomSpec sh;
    sh.Name = gap ? "shells, gap ranges (middle)" : "shells, touching ranges (middle)";
    sh.Key = gap ? "shellsgap" : "shellstouch";
    sh.Make = [](vtkAnalyticPhantomSource* src) { src->SetPresetToNestedShells(); };
    sh.Table = [gap](vtkAttributedObjectTable* t) {
      t->SetObject(1, "outer", 40, gap ? 100 : 119.99, 1, 1, 1);
      t->SetObject(2, "middle", 120, gap ? 180 : 199.99, 1, 1, 1);
      t->SetObject(3, "core", 200, 255, 1, 1, 1);
      t->SetVisibility(1, false);
    };
    sh.Label = 2;
    sh.Threshold = 120;
    s.push_back(sh);
  }
  return s;
}

struct View
{
  std::string Name;
  int W = 256, H = 256;
  double HalfHeight = 20; // world
  double PixelsPerVoxel = 1;
};

/// A camera for a phantom: parallel, from `dir` (focal point -> camera), framing halfHeight.
void Aim(vtkRenderer* ren, glm::dvec3 focal, glm::dvec3 dir, glm::dvec3 up, double halfHeight,
  double shift)
{
  vtkCamera* cam = ren->GetActiveCamera();
  const glm::dvec3 right = glm::normalize(glm::cross(up, dir));
  const glm::dvec3 f = focal + shift * right;
  const glm::dvec3 p = f + 200.0 * dir;
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(f.x, f.y, f.z);
  cam->SetPosition(p.x, p.y, p.z);
  cam->SetViewUp(up.x, up.y, up.z);
  cam->SetParallelScale(halfHeight);
  ren->ResetCameraClippingRange();
}

// ---- Running one view of a scene --------------------------------------------------------------
struct Options
{
  bool Smoke = false;
  std::string Output = "out/benchmark";
  int Frames = 5;
  bool Peers = true;
  bool Head = true;
  std::string Only;
};

struct Context
{
  Options* Opt = nullptr;
  GL* Gl = nullptr;
  std::vector<Row> Rows;
  std::vector<Result> Results;
  std::vector<std::string> Pictures; // "path|caption"
};

/// Times every applicable row of a view (frames interleaved across rows), then renders the 8
/// jitter frames of each and measures them. `measure` is null for scenes without ground truth.
struct ViewRun
{
  vtkAttributedVolumeMapper* Mapper = nullptr;
  vtkRenderer* Ren = nullptr;
  vtkVolume* Vol = nullptr;
  Peers* P = nullptr;
  std::function<void(double shift)> AimAt; // sets the camera of Ren, shifted right by `shift`
  const avol::phantom::Scene* Scene = nullptr;
  std::function<bool(int)> Visible;
  int Label = 1;
  double Voxel = 1;
  bool Manual = false;
  glm::dvec3 ToLight{ 0, 0, 1 };
  std::vector<const Row*> Rows;
  std::vector<Image> Last; // the unshifted image of each row (pictures)
};

void RunView(Context& ctx, ViewRun& v, const std::string& scene, const View& view)
{
  const int frames = std::max(5, ctx.Opt->Frames), warmup = 1;
  const std::size_t nr = v.Rows.size();
  std::vector<std::vector<double>> times(nr);
  std::vector<std::array<double, kStages>> stages(nr);
  std::vector<Result> res(nr);
  for (std::size_t r = 0; r < nr; ++r)
  {
    Result& x = res[r];
    x.Scene = scene;
    x.View = view.Name;
    x.Row = v.Rows[r]->Name;
    x.Group = v.Rows[r]->Group;
    x.W = view.W;
    x.H = view.H;
    x.PixelsPerVoxel = view.PixelsPerVoxel;
    stages[r].fill(0);
    if (v.Rows[r]->What != Kind::Mapper)
    {
      const std::string why = v.P ? v.P->Unavailable(v.Rows[r]->What) : "peers off (--no-peers)";
      if (!why.empty())
      {
        x.Available = false;
        x.Note = why;
      }
      else if (v.Rows[r]->What != Kind::FixedPoint && v.Rows[r]->What != Kind::GPU)
      {
        x.ExtractMs = v.P->Meshes[Peers::MeshIndex(v.Rows[r]->What)].ExtractMs;
      }
    }
  }
  v.AimAt(0.0);
  for (int f = 0; f < warmup + frames; ++f)
  {
    for (std::size_t r = 0; r < nr; ++r)
    {
      if (!res[r].Available)
      {
        continue;
      }
      double ms;
      if (v.Rows[r]->What == Kind::Mapper)
      {
        v.Rows[r]->Apply(v.Mapper, v.Voxel);
        ms = RenderMapper(v.Mapper, v.Ren, v.Vol, view.W, view.H, nullptr, nullptr);
      }
      else
      {
        ms = v.P->Render(v.Rows[r]->What, v.Ren->GetActiveCamera(), view.W, view.H, v.Label, nullptr);
      }
      if (f >= warmup)
      {
        times[r].push_back(ms);
      }
    }
  }
  // The stage breakdown: one profiled frame per mapper row, not timed.
  for (std::size_t r = 0; r < nr; ++r)
  {
    if (res[r].Available && v.Rows[r]->What == Kind::Mapper)
    {
      v.Rows[r]->Apply(v.Mapper, v.Voxel);
      v.Mapper->StageTimingOn();
      RenderMapper(v.Mapper, v.Ren, v.Vol, view.W, view.H, nullptr, &stages[r]);
      v.Mapper->StageTimingOff();
    }
  }
  double dda = NaN;
  for (std::size_t r = 0; r < nr; ++r)
  {
    res[r].FrameMs = Median(times[r]);
    if (v.Rows[r]->Group == "classical" && v.Rows[r]->Name == "classical voxel DDA")
    {
      dda = res[r].FrameMs;
    }
    if (kHaveStages && v.Rows[r]->What == Kind::Mapper)
    {
      double total = 0;
      for (double s : stages[r])
      {
        total += s;
      }
      res[r].HasStages = total > 0;
      for (int s = 0; s < kStages; ++s)
      {
        res[r].StagePercent[s] = total > 0 ? 100.0 * stages[r][s] / total : NaN;
      }
    }
  }
  for (Result& x : res)
  {
    x.Ratio = x.FrameMs / dda;
  }

  // Accuracy: 8 frames with the camera moved by 1/8 voxel steps to the right; frame 0 is the
  // unshifted view and gives the full report.
  v.Last.assign(nr, Image());
  Truth truth;
  avol::accuracy::Camera cam0;
  if (v.Scene)
  {
    v.AimAt(0.0);
    cam0 = avol::vtktest::CameraOf(v.Ren, view.W, view.H);
    truth = ComputeTruth(*v.Scene, cam0, v.Visible, v.ToLight);
  }
  const int jitterFrames = v.Scene ? 8 : 1;
  for (std::size_t r = 0; r < nr; ++r)
  {
    Result& x = res[r];
    if (!x.Available)
    {
      continue;
    }
    std::vector<Image> img(jitterFrames);
    std::vector<avol::accuracy::Camera> cams(jitterFrames);
    for (int k = 0; k < jitterFrames; ++k)
    {
      v.AimAt(k * v.Voxel / 8.0);
      cams[k] = avol::vtktest::CameraOf(v.Ren, view.W, view.H);
      if (v.Rows[r]->What == Kind::Mapper)
      {
        v.Rows[r]->Apply(v.Mapper, v.Voxel);
        RenderMapper(v.Mapper, v.Ren, v.Vol, view.W, view.H, &img[k], nullptr);
      }
      else
      {
        v.P->Render(v.Rows[r]->What, v.Ren->GetActiveCamera(), view.W, view.H, v.Label, &img[k]);
      }
    }
    v.AimAt(0.0);
    if (img[0].Label.empty())
    {
      x.Available = false;
      x.Note = "rendered nothing";
      continue;
    }
    v.Last[r] = img[0];
    if (!v.Scene)
    {
      continue;
    }
    const bool hasDepth = !img[0].Position.empty();
    const bool hasNormals = !img[0].Normal.empty();
    std::vector<avol::accuracy::Report> rep(jitterFrames);
    if (hasDepth)
    {
      vtkSMPTools::For(0, jitterFrames, [&](vtkIdType b, vtkIdType e) {
        for (vtkIdType k = b; k < e; ++k)
        {
          rep[k] = MeasureImage(*v.Scene, cams[k], img[k], v.Voxel, v.Visible, v.ToLight);
        }
      });
      double lo = 1e300, hi = -1e300, sum = 0;
      for (const avol::accuracy::Report& q : rep)
      {
        lo = std::min(lo, q.PositionRms);
        hi = std::max(hi, q.PositionRms);
        sum += q.PositionRms;
      }
      x.Jitter = sum > 0 ? (hi - lo) / (sum / jitterFrames) : 0.0;
      x.PosRms = rep[0].PositionRms;
      x.PosP95 = rep[0].PositionP95;
      x.PosMax = rep[0].PositionMax;
      x.Coverage = rep[0].CoverageError();
      if (hasNormals)
      {
        x.NormalMean = rep[0].NormalMean;
        x.NormalP95 = rep[0].NormalP95;
      }
    }
    else
    {
      x.Coverage = CoverageFromTruth(truth, img[0]);
      x.Note = "no depth: position and jitter cannot be measured";
    }
    NormalLowerBound(truth, img[0], x.LbMean, x.LbP95);
    const Kind kind = v.Rows[r]->What;
    if (kind == Kind::SlicerMesh || kind == Kind::GrayMesh || kind == Kind::RawDiscreteMesh)
    {
      // The mesh's own accuracy, at its vertices, against the exact surface.
      vtkPolyData* mesh = v.P->Meshes[Peers::MeshIndex(kind)].Data;
      const avol::accuracy::Report vr = MeasureVertices(*v.Scene, mesh, v.Label, v.Voxel);
      x.PosRms = vr.PositionRms;
      x.PosP95 = vr.PositionP95;
      x.PosMax = vr.PositionMax;
      x.NormalMean = vr.NormalMean;
      x.NormalP95 = vr.NormalP95;
      x.AtVertices = true;
      x.Note = "position/normal at the " + std::to_string(mesh->GetNumberOfPoints()) +
        " mesh vertices; pixel RMS " + std::to_string(rep[0].PositionRms).substr(0, 6) +
        "; jitter from the depth buffer";
    }
    if (kind == Kind::GPU)
    {
      x.Note = "software OpenGL (" + ctx.Gl->RendererString + "): time says nothing of a GPU";
    }
  }
  for (const Result& x : res)
  {
    ctx.Results.push_back(x);
  }
}

/// Index of a row by name in a view's row list (-1 if absent).
int Find(const ViewRun& v, const std::string& name)
{
  for (std::size_t r = 0; r < v.Rows.size(); ++r)
  {
    if (v.Rows[r]->Name == name)
    {
      return int(r);
    }
  }
  return -1;
}

void SaveComparison(Context& ctx, const ViewRun& v, const std::string& file, const std::string& what)
{
  const char* order[] = { "classical voxel DDA", "reclass., bisection 1e-03 (base)",
    "VTK FixedPoint ray cast, step TF", "VTK GPU ray cast, label map",
    "Slicer: discrete FE + sinc(20, 0.01) + normals", "flying edges on gray at threshold" };
  std::vector<const Image*> panels;
  std::string caption;
  for (const char* name : order)
  {
    const int r = Find(v, name);
    if (r >= 0 && !v.Last[r].Rgb.empty())
    {
      panels.push_back(&v.Last[r]);
      caption += (caption.empty() ? "" : " | ") + std::string(name);
    }
  }
  const std::string path = ctx.Opt->Output + "/" + file;
  if (SavePanels(panels, path))
  {
    ctx.Pictures.push_back(file + "|" + what + ": " + caption);
    std::printf("  wrote %s\n", path.c_str());
  }
}

// ---- Phantom scenes -----------------------------------------------------------------------------
void RunPhantom(Context& ctx, const PhantomSpec& spec)
{
  vtkNew<vtkAnalyticPhantomSource> src;
  spec.Make(src);
  src->Update();
  const avol::phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(src);
  if (!scene)
  {
    std::printf("%s: invalid phantom\n", spec.Name.c_str());
    return;
  }
  vtkImageData* data = src->GetOutput();
  vtkNew<vtkAttributedObjectTable> table;
  spec.Table(table);
  for (int i = 0; i < table->GetNumberOfObjects(); ++i)
  {
    table->SetMaterial(table->GetLabel(i), kAmbient, kDiffuse, 0.0, 1.0);
  }
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputData(data);
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  const double voxel = 1.0;

  // Framing: the bounding box of the object's voxels, projected on the view plane.
  vtkDataArray* labels = data->GetPointData()->GetArray("Labels");
  int dims[3];
  data->GetDimensions(dims);
  glm::dvec3 lo(1e30), hi(-1e30);
  for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
  {
    if (int(labels->GetComponent(id, 0)) == spec.Label)
    {
      double x[3];
      data->GetPoint(id, x);
      lo = glm::min(lo, glm::dvec3(x[0], x[1], x[2]));
      hi = glm::max(hi, glm::dvec3(x[0], x[1], x[2]));
    }
  }
  glm::dvec3 focal = 0.5 * (lo + hi);
  glm::dvec3 dir = glm::normalize(glm::dvec3(-150, -60, 80));
  glm::dvec3 up(0, 0, 1);
  double extent = 0;
  if (spec.Plane)
  {
    // The plane's visible part must lie inside the volume: look at it from 20 degrees off its
    // normal, over a small field.
    const glm::dvec3 n = glm::normalize(glm::dvec3(1, 2, 3));
    const glm::dvec3 t = glm::normalize(glm::cross(n, glm::dvec3(0, 0, 1)));
    focal = scene->Shapes()[0].center;
    dir = glm::normalize(std::cos(0.35) * n + std::sin(0.35) * t);
    up = glm::normalize(glm::cross(dir, t));
    extent = 16;
  }
  else
  {
    const glm::dvec3 right = glm::normalize(glm::cross(up, dir)), vup = glm::cross(dir, right);
    for (int c = 0; c < 8; ++c)
    {
      const glm::dvec3 corner((c & 1) ? hi.x + 0.5 : lo.x - 0.5, (c & 2) ? hi.y + 0.5 : lo.y - 0.5,
        (c & 4) ? hi.z + 0.5 : lo.z - 0.5);
      extent = std::max({ extent, std::fabs(glm::dot(corner - focal, right)),
        std::fabs(glm::dot(corner - focal, vup)) });
    }
    extent *= 1.08;
  }

  PeerInput in;
  in.Voxel = voxel;
  in.Threshold = spec.Threshold;
  in.VisibleLabels = { spec.Label };
  in.Labels = vtkSmartPointer<vtkImageData>::New();
  in.Labels->ShallowCopy(data);
  in.Labels->GetPointData()->SetScalars(labels);
  if (spec.Manual)
  {
    // Labels only: the ray casters and the surface routes see the label's indicator.
    in.Gray = vtkSmartPointer<vtkImageData>::New();
    in.Gray->SetOrigin(data->GetOrigin());
    in.Gray->SetSpacing(data->GetSpacing());
    in.Gray->SetDimensions(dims);
    in.Gray->AllocateScalars(VTK_FLOAT, 1);
    float* g = static_cast<float*>(in.Gray->GetScalarPointer());
    for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
    {
      g[id] = int(labels->GetComponent(id, 0)) == spec.Label ? 1.f : 0.f;
    }
    in.GrayMeshAvailable = false;
    in.GrayMeshProblem = "manual data: the gray values carry no boundary";
  }
  else
  {
    in.Gray = vtkSmartPointer<vtkImageData>::New();
    in.Gray->ShallowCopy(data);
    in.Gray->GetPointData()->SetActiveScalars("Intensity");
  }
  std::unique_ptr<Peers> peers;
  if (ctx.Opt->Peers)
  {
    peers.reset(new Peers);
    peers->Setup(ctx.Gl, in, ctx.Opt->Smoke ? 1 : 3, false);
  }

  std::vector<View> views;
  {
    View mag;
    mag.Name = "magnified";
    mag.W = mag.H = ctx.Opt->Smoke ? 128 : 256;
    mag.PixelsPerVoxel = std::max(ctx.Opt->Smoke ? 3.0 : 6.0, 0.5 * mag.H / extent);
    mag.HalfHeight = 0.5 * mag.H / mag.PixelsPerVoxel * voxel;
    views.push_back(mag);
    if (!ctx.Opt->Smoke)
    {
      View one;
      one.Name = "1 px/voxel";
      one.W = one.H = std::max(16, int(std::lround(2 * extent)));
      one.PixelsPerVoxel = 1;
      one.HalfHeight = 0.5 * one.H * voxel;
      views.push_back(one);
    }
  }

  for (const View& view : views)
  {
    std::printf("%s, %s: %d x %d, %.1f px/voxel\n", spec.Name.c_str(), view.Name.c_str(), view.W,
      view.H, view.PixelsPerVoxel);
    std::fflush(stdout);
    const Clock::time_point t0 = Clock::now();
    ViewRun v;
    v.Mapper = mapper;
    v.Ren = ren;
    v.Vol = vol;
    v.P = peers.get();
    v.Scene = scene;
    const int label = spec.Label;
    v.Visible = [label](int l) { return l == label; };
    v.Label = spec.Label;
    v.Voxel = voxel;
    v.Manual = spec.Manual;
    v.ToLight = dir;
    const double half = view.HalfHeight;
    vtkRenderer* r = ren;
    v.AimAt = [r, focal, dir, up, half](double shift) { Aim(r, focal, dir, up, half, shift); };
    for (const Row& row : ctx.Rows)
    {
      if (row.ManualOnly && !spec.Manual)
      {
        continue;
      }
      v.Rows.push_back(&row);
    }
    RunView(ctx, v, spec.Name, view);
    std::printf("  %.1f s\n", Ms(t0, Clock::now()) / 1000.0);
    if (view.Name == "magnified")
    {
      SaveComparison(ctx, v, "compare-" + spec.Key + ".png", spec.Name + ", " + view.Name);
    }
  }
}

// ---- The Colin27 head: time and pictures ------------------------------------------------------
void RunHead(Context& ctx)
{
  const avol::scenes::Head head = avol::scenes::LoadColin27();
  if (!head.Image)
  {
    std::printf("Head: skipped, %s\n", head.Problem.c_str());
    Result x;
    x.Scene = "Colin27 head";
    x.View = "-";
    x.Row = "(all)";
    x.Available = false;
    x.Note = head.Problem;
    ctx.Results.push_back(x);
    return;
  }
  vtkNew<vtkAttributedObjectTable> table;
  avol::scenes::FillHeadTable(table);
  table->SetVisibility(0, false); // the brain regions, skin hidden
  const double ambient = 0.15, diffuse = 0.85;
  for (int i = 0; i < table->GetNumberOfObjects(); ++i)
  {
    table->SetMaterial(table->GetLabel(i), ambient, diffuse, 0.0, 1.0);
  }
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputData(head.Image);
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vol->SetUserMatrix(head.IndexToRAS);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  double b[6];
  vol->GetBounds(b);
  const double centre[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
  const double voxel = head.Image->GetSpacing()[0];

  // The peers see the gray values of the atlas regions only (label 0 set to 0) and the atlas.
  PeerInput in;
  in.Voxel = voxel;
  in.Threshold = 55;
  in.Ambient = ambient;
  in.Diffuse = diffuse;
  in.UserMatrix = head.IndexToRAS;
  for (int l = 1; l <= 116; ++l)
  {
    in.VisibleLabels.push_back(l);
  }
  in.Color = [](int l, double rgb[3]) {
    if (l > 0)
    {
      avol::scenes::RegionColor(l, rgb);
    }
  };
  vtkDataArray* labels = head.Image->GetPointData()->GetArray("Labels");
  vtkDataArray* gray = head.Image->GetPointData()->GetScalars();
  int dims[3];
  head.Image->GetDimensions(dims);
  in.Labels = vtkSmartPointer<vtkImageData>::New();
  in.Labels->SetOrigin(head.Image->GetOrigin());
  in.Labels->SetSpacing(head.Image->GetSpacing());
  in.Labels->SetDimensions(dims);
  in.Labels->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  in.Gray = vtkSmartPointer<vtkImageData>::New();
  in.Gray->SetOrigin(head.Image->GetOrigin());
  in.Gray->SetSpacing(head.Image->GetSpacing());
  in.Gray->SetDimensions(dims);
  in.Gray->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  unsigned char* lp = static_cast<unsigned char*>(in.Labels->GetScalarPointer());
  unsigned char* gp = static_cast<unsigned char*>(in.Gray->GetScalarPointer());
  for (vtkIdType id = 0; id < labels->GetNumberOfTuples(); ++id)
  {
    const int l = int(labels->GetComponent(id, 0));
    lp[id] = (unsigned char)std::min(std::max(l, 0), 255);
    gp[id] = l > 0 ? (unsigned char)std::min(std::max(gray->GetComponent(id, 0), 0.0), 255.0) : 0;
  }
  std::unique_ptr<Peers> peers;
  if (ctx.Opt->Peers)
  {
    peers.reset(new Peers);
    std::printf("Head: extracting the surfaces of the peers...\n");
    std::fflush(stdout);
    peers->Setup(ctx.Gl, in, 1, true);
  }

  const int size = 256;
  struct HeadView
  {
    const char* Name;
    double Zoom;
  };
  for (const HeadView hv : { HeadView{ "whole brain", 1.0 }, HeadView{ "magnified 4x", 4.0 } })
  {
    View view;
    view.Name = hv.Name;
    view.W = view.H = size;
    std::printf("Colin27 head (ch2 + AAL), %s: %d x %d\n", hv.Name, size, size);
    std::fflush(stdout);
    const Clock::time_point t0 = Clock::now();
    ViewRun v;
    v.Mapper = mapper;
    v.Ren = ren;
    v.Vol = vol;
    v.P = peers.get();
    v.Voxel = voxel;
    v.Label = 1;
    vtkRenderer* r = ren;
    const double zoom = hv.Zoom;
    v.AimAt = [r, centre, zoom](double shift) {
      vtkCamera* cam = r->GetActiveCamera();
      cam->ParallelProjectionOff();
      avol::scenes::LookFrom(cam, centre, "left", 600);
      cam->SetViewAngle(30);
      cam->Azimuth(-35);
      cam->Elevation(15);
      cam->OrthogonalizeViewUp();
      cam->Zoom(1.9 * zoom);
      (void)shift;
      r->ResetCameraClippingRange();
    };
    // Peak pixels per voxel at the focal distance.
    view.PixelsPerVoxel = size / (2.0 * 600 * std::tan(vtkMath::RadiansFromDegrees(15.0)) / (1.9 * zoom)) * voxel;
    for (const Row& row : ctx.Rows)
    {
      if (!row.ManualOnly)
      {
        v.Rows.push_back(&row);
      }
    }
    RunView(ctx, v, "Colin27 head", view);
    std::printf("  %.1f s\n", Ms(t0, Clock::now()) / 1000.0);
    SaveComparison(ctx, v, std::string("compare-head-") + (zoom > 1 ? "magnified" : "brain") + ".png",
      std::string("Colin27 head, ") + hv.Name);
  }
}

// ---- Output ---------------------------------------------------------------------------------------
std::string Fmt(double v, int digits)
{
  if (!std::isfinite(v))
  {
    return "—";
  }
  char b[64];
  std::snprintf(b, sizeof(b), "%.*f", digits, v);
  return b;
}

std::string Csv(double v)
{
  if (!std::isfinite(v))
  {
    return "";
  }
  char b[64];
  std::snprintf(b, sizeof(b), "%.6g", v);
  return b;
}

std::string Machine(GL& gl)
{
  std::string model = "unknown CPU";
  std::ifstream cpu("/proc/cpuinfo");
  std::string line;
  int processors = 0;
  while (std::getline(cpu, line))
  {
    if (line.rfind("model name", 0) == 0 && model == "unknown CPU")
    {
      model = line.substr(line.find(':') + 2);
    }
    if (line.rfind("processor", 0) == 0)
    {
      ++processors;
    }
  }
  std::string load;
  std::ifstream la("/proc/loadavg");
  std::getline(la, load);
  std::ostringstream s;
  s << model << ", " << processors << " logical cores (std::thread: "
    << std::thread::hardware_concurrency() << "); VTK " << vtkVersion::GetVTKVersion()
    << "; OpenGL: " << (gl.Ok() ? gl.RendererString : gl.Problem) << "; load average at start: "
    << load;
  return s.str();
}

void WriteCsv(const Context& ctx, const std::string& path)
{
  std::ofstream o(path);
  o << "scene,view,width,height,pixels_per_voxel,setting,group,available,frame_ms,ratio_to_dda,"
       "extract_ms,pos_rms_voxel,pos_p95_voxel,pos_max_voxel,normal_mean_deg,normal_p95_deg,"
       "normal_lb_mean_deg,normal_lb_p95_deg,coverage_error_pct,jitter,at_vertices";
  if (kHaveStages)
  {
    for (const char* s : kStageNames)
    {
      o << ",stage_" << s << "_pct";
    }
  }
  o << ",note\n";
  for (const Result& x : ctx.Results)
  {
    std::string note = x.Note;
    std::replace(note.begin(), note.end(), '"', '\'');
    o << '"' << x.Scene << "\",\"" << x.View << "\"," << x.W << ',' << x.H << ','
      << Csv(x.PixelsPerVoxel) << ",\"" << x.Row << "\"," << x.Group << ',' << (x.Available ? 1 : 0)
      << ',' << Csv(x.FrameMs) << ',' << Csv(x.Ratio) << ',' << Csv(x.ExtractMs) << ','
      << Csv(x.PosRms) << ',' << Csv(x.PosP95) << ',' << Csv(x.PosMax) << ',' << Csv(x.NormalMean)
      << ',' << Csv(x.NormalP95) << ',' << Csv(x.LbMean) << ',' << Csv(x.LbP95) << ','
      << Csv(x.Coverage) << ',' << Csv(x.Jitter) << ',' << (x.AtVertices ? 1 : 0);
    if (kHaveStages)
    {
      for (int s = 0; s < kStages; ++s)
      {
        o << ',' << (x.HasStages ? Csv(x.StagePercent[s]) : std::string());
      }
    }
    o << ",\"" << note << "\"\n";
  }
}

/// The verdict of the issue: on the R = 16 PV sphere (magnified), the fastest setting with RMS
/// <= 0.03 voxel and mean normal error <= 2 degrees, and its time against the classical DDA.
std::string Verdict(const Context& ctx)
{
  const Result* best = nullptr;
  const Result* mostAccurate = nullptr;
  for (const Result& x : ctx.Results)
  {
    if (x.Scene != "sphere R=16 (PV)" || x.View != "magnified" || x.Group == "classical" ||
      x.Group == "peer" || !std::isfinite(x.PosRms))
    {
      continue;
    }
    if (!mostAccurate || x.PosRms < mostAccurate->PosRms)
    {
      mostAccurate = &x;
    }
    if (x.PosRms <= 0.03 && x.NormalMean <= 2.0 && (!best || x.FrameMs < best->FrameMs))
    {
      best = &x;
    }
  }
  std::ostringstream s;
  if (!mostAccurate)
  {
    return "The R = 16 sphere was not measured.\n";
  }
  if (best)
  {
    s << "On the R = 16 PV sphere (magnified) the fastest setting with RMS <= 0.03 voxel and mean "
         "normal error <= 2 deg is **"
      << best->Row << "**: RMS " << Fmt(best->PosRms, 4) << " voxel, normal " << Fmt(best->NormalMean, 2)
      << " deg, " << Fmt(best->Ratio, 2) << "x the classical DDA's time. The expectation (<= 2x) "
      << (best->Ratio <= 2.0 ? "**holds**." : "**does not hold**: it is " +
           Fmt(best->Ratio / 2.0, 2) + "x over the 2x budget.")
      << "\n";
  }
  else
  {
    s << "On the R = 16 PV sphere no setting reaches RMS <= 0.03 voxel with mean normal <= 2 deg; "
         "the most accurate is **"
      << mostAccurate->Row << "**: RMS " << Fmt(mostAccurate->PosRms, 4) << " voxel, normal "
      << Fmt(mostAccurate->NormalMean, 2) << " deg at " << Fmt(mostAccurate->Ratio, 2)
      << "x the DDA's time. The expectation **does not hold**.\n";
  }
  return s.str();
}

void WriteMarkdown(const Context& ctx, const std::string& path, const std::string& machine,
  double totalSeconds)
{
  std::ofstream o(path);
  o << "# Accuracy against time: vtkAttributedVolumeMapper and VTK's peers\n\n";
  o << "Machine: " << machine << ". Whole run: " << Fmt(totalSeconds, 1) << " s"
    << (ctx.Opt->Smoke ? " (--smoke)" : "") << ".\n\n";
  o << Verdict(ctx) << "\n";
  o << "How to read it:\n\n"
       "- Base setting of the mapper rows: reclassification, trilinear values, bisection to "
       "1e-3, gradient of the cubic B-spline, 0.5 voxel between samples "
       "(AutoAdjustSampleDistances off); every other row changes one thing (or two, as named).\n"
       "- Frame time: median of "
    << std::max(5, ctx.Opt->Frames)
    << " frames after one warm-up, the rows of a view interleaved frame by frame; the mapper on "
       "its headless path (RenderToImage, wall time of the call); the FixedPoint mapper: its "
       "renderer's time in an offscreen window (its CPU work, without the window's own OpenGL "
       "work); the OpenGL peers: the window frame (Render + glFinish). x DDA: ratio to the classical voxel DDA of the same "
       "view in the same run. The machine is shared with other work: times are indicative, the "
       "ratios less so than the absolute values.\n"
       "- Position error (voxel) and normal error (deg) per hit pixel against the exact surface "
       "(Testing/Common/avolAccuracy.h). For the mesh routes they are taken at the mesh "
       "vertices (as in Testing/ACCURACY.md); their extraction time is listed apart (not in the frame "
       "time).\n"
       "- Normal LB: lower bound of the normal error from a diffuse-only white headlight image, "
       "cos(theta) = intensity, |theta_rendered - theta_true| (8-bit floor about 0.2 deg); the "
       "only normal figure for the FixedPoint and GPU mappers, whose normals cannot be read back.\n"
       "- Coverage error: pixels whose hit/miss or label differs from the exact ray, % of the "
       "truly hit pixels. Jitter: (max - min) / mean of the RMS position error over 8 frames "
       "with the camera moved by 1/8 voxel steps across the view.\n"
       "- VTK GPU ray cast runs on Mesa's software OpenGL here: its image quality is what a GPU "
       "would give, its time is not.\n"
       "- Manual phantom: the mapper classifies the label's interpolated indicator (attribute "
       "interpolation: the 2^3 trilinear indicator of the paper, or the 4^3 cubic B-spline indicator); the VTK "
       "ray casters and the meshes see the label indicator (0/1) as scalars, threshold 0.5.\n"
       "- Colin27 head (ch2 + AAL, brain regions, skin hidden): no ground truth, time and "
       "pictures only; the FixedPoint mapper and flying edges see the gray values of the atlas "
       "regions (label 0 set to 0), threshold 55.\n";
  if (kHaveStages)
  {
    o << "- Stages (paper §3.3): share of the mapper's stage times "
         "(GetLastStageTime, summed over the timed frames), %.\n";
  }
  else
  {
    o << "- The paper's §3.3 stage breakdown is left out: this vtkAttributedVolumeMapper has no "
         "GetLastStageTime(stage) yet.\n";
  }
  o << "\n";

  // One table per scene and view.
  std::string current;
  for (const Result& x : ctx.Results)
  {
    const std::string key = x.Scene + " / " + x.View;
    if (key != current)
    {
      current = key;
      o << "\n## " << x.Scene << " — " << x.View;
      if (x.W > 0)
      {
        o << " (" << x.W << "x" << x.H << ", " << Fmt(x.PixelsPerVoxel, 1) << " px/voxel)";
      }
      o << "\n\n| setting | frame ms | x DDA | extract ms | pos RMS | pos p95 | pos max | normal mean | "
           "normal p95 | normal LB mean | LB p95 | coverage % | jitter |";
      if (kHaveStages)
      {
        for (const char* s : kStageNames)
        {
          o << ' ' << s << " % |";
        }
      }
      o << " note |\n|";
      for (int c = 0; c < (kHaveStages ? 14 + kStages : 14); ++c)
      {
        o << "---|";
      }
      o << "\n";
    }
    o << "| " << x.Row << " | ";
    if (!x.Available)
    {
      o << "— | — | — | — | — | — | — | — | — | — | — | — |";
      if (kHaveStages)
      {
        o << " | | | | | |";
      }
      o << " " << x.Note << " |\n";
      continue;
    }
    const std::string v = x.AtVertices ? "ᵛ" : "";
    o << Fmt(x.FrameMs, 1) << " | " << Fmt(x.Ratio, 2) << " | " << Fmt(x.ExtractMs, 0) << " | "
      << Fmt(x.PosRms, 4) << v << " | " << Fmt(x.PosP95, 4) << " | " << Fmt(x.PosMax, 3) << " | "
      << Fmt(x.NormalMean, 2) << v << " | " << Fmt(x.NormalP95, 2) << " | " << Fmt(x.LbMean, 2)
      << " | " << Fmt(x.LbP95, 2) << " | " << Fmt(x.Coverage, 2) << " | " << Fmt(x.Jitter, 3) << " |";
    if (kHaveStages)
    {
      for (int s = 0; s < kStages; ++s)
      {
        o << ' ' << (x.HasStages ? Fmt(x.StagePercent[s], 0) : std::string("—")) << " |";
      }
    }
    o << ' ' << x.Note << " |\n";
  }
  o << "\nᵛ at the mesh vertices.\n";
  if (!ctx.Pictures.empty())
  {
    o << "\n## Pictures\n\n";
    for (const std::string& p : ctx.Pictures)
    {
      const std::size_t bar = p.find('|');
      o << "![" << p.substr(bar + 1) << "](" << p.substr(0, bar) << ")\n\n" << p.substr(bar + 1)
        << "\n\n";
    }
  }
  o << "\nPlot (plot.py): ![error against time](accuracy-time.png)\n";
}

/// --smoke: accuracy bounds only.
bool SmokeChecks(const Context& ctx)
{
  bool ok = true;
  auto fail = [&ok](const std::string& what) {
    std::printf("FAILED: %s\n", what.c_str());
    ok = false;
  };
  double best = 1e30, dda = NaN;
  std::string bestRow;
  for (const Result& x : ctx.Results)
  {
    if (x.Scene != "sphere R=16 (PV)")
    {
      continue;
    }
    if (x.Row == "classical voxel DDA")
    {
      dda = x.PosRms;
    }
    if (x.Group != "classical" && x.Group != "peer" && x.PosRms < best)
    {
      best = x.PosRms;
      bestRow = x.Row;
    }
    const bool numbers = std::isfinite(x.FrameMs) && std::isfinite(x.Coverage) &&
      std::isfinite(x.LbMean) && (x.Group == "peer" && x.Row.find("FixedPoint") != std::string::npos
                                     ? true
                                     : std::isfinite(x.PosRms));
    if (x.Group != "peer" && !numbers)
    {
      fail("mapper row \"" + x.Row + "\" has no numbers");
    }
    if (x.Group == "peer" && !numbers && (x.Available || x.Note.empty()))
    {
      fail("peer row \"" + x.Row + "\" has neither numbers nor a reason");
    }
  }
  std::printf("smoke: best reclassification setting on the R = 16 sphere: %s, RMS %.4f voxel; "
              "classical voxel DDA RMS %.4f voxel (%.1fx)\n",
    bestRow.c_str(), best, dda, dda / best);
  if (!(best <= 0.05))
  {
    fail("best reclassification RMS <= 0.05 voxel");
  }
  if (!(dda >= 5 * best))
  {
    fail("classical voxel DDA at least 5x worse");
  }
  return ok;
}
} // namespace

int main(int argc, char* argv[])
{
  Options opt;
  for (int i = 1; i < argc; ++i)
  {
    const std::string a = argv[i];
    if (a == "--smoke")
    {
      opt.Smoke = true;
    }
    else if (a == "--output" && i + 1 < argc)
    {
      opt.Output = argv[++i];
    }
    else if (a == "--frames" && i + 1 < argc)
    {
      opt.Frames = std::max(5, std::atoi(argv[++i]));
    }
    else if (a == "--no-peers")
    {
      opt.Peers = false;
    }
    else if (a == "--no-head")
    {
      opt.Head = false;
    }
    else if (a == "--only" && i + 1 < argc)
    {
      opt.Only = argv[++i];
    }
    else
    {
      std::fprintf(stderr,
        "usage: %s [--smoke] [--output DIR] [--frames N>=5] [--no-peers] [--no-head] "
        "[--only SUBSTRING]\n",
        argv[0]);
      return 2;
    }
  }
  if (!vtkDirectory::MakeDirectory(opt.Output.c_str()))
  {
    std::fprintf(stderr, "cannot create the output folder %s\n", opt.Output.c_str());
    return 1;
  }
  const Clock::time_point start = Clock::now();
  GL gl;
  if (!gl.Ok())
  {
    std::printf("VTK peers: %s\n", gl.Problem.c_str());
  }
  Context ctx;
  ctx.Opt = &opt;
  ctx.Gl = &gl;
  ctx.Rows = MakeRows();
  const std::string machine = Machine(gl);
  std::printf("Machine: %s\n", machine.c_str());

  for (const PhantomSpec& spec : MakePhantoms(opt.Smoke))
  {
    if (!opt.Only.empty() && spec.Name.find(opt.Only) == std::string::npos &&
      spec.Key.find(opt.Only) == std::string::npos)
    {
      continue;
    }
    RunPhantom(ctx, spec);
  }
  if (!opt.Smoke && opt.Head && (opt.Only.empty() || std::string("Colin27 head").find(opt.Only) != std::string::npos))
  {
    RunHead(ctx);
  }
  const double seconds = Ms(start, Clock::now()) / 1000.0;
  WriteCsv(ctx, opt.Output + "/accuracy-time.csv");
  WriteMarkdown(ctx, opt.Output + "/accuracy-time.md", machine, seconds);
  std::printf("wrote %s/accuracy-time.md and accuracy-time.csv (%.1f s)\n", opt.Output.c_str(), seconds);
  std::printf("%s", Verdict(ctx).c_str());
  if (opt.Smoke)
  {
    return SmokeChecks(ctx) ? EXIT_SUCCESS : EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
