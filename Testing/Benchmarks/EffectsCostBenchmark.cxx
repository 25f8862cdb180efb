// attributedvolume-effects-benchmark: what each effect costs, and that absent effects cost
// nothing (the effects issue: only the effects a scene calls for are simulated).
//
// Two scenes, the nested-shells phantom (96^3) and, with mricron-data, the Colin27 head
// (ch2 + AAL): a base frame (one headlight, opaque objects, no clipping) and the same frame
// with one effect added — four lights, shadows, a transparent object, a clipping plane, a
// cropping region, an RGB colour volume, a second classification volume, a manual object —
// and the base frame on the generic reference kernel. All rows of a scene are rendered
// interleaved frame by frame (RenderToImage, wall time), median of the timed frames; the ratio
// is to the base row of the same run. "Inert" rows add a feature that does nothing in the
// frame (a clipping plane that cuts nothing, a light of intensity 0, a hidden transparent
// object): they must cost what the base costs.
//
//   attributedvolume-effects-benchmark [--size N] [--frames N] [--no-head] [--smoke]
//
// --smoke: the phantom at 96 x 96, 3 frames; checks only that every row renders and reports
// its kernel (never a time bound).
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkLight.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"

#include "avolScenes.h"
#include "avolTiming.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace
{
using avol::timing::Clock;
using avol::timing::Median;
using avol::timing::Ms;

struct Scene
{
  std::string Name;
  vtkSmartPointer<vtkImageData> Image;
  vtkNew<vtkAttributedObjectTable> Table;
  vtkNew<vtkAttributedVolumeMapper> Mapper;
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkRenderer> Renderer;
  vtkIdType OuterLabel = 1; // the object made transparent / manual in those rows
  double Bounds[6];
};

/// One row: what it changes on the base set-up, and how to undo it.
struct Row
{
  std::string Name;
  std::function<void(Scene&)> Apply, Undo;
  std::vector<double> Ms;
  std::string Kernel;
  bool Ok = true;
};

/// A colour volume: RGB from the position (a smooth rainbow over the grid).
void AddColorArray(vtkImageData* image)
{
  int d[3];
  image->GetDimensions(d);
  vtkNew<vtkUnsignedCharArray> rgb;
  rgb->SetName("RGB");
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(vtkIdType(d[0]) * d[1] * d[2]);
  vtkIdType p = 0;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i, ++p)
      {
        const unsigned char c[3] = { static_cast<unsigned char>(255 * i / std::max(d[0] - 1, 1)),
          static_cast<unsigned char>(255 * j / std::max(d[1] - 1, 1)),
          static_cast<unsigned char>(255 * k / std::max(d[2] - 1, 1)) };
        rgb->SetTypedTuple(p, c);
      }
  image->GetPointData()->AddArray(rgb);
}

/// The gray values again under another name: the second classification volume.
void AddSecondModality(vtkImageData* image)
{
  vtkSmartPointer<vtkDataArray> copy;
  copy.TakeReference(image->GetPointData()->GetScalars()->NewInstance());
  copy->DeepCopy(image->GetPointData()->GetScalars());
  copy->SetName("Second");
  image->GetPointData()->AddArray(copy);
}

