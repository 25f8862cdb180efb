// Picking and the interactive image sample distance of vtkAttributedVolumeMapper, in a render
// window:
//  - Pick at a display pixel returns what the last Render drew there: the same label, subvoxel
//    position and normal as RenderToImage gives for that pixel's ray; nothing outside the
//    volume's footprint; -1 before a frame and for another renderer;
//  - through transparency the front-most contributing surface, through a clipping plane the
//    object the plane cuts;
//  - while the window asks for many frames per second the mapper lowers its image resolution
//    (LastImageSampleDistance > 1), and renders at full resolution when it asks for one;
//  - the window frame's time beyond the mapper's own (GetLastWindowOverhead) is measured, for
//    each window the mapper is drawn in, and the interactive resolution leaves it its time;
//    renders in two renderers of one window share it; windows the mapper left are let go;
//  - a window frame after a change of the data reports its rebuild and can be aborted there.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPointData.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkPropPicker.h"
#include "vtkVolume.h"

#include "avolVTKTestUtilities.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

namespace
{
int Failures = 0;
void Check(bool ok, const char* what)
{
  if (!ok)
  {
    ++Failures;
    std::printf("FAILED: %s\n", what);
  }
}
} // namespace

int TestAttributedVolumeMapperPick(int, char*[])
{
  vtkNew<vtkAnalyticPhantomSource> src;
  src->SetDimensions(48, 48, 48);
  src->SetPresetToNestedShells();
  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "outer shell", 40, 119.99, 0.9, 0.7, 0.5);
  table->SetObject(2, "middle shell", 120, 199.99, 0.5, 0.8, 0.5);
  table->SetObject(3, "core", 200, 255, 0.9, 0.3, 0.3);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputConnection(src->GetOutputPort());
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  ren->SetBackground(0.1, 0.1, 0.15);
  vtkNew<vtkRenderWindow> win;
  win->SetSize(200, 160);
  win->AddRenderer(ren);
  ren->ResetCamera();
  ren->GetActiveCamera()->Azimuth(30);
  ren->GetActiveCamera()->Elevation(20);
  ren->ResetCameraClippingRange();

  vtkNew<vtkRenderer> other;
  Check(mapper->Pick(ren, 100, 80) == -1, "no frame yet: -1");
  win->Render();
  Check(mapper->GetLastImageSampleDistance() == 1.0, "a still frame at full resolution");
  Check(mapper->Pick(other, 100, 80) == -1, "another renderer: -1");

  // The headless image of the same camera and size: the reference for every pixel's ray.
  vtkNew<vtkImageData> ref;
  Check(mapper->RenderToImage(ren, vol, 200, 160, ref) == 1, "RenderToImage");
  auto* label = vtkIntArray::SafeDownCast(ref->GetPointData()->GetArray("Label"));
  auto* pos = vtkDoubleArray::SafeDownCast(ref->GetPointData()->GetArray("Position"));
  auto* nrm = vtkFloatArray::SafeDownCast(ref->GetPointData()->GetArray("Normal"));
  auto* depth = vtkFloatArray::SafeDownCast(ref->GetPointData()->GetArray("Depth"));
  int hits = 0, misses = 0, agree = 0;
  for (int j = 0; j < 160; j += 7)
  {
    for (int i = 0; i < 200; i += 7)
    {
      const int l = mapper->Pick(ren, i + 0.5, j + 0.5);
      const vtkIdType p = vtkIdType(j) * 200 + i;
      const bool hit = depth->GetValue(p) < 1;
      hits += hit;
      misses += !hit;
      bool same = l == label->GetValue(p) && mapper->GetPickedHit() == hit;
      const double* x = mapper->GetPickedPosition();
      const double* n = mapper->GetPickedNormal();
      for (int k = 0; k < 3 && same && hit; ++k)
      {
        same = std::fabs(x[k] - pos->GetComponent(p, k)) <= 1e-9 && std::fabs(n[k] - nrm->GetComponent(p, k)) <= 1e-6;
      }
      if (same && hit)
      {
        same = std::strcmp(mapper->GetPickedName(), table->GetName(l)) == 0;
      }
      agree += same;
      if (!same && agree + 5 > hits + misses)
      {
        std::printf("pixel %d %d: picked %d (hit %d), drawn %d (hit %d)\n", i, j, l, int(mapper->GetPickedHit()),
          label->GetValue(p), int(hit));
      }
    }
  }
  std::printf("picked %d pixels (%d on structures, %d background): %d agree with the drawn rays\n",
    hits + misses, hits, misses, agree);
  Check(hits > 100 && misses > 50, "the sample sees structures and background");
  Check(agree == hits + misses, "every pick equals what was drawn");
  // Whole-number display coordinates (an interactor's event position) pick the pixel whose
  // lower-left corner they are, as its centre does: (x / width) * width fell a rounding short of
  // x for about 7 % of the pixels, which then picked their left or lower neighbour.
  int corners = 0, sameAsCentre = 0;
  for (int j = 0; j < 160; ++j)
  {
    for (int i = 0; i < 200; ++i)
    {
      const int atCentre = mapper->Pick(ren, i + 0.5, j + 0.5);
      const double x = mapper->GetPickedPosition()[0], y = mapper->GetPickedPosition()[1];
      const int atCorner = mapper->Pick(ren, i, j);
      ++corners;
      sameAsCentre += atCorner == atCentre && mapper->GetPickedPosition()[0] == x && mapper->GetPickedPosition()[1] == y;
    }
  }
  std::printf("whole-number coordinates: %d of %d pixels picked as at their centre\n", sameAsCentre, corners);
  Check(sameAsCentre == corners, "whole-number coordinates pick their own pixel");
  Check(mapper->Pick(ren, -5, 10) == 0 && !mapper->GetPickedHit() && std::strlen(mapper->GetPickedName()) == 0,
    "outside the viewport: nothing");

  // A frame of the renderer without the volume (hidden, removed) leaves nothing to pick, and
  // the next frame with it picks again (the picks used to name the hidden structure).
  vtkVolume* shown = vol;
  Check(mapper->Pick(ren, 100, 80) == 1, "the outer shell at the centre");
  // A hardware selection (vtkPropPicker) renders the renderer in passes of its own that do
  // not draw the volume and change nothing on screen: the volume's image stays pickable.
  vtkNew<vtkPropPicker> propPicker;
  propPicker->Pick(100, 80, 0, ren);
  Check(mapper->Pick(ren, 100, 80) == 1, "after a vtkPropPicker pick: picked still");
  shown->VisibilityOff();
  win->Render();
  Check(mapper->Pick(ren, 100, 80) == -1 && !mapper->GetPickedHit(), "hidden: nothing to pick");
  shown->VisibilityOn();
  win->Render();
  Check(mapper->Pick(ren, 100, 80) == 1, "shown again: picked again");
  ren->RemoveVolume(shown);
  win->Render();
  Check(mapper->Pick(ren, 100, 80) == -1, "removed: nothing to pick");
  ren->AddVolume(shown);
  win->Render();
  Check(mapper->Pick(ren, 100, 80) == 1, "added again: picked again");

  // Transparency: the outer shell half transparent; the pick names it (front-most contributor).
  table->SetOpacity(1, 0.4);
  win->Render();
  Check(mapper->Pick(ren, 100, 80) == 1, "through transparency: the front-most surface (outer shell)");
  // A clipping plane through the centre, facing the camera: the pick names the cut object.
  table->SetOpacity(1, 1.0);
  double c[3], d[3];
  src->GetOutput()->GetCenter(c);
  ren->GetActiveCamera()->GetDirectionOfProjection(d);
  vtkNew<vtkPlane> plane;
  plane->SetOrigin(c);
  plane->SetNormal(d); // keeps the half beyond the centre
  mapper->AddClippingPlane(plane);
  win->Render();
  const int cut = mapper->Pick(ren, 100, 80);
  std::printf("centre pixel through the clipping plane: label %d (%s)\n", cut, mapper->GetPickedName());
  Check(cut == 3, "through the clipping plane: the core's cut face");
  mapper->RemoveAllClippingPlanes();

  // Interactive level of detail: at 1e5 frames per second asked, the resolution drops to the
  // maximum image sample distance; when the window asks for still frames, full resolution.
  win->SetDesiredUpdateRate(1e5);
  win->Render();
  win->Render();
  std::printf("interactive image sample distance %.2f\n", mapper->GetLastImageSampleDistance());
  Check(mapper->GetLastImageSampleDistance() == mapper->GetMaximumImageSampleDistance(),
    "interaction lowers the resolution to the maximum image sample distance");
  Check(mapper->Pick(ren, 100, 80) == 1, "picking works on the coarse frame (the outer shell)");
  win->SetDesiredUpdateRate(0.0001);
  win->Render();
  Check(mapper->GetLastImageSampleDistance() == 1.0, "the still frame is at full resolution");

  // The window frame's work beyond the rays, which the interactive resolution leaves time for,
  // is measured: here a renderer that spends `elsewhere` seconds at its start (as other props
  // might), 200 ms first.
  double elsewhere = 0.2;
  vtkNew<vtkCallbackCommand> slow;
  slow->SetClientData(&elsewhere);
  slow->SetCallback([](vtkObject*, unsigned long, void* seconds, void*) {
    std::this_thread::sleep_for(std::chrono::duration<double>(*static_cast<double*>(seconds)));
  });
  auto timed = [&win] {
    const auto start = std::chrono::steady_clock::now();
    win->Render();
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  };
  const unsigned long slowTag = ren->AddObserver(vtkCommand::StartEvent, slow);
  const double frame = timed();
  const double overhead = mapper->GetLastWindowOverhead();
  std::printf("window frame %.1f ms: rays %.1f ms, beyond them %.1f ms\n", 1e3 * frame,
    1e3 * mapper->GetLastRenderTime(), 1e3 * overhead);
  Check(overhead >= 0.2, "the window's work beyond the rays includes the slow renderer's 200 ms");
  Check(overhead + mapper->GetLastRenderTime() <= frame + 1e-3, "the rays do not count as the window's work");
  ren->RemoveObserver(slowTag);
  win->Render();
  Check(mapper->GetLastWindowOverhead() < 0.2, "the next frame's measurement replaces it");

  // The same mapper in a second window, the two drawn in turn: each window's own work is
  // measured and used for its frames (the second's first frame started before it was observed).
  {
    vtkNew<vtkVolume> vol2;
    vol2->SetMapper(mapper);
    vtkNew<vtkRenderer> ren2;
    ren2->AddVolume(vol2);
    vtkNew<vtkRenderWindow> win2;
    win2->SetSize(120, 100);
    win2->AddRenderer(ren2);
    ren2->SetActiveCamera(ren->GetActiveCamera());
    const unsigned long tag = ren->AddObserver(vtkCommand::StartEvent, slow);
    for (int turn = 0; turn < 2; ++turn)
    {
      win->Render();
      Check(mapper->GetLastWindowOverhead() >= 0.2, "the slow window's work, between frames of another window");
      win2->Render();
      Check(turn == 0 || mapper->GetLastWindowOverhead() < 0.2, "the other window's own work");
    }
    ren->RemoveObserver(tag);
    // Eight frames of the window in a row without the mapper end the mapper's observation of
    // it (a volume hidden for fewer keeps the window's measure); drawn there again, the mapper
    // observes it again. (The window has no other observers.)
    auto observed = [&win2] {
      return win2->HasObserver(vtkCommand::StartEvent) && win2->HasObserver(vtkCommand::EndEvent);
    };
    Check(observed(), "the mapper observes the window it is drawn in");
    ren2->RemoveVolume(vol2);
    for (int frame = 1; frame <= 8; ++frame)
    {
      win2->Render();
      Check(observed() == (frame < 8), "observed for 7 frames without the mapper, not after the 8th");
    }
    ren2->AddVolume(vol2);
    win2->Render();
    win2->Render();
    Check(observed() && mapper->GetLastWindowOverhead() > 0, "drawn there again: observed and measured again");
    // Hidden for a frame, the volume keeps the window's measure.
    ren2->RemoveVolume(vol2);
    win2->Render();
    ren2->AddVolume(vol2);
    win2->Render();
    Check(mapper->GetLastWindowOverhead() > 0, "a frame without the mapper keeps the window's measure");
  }

  // The budget leaves the window's measured work its time. Rays made slow (many samples, as
  // many as keep a frame of this build under 0.25 s) so that they, not the window, take most
  // of a frame F. Asked for 1 / (2 F) frames per second, the rays have 1.8 F, enough for full
  // resolution; with a renderer that spends 2 F elsewhere only the floor of 0.3 F is left, and
  // the resolution drops by about sqrt(1 / 0.3).
  {
    const double sampleDistance = mapper->GetSampleDistance();
    const vtkTypeBool autoAdjust = mapper->GetAutoAdjustSampleDistances();
    mapper->AutoAdjustSampleDistancesOff();
    double sd = 0.004, f = 0;
    for (;;)
    {
      mapper->SetSampleDistance(sd);
      timed();
      f = timed();
      if (f <= 0.25 || sd >= sampleDistance)
        break;
      sd = std::min(sd * f / 0.15, sampleDistance);
    }
    std::printf("slow rays: sample distance %g, a still frame %.1f ms (rays %.1f ms)\n", sd, 1e3 * f,
      1e3 * mapper->GetLastRenderTime());
    Check(f < 0.5, "a frame under 0.5 s, so that the rate asked exceeds 1 per second");
    const double rate = 1.0 / (2.0 * f);
    win->SetDesiredUpdateRate(rate);
    win->Render();
    win->Render();
    const double quick = mapper->GetLastImageSampleDistance();
    std::printf("%.2f fps asked, the window's own work %.1f ms: rays %.1f ms at image sample distance %.2f\n", rate,
      1e3 * mapper->GetLastWindowOverhead(), 1e3 * mapper->GetLastRenderTime(), quick);
    elsewhere = 2.0 * f;
    const unsigned long tag = ren->AddObserver(vtkCommand::StartEvent, slow);
    win->Render(); // measures the window's 2 F
    win->Render(); // uses them
    const double slowed = mapper->GetLastImageSampleDistance();
    std::printf("with %.1f ms elsewhere: rays %.1f ms at image sample distance %.2f\n", 1e3 * elsewhere,
      1e3 * mapper->GetLastRenderTime(), slowed);
    Check(slowed > 1.2 * quick, "the window's own work lowers the interactive resolution");
    ren->RemoveObserver(tag);

    // Two renders of the mapper in one window (a second renderer showing the same view) share
    // the budget by their pixels: each has half the rays of one render alone, about sqrt(2)
    // its image sample distance. The rate asked leaves one render alone half its rays at full
    // resolution (over the floor while the window's work is below 2.5 times the rays'). The
    // time per ray the budget is divided by is measured as the frames go, and other work on
    // the machine moves it: the median of three rounds of both.
    const double maximum = mapper->GetMaximumImageSampleDistance();
    mapper->SetMaximumImageSampleDistance(16);
    win->SetDesiredUpdateRate(0.0001);
    win->Render();
    win->Render();
    const double rays = mapper->GetLastRenderTime(), beyond = mapper->GetLastWindowOverhead();
    win->SetDesiredUpdateRate(0.9 / (0.5 * rays + beyond));
    vtkNew<vtkVolume> vol2;
    vol2->SetMapper(mapper);
    vtkNew<vtkRenderer> ren2;
    ren2->AddVolume(vol2);
    ren2->SetActiveCamera(ren->GetActiveCamera());
    std::vector<double> ratios;
    for (int round = 0; round < 3; ++round)
    {
      win->Render(); // measures one render's pixels
      win->Render(); // uses them
      const double alone = mapper->GetLastImageSampleDistance();
      win->AddRenderer(ren2);
      win->Render(); // measures the two renders' pixels
      win->Render(); // shares the budget by them
      const double shared = mapper->GetLastImageSampleDistance();
      win->RemoveRenderer(ren2);
      std::printf("%.2f fps asked (full-resolution rays %.1f ms, the window's own work %.1f ms): image sample "
                  "distance %.2f alone, %.2f for each of two renders\n",
        win->GetDesiredUpdateRate(), 1e3 * rays, 1e3 * beyond, alone, shared);
      ratios.push_back(shared / alone);
    }
    std::sort(ratios.begin(), ratios.end());
    Check(ratios[1] > 1.2, "two renders in one window share the interactive budget");
    mapper->SetMaximumImageSampleDistance(maximum);
    win->SetDesiredUpdateRate(0.0001);
    mapper->SetSampleDistance(sampleDistance);
    mapper->SetAutoAdjustSampleDistances(autoAdjust);
  }

  mapper->AutoAdjustImageSampleDistanceOff();
  win->SetDesiredUpdateRate(1e5);
  win->Render();
  Check(mapper->GetLastImageSampleDistance() == 1.0, "AutoAdjustImageSampleDistance off: full resolution");

  // In a window too, a frame after a change of the data reports its rebuild (in (0, 0.5))
  // before its rays; aborted there, the frame draws nothing of the volume (nothing to pick)
  // and raises no error; the next frame rebuilds and draws it. (The source's new output also
  // makes the pipeline execute the mapper, which VTK announces with events of its own: a
  // StartEvent, ProgressEvent 0 and an EndEvent.)
  {
    win->SetDesiredUpdateRate(0.0001);
    avol::vtktest::FrameEvents log(mapper);
    // The rebuild's reports; the rays' come after them, above 0.5.
    auto rebuilding = [](double f) { return f > 0 && f < 0.5; };
    vtkNew<vtkCallbackCommand> errors;
    int errorCount = 0;
    errors->SetClientData(&errorCount);
    errors->SetCallback([](vtkObject*, unsigned long, void* count, void*) { ++*static_cast<int*>(count); });
    const unsigned long errorTag = mapper->AddObserver(vtkCommand::ErrorEvent, errors);
    // Whether the frame reported its rebuild, and then its rays.
    auto rebuilt = [&] { return std::any_of(log.Progress.begin(), log.Progress.end(), rebuilding); };
    auto raysAfter = [&] {
      const auto first = std::find_if(log.Progress.begin(), log.Progress.end(), rebuilding);
      return std::any_of(first, log.Progress.end(), [](double f) { return f > 0.5; });
    };
    const int builds = mapper->GetNumberOfDataBuilds();
    src->Modified();
    win->Render();
    Check(mapper->GetNumberOfDataBuilds() == builds + 1 && rebuilt() && raysAfter() &&
        log.Progress.back() == 1.0 && log.Starts == log.Ends,
      "a window frame after a data change reports its rebuild, then its rays");
    src->Modified();
    log.Clear();
    log.Abort = true; // at the rebuild's first report
    log.AbortFrom = 1e-12;
    log.AbortBelow = 0.5;
    win->Render();
    Check(rebuilt() && !raysAfter() && log.Starts == log.Ends && mapper->Pick(ren, 100, 80) == -1 &&
        errorCount == 0,
      "aborted in its rebuild, a window frame draws nothing of the volume, without an error");
    log.Clear();
    win->Render();
    Check(mapper->GetNumberOfDataBuilds() == builds + 2 && mapper->Pick(ren, 100, 80) == 1,
      "the next window frame rebuilds and draws the volume");
    mapper->RemoveObserver(errorTag);
  }
  return Failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
