// attributedvolume-performance-benchmark: frame times of vtkAttributedVolumeMapper against
// vtkFixedPointVolumeRayCastMapper, side by side in one run (the performance issue's tables).
//
//  1. The Colin27 head (ch2 + AAL), 512 x 512, a camera path of 8 views around the head: our
//     mapper with the skin by threshold plus the 116 AAL regions, one light, bisection 1e-3,
//     sample distance 0.5 voxel, against the FixedPoint mapper on ch2 with an opaque skin
//     transfer function at 35, shading on, sample distance 1 voxel. Like for like, each in an
//     offscreen window of its own: the renderer's time (the mapper's work) and the window
//     frame (Render + glFinish, which adds the window's OpenGL work, the same for both); and
//     our headless frame (RenderToImage) with and without the oracle. Median over the path,
//     all interleaved view by view. (Until 2026-12-17 the table set our headless frame
//     against FixedPoint's window frame, whose OpenGL work, 14 ms on Mesa llvmpipe, made the
//     ratio look 0.3 better than it is.)
//  2. Image size 256^2 .. 2048^2 (head, one view): ms and ms per megapixel.
//  3. Volume size: the sphere phantom at 128^3 .. 512^3, 512^2 image: steady frames, the first frame,
//     what a change of the data adds to a frame (2 threads and 1), the frame after a change of the
//     table.
//  4. Threads 1 and 2 (head, 512^2).
//  5. Interactive: the window asking for 15 frames per second (Render in a window, the
//     mapper's automatic image sample distance): frame time and the image sample distance used.
//  6. Memory: peak resident set size of the process after the head frames, and the size of
//     the input arrays.
//  7. Where the head frame's time goes: the frame with one feature switched to a cheaper (or
//     dearer) choice, interleaved view by view with the default frame, and the frame's work
//     counted (rays, samples, hits, refinement steps) with and without the oracle.
//  8. A change of the table (a region hidden, shown): the next frame against a steady one.
//
//   attributedvolume-performance-benchmark [--frames N] [--smoke]
//   attributedvolume-performance-benchmark --head-only [--window] [--frames N] [--threads N]
//
// --head-only renders only our head path (headless, or --window: in an offscreen window,
// Render + glFinish; no peer) and prints its median: what Testing/Benchmarks/run-ab
// alternates between two builds. It exits with 77 (skipped) without the head's data.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkColorTransferFunction.h"
#include "vtkDataArray.h"
#include "vtkFixedPointVolumeRayCastMapper.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPiecewiseFunction.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSMPTools.h"
#include "vtkVolume.h"
#include "vtkVolumeProperty.h"

#include "avolScenes.h"
#include "avolTiming.h"

#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <vector>