std::vector<Row> MakeRows()
{
  std::vector<Row> rows;
  auto add = [&rows](const std::string& name, std::function<void(Scene&)> apply, std::function<void(Scene&)> undo) {
    Row r;
    r.Name = name;
    r.Apply = std::move(apply);
    r.Undo = std::move(undo);
    rows.push_back(r);
  };
  auto none = [](Scene&) {};
  add("base: 1 headlight, opaque, no clipping", none, none);
  add("base on the generic reference kernel", [](Scene& x) { x.Mapper->UseReferenceKernelOn(); },
    [](Scene& x) { x.Mapper->UseReferenceKernelOff(); });
  auto lights = std::make_shared<std::vector<vtkSmartPointer<vtkLight>>>();
  add("+ 3 more lights (4 in all)",
    [lights](Scene& x) {
      const double c[3] = { 0.5 * (x.Bounds[0] + x.Bounds[1]), 0.5 * (x.Bounds[2] + x.Bounds[3]), 0.5 * (x.Bounds[4] + x.Bounds[5]) };
      const double offsets[3][3] = { { -300, 0, 200 }, { 300, 0, 200 }, { 0, -300, 300 } };
      for (const auto& o : offsets)
      {
        auto l = vtkSmartPointer<vtkLight>::New();
        l->SetLightTypeToSceneLight();
        l->SetPosition(c[0] + o[0], c[1] + o[1], c[2] + o[2]);
        l->SetFocalPoint(c);
        l->SetIntensity(0.5);
        x.Renderer->AddLight(l);
        lights->push_back(l);
      }
    },
    [lights](Scene& x) {
      for (auto& l : *lights)
        x.Renderer->RemoveLight(l);
      lights->clear();
    });
  add("+ shadows (headlight)", [](Scene& x) { x.Mapper->ShadowsOn(); }, [](Scene& x) { x.Mapper->ShadowsOff(); });
  add("+ transparency (outer object at 40%)", [](Scene& x) { x.Table->SetOpacity(x.OuterLabel, 0.4); },
    [](Scene& x) { x.Table->SetOpacity(x.OuterLabel, 1.0); });
  auto plane = vtkSmartPointer<vtkPlane>::New();
  add("+ clipping plane through the centre",
    [plane](Scene& x) {
      plane->SetOrigin(0.5 * (x.Bounds[0] + x.Bounds[1]), 0.5 * (x.Bounds[2] + x.Bounds[3]), 0.5 * (x.Bounds[4] + x.Bounds[5]));
      plane->SetNormal(0, 0, -1);
      x.Mapper->AddClippingPlane(plane);
    },
    [](Scene& x) { x.Mapper->RemoveAllClippingPlanes(); });
  add("+ cropping (one octant away)",
    [](Scene& x) {
      const double* b = x.Bounds;
      x.Mapper->CroppingOn();
      x.Mapper->SetCroppingRegionPlanes(b[0], 0.5 * (b[0] + b[1]), b[2], 0.5 * (b[2] + b[3]), b[4], 0.5 * (b[4] + b[5]));
      x.Mapper->SetCroppingRegionFlags(0x7ffffff & ~(1 << 0));
    },
    [](Scene& x) { x.Mapper->CroppingOff(); });
  add("+ RGB colour volume", [](Scene& x) { x.Mapper->SetColorArrayName("RGB"); },
    [](Scene& x) { x.Mapper->SetColorArrayName(nullptr); });
  add("+ second classification volume (outer object)",
    [](Scene& x) {
      x.Mapper->SetClassificationArrayName(1, "Second");
      x.Table->SetClassificationVolume(x.OuterLabel, 1);
    },
    [](Scene& x) {
      x.Table->SetClassificationVolume(x.OuterLabel, 0);
      x.Mapper->SetClassificationArrayName(1, nullptr);
    });
  add("+ manual object (outer, attribute interpolation)", [](Scene& x) { x.Table->SetManual(x.OuterLabel, true); },
    [](Scene& x) { x.Table->SetManual(x.OuterLabel, false); });
  // Inert features: present, but nothing for them to do in this frame.
  auto farPlane = vtkSmartPointer<vtkPlane>::New();
  add("inert: a clipping plane that cuts nothing",
    [farPlane](Scene& x) {
      farPlane->SetOrigin(x.Bounds[0] - 10, 0, 0);
      farPlane->SetNormal(1, 0, 0); // keeps everything beyond x = xmin - 10
      x.Mapper->AddClippingPlane(farPlane);
    },
    [](Scene& x) { x.Mapper->RemoveAllClippingPlanes(); });
  auto dark = vtkSmartPointer<vtkLight>::New();
  add("inert: a second light of intensity 0",
    [dark](Scene& x) {
      dark->SetIntensity(0);
      x.Renderer->AddLight(dark);
    },
    [dark](Scene& x) { x.Renderer->RemoveLight(dark); });
  add("inert: a transparent object, hidden",
    [](Scene& x) {
      x.Table->SetOpacity(x.OuterLabel, 0.4);
      x.Table->SetVisibility(x.OuterLabel, false);
    },
    [](Scene& x) {
      x.Table->SetOpacity(x.OuterLabel, 1.0);
      x.Table->SetVisibility(x.OuterLabel, true);
    });
  add("  (the base with that object hidden, opaque)", [](Scene& x) { x.Table->SetVisibility(x.OuterLabel, false); },
    [](Scene& x) { x.Table->SetVisibility(x.OuterLabel, true); });
  return rows;
}

