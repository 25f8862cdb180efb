// attributedvolume-demo: renders the built-in phantom scene and (with mricron-data) the Colin27
// head through vtkAttributedVolumeMapper, classical next to reclassified, and writes PNGs and
// the frame times. Headless: it uses RenderToImage, so it needs no display.
//
//   attributedvolume-demo [--output out] [--size 512]
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkDirectory.h"
#include "vtkImageAppend.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPNGWriter.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

#include "avolScenes.h"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

namespace
{
constexpr int kMinSize = 16;
constexpr int kMaxSize = 16384;

void Usage(std::FILE* to, const char* program)
{
  std::fprintf(to,
    "usage: %s [--output DIR] [--size PIXELS]\n"
    "  --output DIR    folder of the PNGs (created if missing; default out)\n"
    "  --size PIXELS   width and height of the images, %d to %d (default 512)\n"
    "  --help          this text\n",
    program, kMinSize, kMaxSize);
}

/// The value of --size, or false (with a message) unless it is an integer in range.
bool ParseSize(const char* text, int& size)
{
  errno = 0;
  char* end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (!*text || errno != 0 || !end || *end != '\0')
  {
    std::fprintf(stderr, "--size: \"%s\" is not an integer\n", text);
    return false;
  }
  if (v < kMinSize || v > kMaxSize)
  {
    std::fprintf(stderr, "--size: %s is out of range [%d, %d]\n", text, kMinSize, kMaxSize);
    return false;
  }
  size = int(v);
  return true;
}

/// Renders `frames` times and returns the median ray-casting time (ms); the image of the last.
double Render(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol, int w, int h,
  vtkImageData* out, int frames = 3)
{
  std::vector<double> t;
  for (int f = 0; f < frames; ++f)
  {
    if (!m->RenderToImage(ren, vol, w, h, out))
    {
      return -1;
    }
    t.push_back(1000.0 * m->GetLastRenderTime());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

bool Save(const std::vector<vtkImageData*>& images, const std::string& path)
{
  vtkNew<vtkImageAppend> append;
  append->SetAppendAxis(0);
  for (vtkImageData* i : images)
  {
    append->AddInputData(i);
  }
  vtkNew<vtkPNGWriter> w;
  w->SetInputConnection(append->GetOutputPort());
  w->SetFileName(path.c_str());
  w->Write();
  if (w->GetErrorCode() != 0)
  {
    std::fprintf(stderr, "  could not write %s\n", path.c_str());
    return false;
  }
  std::printf("  wrote %s\n", path.c_str());
  return true;
}

struct Modes
{
  const char* Name;
  int Mode;
};
const Modes kModes[] = { { "classical voxel DDA", vtkAttributedVolumeMapper::VOXEL_DDA },
  { "point sampling, nearest label", vtkAttributedVolumeMapper::POINT_NEAREST },
  { "reclassification", vtkAttributedVolumeMapper::RECLASSIFY } };

/// Renders the scene in every mode side by side; prints times and their ratio to the DDA.
bool Compare(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol, int w, int h,
  const std::string& path)
{
  std::vector<vtkSmartPointer<vtkImageData>> images;
  double dda = 0;
  for (const Modes& mode : kModes)
  {
    m->SetRenderMode(mode.Mode);
    auto img = vtkSmartPointer<vtkImageData>::New();
    const double ms = Render(m, ren, vol, w, h, img);
    if (ms < 0)
    {
      return false;
    }
    dda = mode.Mode == vtkAttributedVolumeMapper::VOXEL_DDA ? ms : dda;
    std::printf("  %-32s %8.1f ms  (%.2fx the classical DDA; kernel %s)\n", mode.Name, ms,
      ms / dda, m->GetLastKernelName());
    images.push_back(img);
  }
  m->SetRenderModeToReclassify();
  return Save({ images[0], images[1], images[2] }, path);
}
} // namespace

int main(int argc, char* argv[])
{
  std::string out = "out";
  int size = 512;
  for (int i = 1; i < argc; ++i)
  {
    const bool hasValue = i + 1 < argc;
    if (!std::strcmp(argv[i], "--help") || !std::strcmp(argv[i], "-h"))
    {
      Usage(stdout, argv[0]);
      return 0;
    }
    else if ((!std::strcmp(argv[i], "--output") || !std::strcmp(argv[i], "--size")) && !hasValue)
    {
      std::fprintf(stderr, "%s needs a value\n", argv[i]);
      Usage(stderr, argv[0]);
      return 2;
    }
    else if (!std::strcmp(argv[i], "--output"))
    {
      out = argv[++i];
    }
    else if (!std::strcmp(argv[i], "--size"))
    {
      if (!ParseSize(argv[++i], size))
      {
        return 2;
      }
    }
    else
    {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      Usage(stderr, argv[0]);
      return 2;
    }
  }
  if (!vtkDirectory::MakeDirectory(out.c_str()))
  {
    std::fprintf(stderr, "cannot create the output folder %s\n", out.c_str());
    return 1;
  }
  bool ok = true;

  // 1. The phantom: nested shells, the outer one transparent, and a magnified comparison.
  {
    std::printf("Phantom: nested shells (radii 24, 16, 8 voxels), 64^3, %d x %d\n", size, size);
    vtkNew<vtkAnalyticPhantomSource> src;
    src->SetPresetToNestedShells();
    vtkNew<vtkAttributedObjectTable> table;
    // Touching ranges: the shells' levels 80, 160, 240 are separated at 40, 120, 200.
    table->SetObject(1, "outer shell", 40, 119.99, 0.55, 0.75, 0.95);
    table->SetOpacity(1, 0.35);
    table->SetObject(2, "middle shell", 120, 199.99, 0.95, 0.75, 0.45);
    table->SetObject(3, "core", 200, 255, 0.9, 0.3, 0.25);
    vtkNew<vtkAttributedVolumeMapper> m;
    m->SetInputConnection(src->GetOutputPort());
    m->SetObjectTable(table);
    vtkNew<vtkVolume> vol;
    vol->SetMapper(m);
    vtkNew<vtkRenderer> ren;
    ren->AddVolume(vol);
    src->Update();
    double c[3];
    src->GetOutput()->GetCenter(c);
    vtkCamera* cam = ren->GetActiveCamera();
    cam->SetFocalPoint(c);
    cam->SetPosition(c[0] - 90, c[1] - 110, c[2] + 70);
    cam->SetViewUp(0, 0, 1);
    cam->SetViewAngle(30);
    ren->ResetCameraClippingRange();
    vtkNew<vtkImageData> img;
    const double ms = Render(m, ren, vol, size, size, img);
    ok &= ms >= 0 && Save({ img }, out + "/phantom-shells.png");
    std::printf("  reclassification with a transparent shell: %.1f ms (kernel %s)\n", ms,
      m->GetLastKernelName());
    // Magnified: about 8 pixels per voxel on the middle shell's rim.
    table->SetVisibility(1, false);
    cam->ParallelProjectionOn();
    cam->SetParallelScale(size / 16.0);
    const double rim[3] = { c[0] - 10, c[1] - 12, c[2] };
    cam->SetFocalPoint(rim);
    cam->SetPosition(rim[0] - 90, rim[1] - 110, rim[2] + 70);
    ren->ResetCameraClippingRange();
    std::printf("Phantom, magnified (about 8 pixels per voxel):\n");
    ok &= Compare(m, ren, vol, size, size, out + "/phantom-compare.png");
  }

  // 2. The Colin27 head with the AAL atlas (paper fig. 7-9).
  const avol::scenes::Head head = avol::scenes::LoadColin27();
  if (!head.Image)
  {
    std::printf("Head: skipped, %s\n", head.Problem.c_str());
  }
  else
  {
    std::printf("Head: Colin27 ch2 + AAL (181 x 217 x 181), %d x %d\n", size, size);
    vtkNew<vtkAttributedObjectTable> table;
    avol::scenes::FillHeadTable(table);
    vtkNew<vtkAttributedVolumeMapper> m;
    m->SetInputData(head.Image);
    m->SetObjectTable(table);
    vtkNew<vtkVolume> vol;
    vol->SetMapper(m);
    vol->SetUserMatrix(head.IndexToRAS);
    vtkNew<vtkRenderer> ren;
    ren->AddVolume(vol);
    double b[6];
    vol->GetBounds(b);
    const double centre[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
    vtkCamera* cam = ren->GetActiveCamera();
    avol::scenes::LookFrom(cam, centre, "left", 600);
    cam->SetViewAngle(30);
    cam->Azimuth(-35);
    cam->Elevation(15);
    ren->ResetCameraClippingRange();
    vtkNew<vtkImageData> skin, brain;
    double ms = Render(m, ren, vol, size, size, skin);
    std::printf("  skin: %.1f ms (kernel %s)\n", ms, m->GetLastKernelName());
    table->SetVisibility(0, false);
    ms = Render(m, ren, vol, size, size, brain);
    std::printf("  brain regions, skin hidden: %.1f ms\n", ms);
    ok &= ms >= 0 && Save({ skin, brain }, out + "/head.png");
    // Magnified on the cortex (paper fig. 8/9).
    cam->Zoom(4.0);
    ren->ResetCameraClippingRange();
    std::printf("Head, magnified 4x on the brain surface:\n");
    ok &= Compare(m, ren, vol, size, size, out + "/head-compare.png");
  }
  return ok ? 0 : 1;
}