namespace
{
using avol::timing::Clock;
using avol::timing::Median;
using avol::timing::Ms;

/// Our mapper, headless.
struct Ours
{
  vtkNew<vtkAttributedObjectTable> Table;
  vtkNew<vtkAttributedVolumeMapper> Mapper;
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkRenderer> Renderer;
  Ours(vtkImageData* image, vtkMatrix4x4* user)
  {
    this->Mapper->SetInputDataObject(image);
    this->Mapper->SetObjectTable(this->Table);
    this->Mapper->SetSurfaceLocatorToBisection();
    this->Mapper->SetSurfaceTolerance(1e-3);
    this->Volume->SetMapper(this->Mapper);
    if (user)
      this->Volume->SetUserMatrix(user);
    this->Renderer->AddVolume(this->Volume);
  }
  vtkNew<vtkImageData> Out; // reused from frame to frame, as an application would
  double Frame(vtkCamera* cam, int w, int h)
  {
    this->Renderer->GetActiveCamera()->DeepCopy(cam);
    this->Renderer->ResetCameraClippingRange();
    const Clock::time_point t0 = Clock::now();
    this->Mapper->RenderToImage(this->Renderer, this->Volume, w, h, this->Out);
    return Ms(t0, Clock::now());
  }
};

/// A volume in an offscreen window of its own: a frame is Render + glFinish.
struct InWindow
{
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkRenderer> Renderer;
  vtkNew<vtkRenderWindow> Window;
  InWindow(vtkVolumeMapper* mapper, vtkMatrix4x4* user)
  {
    this->Volume->SetMapper(mapper);
    if (user)
      this->Volume->SetUserMatrix(user);
    this->Renderer->AddVolume(this->Volume);
    this->Window->SetOffScreenRendering(1);
    this->Window->AddRenderer(this->Renderer);
  }
  double Frame(vtkCamera* cam, int w, int h)
  {
    this->Window->SetSize(w, h);
    this->Renderer->GetActiveCamera()->DeepCopy(cam);
    this->Renderer->ResetCameraClippingRange();
    const Clock::time_point t0 = Clock::now();
    this->Window->Render();
    this->Window->WaitForCompletion();
    return Ms(t0, Clock::now());
  }
  /// The renderer's part of the last frame: the mapper's work (the volume is its only prop),
  /// without the window's buffer work and the GL draws that finish after it.
  double RendererMs() const { return 1000.0 * this->Renderer->GetLastRenderTimeInSeconds(); }
};

/// VTK's CPU ray caster with an opaque step transfer function, in an offscreen window.
struct FixedPoint
{
  vtkNew<vtkFixedPointVolumeRayCastMapper> Mapper;
  InWindow Shown;
  FixedPoint(vtkImageData* image, vtkMatrix4x4* user, double threshold, double sampleDistance)
    : Shown(this->Mapper, user)
  {
    this->Mapper->SetInputData(image);
    this->Mapper->SetSampleDistance(sampleDistance);
    this->Mapper->SetInteractiveSampleDistance(sampleDistance);
    this->Mapper->AutoAdjustSampleDistancesOff();
    this->Mapper->SetImageSampleDistance(1.0);
    vtkNew<vtkPiecewiseFunction> opacity;
    opacity->AddPoint(threshold - 0.5, 0.0);
    opacity->AddPoint(threshold, 1.0);
    opacity->AddPoint(1e6, 1.0);
    vtkNew<vtkColorTransferFunction> colour;
    colour->AddRGBPoint(0, 0.95, 0.78, 0.66);
    colour->AddRGBPoint(1e6, 0.95, 0.78, 0.66);
    vtkNew<vtkVolumeProperty> prop;
    prop->SetScalarOpacity(opacity);
    prop->SetColor(colour);
    prop->ShadeOn();
    prop->SetInterpolationTypeToLinear();
    this->Shown.Volume->SetProperty(prop);
  }
  double Frame(vtkCamera* cam, int w, int h) { return this->Shown.Frame(cam, w, h); }
};

void View(vtkCamera* cam, const double centre[3], double azimuth)
{
  avol::scenes::LookFrom(cam, centre, "left", 600);
  cam->SetViewAngle(30);
  cam->Azimuth(azimuth);
  cam->Elevation(15);
  cam->OrthogonalizeViewUp();
}

/// View k of the head's camera path of `frames` views: azimuth -60 to 60 degrees.
void PathView(vtkCamera* cam, const double centre[3], int k, int frames)
{
  View(cam, centre, -60 + 120.0 * k / std::max(frames - 1, 1));
}

double PeakRssMiB()
{
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}
} // namespace