void Run(Scene& s, int size, int frames)
{
  s.Mapper->SetObjectTable(s.Table);
  s.Mapper->SetInputDataObject(s.Image);
  s.Volume->SetMapper(s.Mapper);
  s.Renderer->AddVolume(s.Volume);
  s.Image->GetBounds(s.Bounds);
  std::vector<Row> rows = MakeRows();
  vtkNew<vtkImageData> out;
  for (int f = 0; f < frames + 1; ++f) // frame 0: warm-up (builds the acceleration structures)
  {
    for (Row& r : rows)
    {
      r.Apply(s);
      s.Renderer->ResetCameraClippingRange(s.Bounds);
      // An untimed frame first: a row that changes the classification rebuilds the active
      // cells and their bits once (the table-change row below shows that cost); the timed
      // frame is the effect's steady state.
      s.Mapper->RenderToImage(s.Renderer, s.Volume, size, size, out);
      const Clock::time_point t0 = Clock::now();
      const int ok = s.Mapper->RenderToImage(s.Renderer, s.Volume, size, size, out);
      const double ms = Ms(t0, Clock::now());
      r.Ok &= ok == 1;
      r.Kernel = s.Mapper->GetLastKernelName();
      if (f > 0)
        r.Ms.push_back(ms);
      r.Undo(s);
    }
  }
  // The cost of a table change itself: frames right after toggling one object's visibility.
  std::vector<double> changed;
  for (int f = 0; f < frames; ++f)
  {
    s.Table->SetVisibility(s.OuterLabel, f % 2 == 0);
    const Clock::time_point t0 = Clock::now();
    s.Mapper->RenderToImage(s.Renderer, s.Volume, size, size, out);
    changed.push_back(Ms(t0, Clock::now()));
  }
  s.Table->SetVisibility(s.OuterLabel, true);
  const double base = Median(rows[0].Ms);
  std::printf("\n## %s, %d x %d, median of %d frames\n\n", s.Name.c_str(), size, size, frames);
  std::printf("| row | frame ms | x base | kernel |\n|---|---|---|---|\n");
  for (const Row& r : rows)
  {
    std::printf("| %s | %.1f | %.2f | %s%s |\n", r.Name.c_str(), Median(r.Ms), Median(r.Ms) / base, r.Kernel.c_str(),
      r.Ok ? "" : " (FAILED to render)");
  }
  std::printf("| a frame right after toggling the outer object's visibility (rebuilds the active cells) | %.1f | %.2f | |\n",
    Median(changed), Median(changed) / base);
}
} // namespace

int main(int argc, char* argv[])
{
  int size = 512, frames = 7;
  bool head = true, smoke = false;
  for (int i = 1; i < argc; ++i)
  {
    if (!std::strcmp(argv[i], "--size") && i + 1 < argc)
      size = std::max(16, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--frames") && i + 1 < argc)
      frames = std::max(1, std::atoi(argv[++i]));
    else if (!std::strcmp(argv[i], "--no-head"))
      head = false;
    else if (!std::strcmp(argv[i], "--smoke"))
      smoke = true;
    else
    {
      std::fprintf(stderr, "usage: %s [--size N] [--frames N] [--no-head] [--smoke]\n", argv[0]);
      return 2;
    }
  }
  if (smoke)
  {
    size = 96;
    frames = 3;
    head = false;
  }
  std::printf("# What each effect costs (vtkAttributedVolumeMapper, RenderToImage)\n");
  bool ok = true;
  {
    Scene s;
    s.Name = "nested shells phantom (96^3)";
    vtkNew<vtkAnalyticPhantomSource> src;
    src->SetDimensions(96, 96, 96);
    src->SetPresetToNestedShells();
    src->Update();
    s.Image = src->GetOutput();
    AddColorArray(s.Image);
    AddSecondModality(s.Image);
    s.Table->SetObject(1, "outer", 40, 119.99, 0.55, 0.75, 0.95);
    s.Table->SetObject(2, "middle", 120, 199.99, 0.95, 0.75, 0.45);
    s.Table->SetObject(3, "core", 200, 255, 0.9, 0.3, 0.25);
    s.Renderer->ResetCamera(s.Image->GetBounds());
    s.Renderer->GetActiveCamera()->Azimuth(30);
    s.Renderer->GetActiveCamera()->Elevation(20);
    s.Renderer->GetActiveCamera()->Zoom(1.3);
    Run(s, size, frames);
    ok &= s.Mapper->GetLastNumberOfHits() > 0;
  }
  if (head)
  {
    avol::scenes::Head h = avol::scenes::LoadColin27();
    if (!h.Problem.empty())
    {
      std::printf("\n(no head scene: %s)\n", h.Problem.c_str());
    }
    else
    {
      Scene s;
      s.Name = "Colin27 head, skin and 116 AAL regions";
      s.Image = h.Image;
      AddColorArray(s.Image);
      AddSecondModality(s.Image);
      avol::scenes::FillHeadTable(s.Table);
      s.OuterLabel = 0; // the skin
      double b[6], c[3];
      s.Image->GetBounds(b);
      for (int a = 0; a < 3; ++a)
        c[a] = 0.5 * (b[2 * a] + b[2 * a + 1]);
      avol::scenes::LookFrom(s.Renderer->GetActiveCamera(), c, "left", 2.5 * (b[1] - b[0]));
      Run(s, size, frames);
    }
  }
  return ok ? 0 : 1;
}