int main(int argc, char* argv[])
{
  int frames = 8;
  bool smoke = false, headOnly = false, inWindow = false;
  int threads = 0;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--threads") && i + 1 < argc)
      threads = std::max(0, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--smoke"))
      smoke = true;
    else if (!std::strcmp(argv[i], "--head-only"))
      headOnly = true;
    else if (!std::strcmp(argv[i], "--window"))
      inWindow = true;
    else
    {
      std::fprintf(stderr, "usage: %s [--frames N] [--smoke] | --head-only [--window] [--frames N] [--threads N]\n",
        argv[0]);
      return 2;
    }
  }
  avol::scenes::Head head = avol::scenes::LoadColin27();
  if (!head.Problem.empty())
  {
    std::printf("no head: %s\n", head.Problem.c_str());
    return smoke ? 0 : (headOnly ? 77 : 1);
  }
  const int size = smoke ? 128 : 512;
  if (smoke)
    frames = 2;
  Ours ours(head.Image, head.IndexToRAS);
  avol::scenes::FillHeadTable(ours.Table);
  ours.Mapper->AutoAdjustSampleDistancesOff();
  ours.Mapper->SetSampleDistance(0.5 * head.Image->GetSpacing()[0]);
  double b[6];
  ours.Volume->GetBounds(b);
  const double centre[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
  vtkNew<vtkCamera> cam;

  if (headOnly)
  {
    ours.Mapper->SetNumberOfThreads(threads);
    std::unique_ptr<InWindow> shown(inWindow ? new InWindow(ours.Mapper, head.IndexToRAS) : nullptr);
    auto frame = [&] { return shown ? shown->Frame(cam, size, size) : ours.Frame(cam, size, size); };
    View(cam, centre, 0);
    frame(); // builds the acceleration structures
    std::vector<double> a;
    for (int k = 0; k < frames; ++k)
    {
      PathView(cam, centre, k, frames);
      a.push_back(frame());
    }
    std::printf("head median %.2f ms (%d^2, %d views, %d threads, %s)\n", Median(a), size, frames,
      ours.Mapper->GetLastNumberOfThreads(), shown ? "window frames" : "headless");
    return 0;
  }
  std::printf("# Performance: vtkAttributedVolumeMapper vs vtkFixedPointVolumeRayCastMapper\n\n");
  View(cam, centre, -35);
  ours.Frame(cam, size, size); // builds the acceleration structures
  // 4. Threads, measured first, before any OpenGL window (and its driver threads) exists.
  {
    std::printf("## Threads (head, %d^2)\n\n| threads asked | threads that rendered | ms |\n|---|---|---|\n", size);
    for (int t : { 1, 2 })
    {
      ours.Mapper->SetNumberOfThreads(t);
      std::vector<double> a;
      for (int k = 0; k < std::max(1, frames / 2); ++k)
        a.push_back(ours.Frame(cam, size, size));
      std::printf("| %d | %d | %.1f |\n", t, ours.Mapper->GetLastNumberOfThreads(), Median(a));
    }
    ours.Mapper->SetNumberOfThreads(0);
    std::printf("\n");
  }
  FixedPoint peer(head.Image, head.IndexToRAS, 35.0, head.Image->GetSpacing()[0]);

  // 1. The head along a camera path, interleaved; the oracle frame of each view right after
  //    its frame (the hints are that frame's own image).
  {
    std::vector<double> a, o, f, w, fr, wr;
    InWindow shown(ours.Mapper, head.IndexToRAS); // the same mapper, drawn as the peer is
    View(cam, centre, 0);
    ours.Frame(cam, size, size); // builds the acceleration structures
    shown.Frame(cam, size, size);
    peer.Frame(cam, size, size);
    vtkNew<vtkImageData> hints;
    bool same = true;
    for (int k = 0; k < frames; ++k)
    {
      PathView(cam, centre, k, frames);
      // The two window frames first, in turn first (a view's first frame meets cold caches),
      // then our headless frame and its oracle frame.
      for (int turn = 0; turn < 2; ++turn)
      {
        if ((turn + k) % 2 == 0)
        {
          w.push_back(shown.Frame(cam, size, size));
          wr.push_back(shown.RendererMs());
        }
        else
        {
          f.push_back(peer.Frame(cam, size, size));
          fr.push_back(peer.Shown.RendererMs());
        }
      }
      a.push_back(ours.Frame(cam, size, size));
      hints->DeepCopy(ours.Out);
      ours.Mapper->SetOracleImage(hints);
      o.push_back(ours.Frame(cam, size, size));
      ours.Mapper->SetOracleImage(nullptr);
      vtkDataArray* c0 = hints->GetPointData()->GetArray("Color");
      vtkDataArray* c1 = ours.Out->GetPointData()->GetArray("Color");
      same = same && c0 && c1 && c0->GetNumberOfValues() == c1->GetNumberOfValues() &&
        std::memcmp(c0->GetVoidPointer(0), c1->GetVoidPointer(0), std::size_t(c0->GetNumberOfValues())) == 0;
    }
    std::printf("## Colin27 head, %d x %d, %d views around the head (median ms)\n\n", size, size, frames);
    std::printf("Ours: skin + 116 AAL regions, bisection 1e-3, sample distance 0.5 voxel. "
                "vtkFixedPointVolumeRayCastMapper: ch2 with an opaque skin transfer function at 35, "
                "shaded, 1 voxel. Each in an offscreen window of its own; the renderer's time is the "
                "mapper's work there (its image's GL draw is only issued); the window frame adds the "
                "window's OpenGL work, which is the same for both.\n\n");
    std::printf("| | ours | FixedPoint | ours / FixedPoint |\n|---|---|---|---|\n");
    std::printf("| the renderer's time (rays and image) | %.1f | %.1f | **%.2f** |\n", Median(wr), Median(fr),
      Median(wr) / Median(fr));
    std::printf("| window frame (Render + glFinish) | %.1f | %.1f | %.2f |\n", Median(w), Median(f),
      Median(w) / Median(f));
    std::printf("| our headless frame (RenderToImage), against FixedPoint's renderer time | %.1f | | %.2f |\n",
      Median(a), Median(a) / Median(fr));
    std::printf("| the same with rays started at their known first hit's macro-cell (oracle) | %.1f | | %.2f |\n\n",
      Median(o), Median(o) / Median(fr));
    std::printf("frame / oracle frame: %.2f (the oracle's images are %s)\n\n", Median(a) / Median(o),
      same ? "identical" : "DIFFERENT");
    if (!same)
      return 1;
  }
  // 7. Where the time goes: what each of the frame's choices costs, against the default frame
  //    (bisection 1e-3, B-spline gradient, trilinear gray values, empty-space skipping) in
  //    the same views, and the work of the default and the oracle frame.
  {
    vtkAttributedVolumeMapper* m = ours.Mapper;
    struct Variant
    {
      Variant(const char* name, void (*apply)(vtkAttributedVolumeMapper*))
        : Name(name)
        , Apply(apply)
      {
      }
      const char* Name;
      void (*Apply)(vtkAttributedVolumeMapper*);
      std::vector<double> Ratio;
      double Hits = 0, Samples = 0, Steps = 0;
    };
    std::vector<Variant> variants = {
      { "surface at the first sample inside (no location)", [](vtkAttributedVolumeMapper* x) { x->SetSurfaceLocatorToNone(); } },
      { "linear location (the paper's)", [](vtkAttributedVolumeMapper* x) { x->SetSurfaceLocatorToLinear(); } },
      { "Illinois location, 1e-3", [](vtkAttributedVolumeMapper* x) { x->SetSurfaceLocatorToIllinois(); } },
      { "gradient of the trilinear interpolant", [](vtkAttributedVolumeMapper* x) { x->SetGradientMethod(vtkAttributedVolumeMapper::GRADIENT_ANALYTIC); } },
      { "central-difference gradient", [](vtkAttributedVolumeMapper* x) { x->SetGradientMethod(vtkAttributedVolumeMapper::GRADIENT_CENTRAL_DIFFERENCES); } },
      { "cubic B-spline gray values", [](vtkAttributedVolumeMapper* x) { x->SetInterpolationToCubicBSpline(); } },
      { "no empty-space skipping", [](vtkAttributedVolumeMapper* x) { x->EmptySpaceSkippingOff(); } },
    };
    auto defaults = [m] {
      m->SetSurfaceLocatorToBisection();
      m->SetGradientMethod(vtkAttributedVolumeMapper::GRADIENT_BSPLINE);
      m->SetInterpolationToTrilinear();
      m->EmptySpaceSkippingOn();
    };
    struct Work
    {
      double Rays = 0, Culled = 0, Hits = 0, Samples = 0, Empty = 0, Leaps = 0, Steps = 0;
      void Add(vtkAttributedVolumeMapper* x, double n)
      {
        this->Rays += x->GetLastNumberOfRays() / n;
        this->Culled += x->GetLastNumberOfCulledRays() / n;
        this->Hits += x->GetLastNumberOfHits() / n;
        this->Samples += x->GetLastNumberOfSamples() / n;
        this->Empty += x->GetLastNumberOfEmptySamples() / n;
        this->Leaps += x->GetLastNumberOfSkippedCells() / n;
        this->Steps += x->GetLastNumberOfRefinementSteps() / n;
      }
    } full, oracle;
    double stage[vtkAttributedVolumeMapper::NUMBER_OF_STAGES] = {};
    std::vector<double> base;
    vtkNew<vtkImageData> hints;
    for (int k = 0; k < frames; ++k)
    {
      PathView(cam, centre, k, frames);
      defaults();
      const double t = ours.Frame(cam, size, size);
      base.push_back(t);
      full.Add(m, frames);
      hints->DeepCopy(ours.Out);
      m->SetOracleImage(hints);
      ours.Frame(cam, size, size);
      oracle.Add(m, frames);
      m->SetOracleImage(nullptr);
      for (Variant& v : variants)
      {
        v.Apply(m);
        v.Ratio.push_back(ours.Frame(cam, size, size) / t);
        v.Hits += m->GetLastNumberOfHits() / double(frames);
        v.Samples += m->GetLastNumberOfSamples() / double(frames);
        v.Steps += m->GetLastNumberOfRefinementSteps() / double(frames);
        defaults();
      }
      m->StageTimingOn();
      ours.Frame(cam, size, size);
      for (int s = 0; s < vtkAttributedVolumeMapper::NUMBER_OF_STAGES; ++s)
        stage[s] += std::max(m->GetLastStageFraction(s), 0.0) / frames;
      m->StageTimingOff();
    }
    std::printf("## Where the head frame's time goes (%d^2, %d views)\n\n", size, frames);
    std::printf("The default frame (bisection 1e-3, B-spline gradient, trilinear gray values, skipping): "
                "median %.1f ms. Each row changes one choice; ratio: the median over the views of its "
                "frame time over the default frame's in the same view.\n\n",
      Median(base));
    std::printf("| change | ratio to the default | hits | full samples | refinement steps |\n|---|---|---|---|---|\n");
    for (const Variant& v : variants)
      std::printf("| %s | %.2f | %.0f | %.0f | %.0f |\n", v.Name, Median(v.Ratio), v.Hits, v.Samples, v.Steps);
    std::printf("\nWork per frame, mean over the views (every object is opaque: a ray hits once at most, so "
                "rays - culled - hits were cast and found nothing; the oracle does not cast those):"
                "\n\n| frame | rays | culled by the footprint | hits | cast, no hit | full samples | "
                "empty samples | leaps | refinement steps |\n|---|---|---|---|---|---|---|---|---|\n");
    for (const auto& w : { std::make_pair("default", full), std::make_pair("oracle", oracle) })
      std::printf("| %s | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f | %.0f |\n", w.first, w.second.Rays,
        w.second.Culled, w.second.Hits, w.second.Rays - w.second.Culled - w.second.Hits, w.second.Samples,
        w.second.Empty, w.second.Leaps, w.second.Steps);
    std::printf("\nThe default frame's stages (StageTiming: the cycles of one ray in 16, mean over the views; "
                "the clocks' own cost is charged to the stages they split):\n\n| stage | share |\n|---|---|\n");
    for (int k = 0; k < vtkAttributedVolumeMapper::NUMBER_OF_STAGES; ++k)
      std::printf("| %s | %.1f %% |\n", vtkAttributedVolumeMapper::GetStageName(k), 100.0 * stage[k]);
    std::printf("\n");
  }
  View(cam, centre, -35);
  // 2. Image size.
  {
    std::printf("## Image size (head, one view)\n\nOurs headless (RenderToImage); FixedPoint: its renderer's time "
                "in its window.\n\n| pixels | ours ms | ours ms / Mpixel | FixedPoint ms |\n|---|---|---|---|\n");
    for (int s : smoke ? std::vector<int>{ 64, 128 } : std::vector<int>{ 256, 512, 1024, 2048 })
    {
      std::vector<double> a, f;
      for (int k = 0; k < std::max(1, frames / 2); ++k)
      {
        a.push_back(ours.Frame(cam, s, s));
        peer.Frame(cam, s, s);
        f.push_back(peer.Shown.RendererMs());
      }
      std::printf("| %d^2 | %.1f | %.1f | %.1f |\n", s, Median(a), Median(a) / (s * double(s) / 1e6), Median(f));
    }
    std::printf("\n");
  }
  // 8. A change of the table: an AAL region hidden, then shown again. Each change re-activates
  //    the macro-cells and forgets their classifiable bits, which the next frame recomputes for
  //    the cells its rays sample; the frame before it, in the same view, had them all.
  {
    std::vector<double> steady, changed;
    for (int k = 0; k < frames; ++k)
    {
      PathView(cam, centre, k, frames);
      ours.Frame(cam, size, size);
      steady.push_back(ours.Frame(cam, size, size));
      for (const bool visible : { false, true })
      {
        ours.Table->SetVisibility(1, visible);
        changed.push_back(ours.Frame(cam, size, size));
      }
    }
    std::printf("## A change of the table (head, %d^2, %d views)\n\nthe frame after an AAL region is hidden or "
                "shown: %.1f ms (median), against %.1f ms in the same views before it: %.2f\n\n",
      size, frames, Median(changed), Median(steady), Median(changed) / Median(steady));
  }
  // 6. Memory, after a head frame of the table's size (caches sized by the image shrink back).
  {
    ours.Frame(cam, size, size);
    vtkDataArray* g = head.Image->GetPointData()->GetScalars();
    vtkDataArray* l = head.Image->GetPointData()->GetArray("Labels");
    const double inputMiB = (g->GetActualMemorySize() + l->GetActualMemorySize()) / 1024.0;
    const double frameMiB = ours.Mapper->GetFrameMemorySize() / (1024.0 * 1024.0);
    const double extraMiB = ours.Mapper->GetExtraMemorySize() / (1024.0 * 1024.0) - frameMiB;
    std::printf("## Memory\n\ninput arrays %.1f MiB; the mapper's acceleration structures and caches %.2f MiB "
                "(%.1f %% of the input: macro-cells, label lookup, no converted copies); the image of its last "
                "window frame %.2f MiB (%d^2 pixels, kept for Pick); peak RSS of this process %.1f MiB (VTK, both "
                "mappers, an OpenGL context included)\n\n",
      inputMiB, extraMiB, 100.0 * extraMiB / inputMiB, frameMiB, size, PeakRssMiB());
  }
  // 5. Interactive: a window asking for 15 frames per second, with both threads and with one
  // (whose full frame takes about twice 1 / 15 s): the frames of an azimuth path, and the still
  // frame when the window asks for one again.
  std::printf("## Interactive (window %d^2, DesiredUpdateRate 15: 66.7 ms a frame)\n\n| threads | full frame ms | "
              "interactive frames | median ms | slowest ms | within 66.7 ms | image sample distance | window's own "
              "ms | still frame ms |\n|---|---|---|---|---|---|---|---|---|\n",
    size);
  for (const int threads : { 0, 1 })
  {
    ours.Mapper->SetNumberOfThreads(threads);
    vtkNew<vtkRenderWindow> win;
    win->SetOffScreenRendering(1);
    win->SetSize(size, size);
    vtkNew<vtkRenderer> ren;
    vtkNew<vtkVolume> vol;
    vol->SetMapper(ours.Mapper);
    vol->SetUserMatrix(head.IndexToRAS);
    ren->AddVolume(vol);
    win->AddRenderer(ren);
    ren->GetActiveCamera()->DeepCopy(cam);
    ren->ResetCameraClippingRange();
    auto timed = [&] {
      const Clock::time_point t0 = Clock::now();
      win->Render();
      win->WaitForCompletion();
      return Ms(t0, Clock::now());
    };
    timed();
    const double full = timed();
    win->SetDesiredUpdateRate(15);
    const int n = std::max(frames, 16);
    std::vector<double> t, isd, own;
    for (int k = 0; k < n; ++k)
    {
      ren->GetActiveCamera()->Azimuth(3);
      ren->ResetCameraClippingRange();
      t.push_back(timed());
      isd.push_back(ours.Mapper->GetLastImageSampleDistance());
      own.push_back(1e3 * ours.Mapper->GetLastWindowOverhead());
    }
    win->SetDesiredUpdateRate(0.0001);
    const double still = timed();
    const double stillIsd = ours.Mapper->GetLastImageSampleDistance();
    const long within = std::count_if(t.begin(), t.end(), [](double ms) { return ms <= 1e3 / 15; });
    std::printf("| %d | %.1f | %d | %.1f | %.1f | %ld of %d | %.2f | %.1f | %.1f at %.2f |\n",
      ours.Mapper->GetLastNumberOfThreads(), full, n, Median(t), *std::max_element(t.begin(), t.end()), within, n,
      Median(isd), Median(own), still, stillIsd);
  }
  ours.Mapper->SetNumberOfThreads(0);
  std::printf("\n(window frames: Render + glFinish; the window's own: the mapper's measure of its window's last "
              "frame beyond the mapper's own work, which the next frame leaves time for)\n");
  // 3. Volume size: the sphere phantom.
  if (!smoke)
  {
    const int all = vtkSMPTools::GetEstimatedNumberOfThreads();
    std::printf("\n## Volume size (sphere phantom, R = 0.35 of the grid, 512^2)\n\nsteady: a frame with everything "
                "built (median of 3); first: the mapper's first frame, once (the macro-cells built from the data, "
                "and one-off set-up); a data change: what a frame after the image is Modified() takes beyond a "
                "steady frame at the same number of threads (the arrays' value ranges, the macro-cells' scan, the "
                "objects' gray ranges; medians of 3); a table change: the frame after the sphere's range changes "
                "(re-activation, the classifiable bits recomputed where the rays sample; median of 3)\n\n| grid | "
                "steady ms | first ms | a data change, %d threads: + ms | 1 thread: + ms | a table change: frame ms "
                "|\n|---|---|---|---|---|---|\n",
      all);
    for (int n : { 128, 256, 512 })
    {
      vtkNew<vtkAnalyticPhantomSource> src;
      src->SetDimensions(n, n, n);
      src->SetSupersampling(1);
      src->SetPresetToSphere(0.35 * n);
      src->Update();
      Ours o(src->GetOutput(), nullptr);
      o.Table->SetObject(1, "sphere", 100, 255, 1, 0.8, 0.6);
      vtkNew<vtkCamera> c;
      o.Renderer->ResetCamera(src->GetOutput()->GetBounds());
      c->DeepCopy(o.Renderer->GetActiveCamera());
      c->Azimuth(30);
      c->Elevation(20);
      const double first = o.Frame(c, 512, 512);
      double rebuild[2] = { 0, 0 }, steady = 0;
      for (int threads : { 0, 1 }) // all the machine's threads, one
      {
        o.Mapper->SetNumberOfThreads(threads);
        std::vector<double> a, modified;
        for (int k = 0; k < 3; ++k)
        {
          src->GetOutput()->Modified();
          modified.push_back(o.Frame(c, 512, 512));
          a.push_back(o.Frame(c, 512, 512));
        }
        rebuild[threads] = Median(modified) - Median(a);
        if (threads == 0)
          steady = Median(a);
      }
      o.Mapper->SetNumberOfThreads(0);
      std::vector<double> changed;
      for (int k = 0; k < 3; ++k)
      {
        o.Table->SetRange(1, 100, k % 2 ? 255 : 254);
        changed.push_back(o.Frame(c, 512, 512));
      }
      std::printf("| %d^3 | %.1f | %.1f | %.1f | %.1f | %.1f |\n", n, steady, first, rebuild[0], rebuild[1],
        Median(changed));
    }
  }
  return 0;
}
