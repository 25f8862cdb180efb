// The volume and opaque polygonal geometry hide each other correctly in both directions: a
// polygonal probe (a cylinder) pierces a labelled sphere, a plane stands behind it. Checks the
// z-buffer numbers and a regression image:
//  - where the probe is in front of the sphere, the probe's depth stays;
//  - where the sphere is in front of the plane, the sphere's depth is written;
//  - the depth the mapper writes equals the exact depth of the subvoxel surface (headless path);
//  - a translucent volume writes no depth: a second volume behind it shows through;
//  - inside vtkSSAOPass (a pass with its own framebuffer) the frame finds the same surfaces;
//  - inside a pass whose framebuffer is multisampled (its depth cannot be read) the mapper
//    raises an error its own ErrorEvent observers see;
//  - with depth peeling for volumes the volume is cast once and drawn after the peeling.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkActor.h"
#include "vtkActor2D.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCameraPass.h"
#include "vtkCommand.h"
#include "vtkCullerCollection.h"
#include "vtkCylinderSource.h"
#include "vtkFloatArray.h"
#include "vtkFrustumCoverageCuller.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkOpenGLFramebufferObject.h"
#include "vtkOpenGLRenderWindow.h"
#include "vtkOpenGLState.h"
#include "vtkPlaneSource.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkPolyDataMapper.h"
#include "vtkPolyDataMapper2D.h"
#include "vtkProperty.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderState.h"
#include "vtkRenderStepsPass.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkSSAOPass.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace
{
/// The scene's usual steps, drawn into a 4x multisampled framebuffer of the pass's own (then
/// discarded): the framebuffer the volume's rays would need the depth of cannot be read.
class MultisampledPass : public vtkRenderPass
{
public:
  static MultisampledPass* New();
  vtkTypeMacro(MultisampledPass, vtkRenderPass);
  void Render(const vtkRenderState* s) override
  {
    vtkOpenGLRenderWindow* win = vtkOpenGLRenderWindow::SafeDownCast(s->GetRenderer()->GetRenderWindow());
    int w = 0, h = 0;
    s->GetRenderer()->GetTiledSize(&w, &h);
    vtkOpenGLState* state = win->GetState();
    state->PushFramebufferBindings();
    if (!this->Framebuffer->GetFBOIndex())
    {
      this->Framebuffer->SetContext(win);
      this->Complete = this->Framebuffer->PopulateFramebuffer(w, h, false, 1, VTK_UNSIGNED_CHAR, true, 24, 4);
    }
    this->Framebuffer->Bind();
    this->Framebuffer->ActivateDrawBuffer(0);
    this->Camera->Render(s);
    state->PopFramebufferBindings();
    this->NumberOfRenderedProps = this->Camera->GetNumberOfRenderedProps();
  }
  void ReleaseGraphicsResources(vtkWindow* w) override
  {
    this->Camera->ReleaseGraphicsResources(w);
    this->Framebuffer->ReleaseGraphicsResources(w);
  }
  bool Complete = false;

protected:
  MultisampledPass() { this->Camera->SetDelegatePass(this->Steps); }
  vtkNew<vtkRenderStepsPass> Steps;
  vtkNew<vtkCameraPass> Camera;
  vtkNew<vtkOpenGLFramebufferObject> Framebuffer;
};
vtkStandardNewMacro(MultisampledPass);
} // namespace

int TestAttributedVolumeMapperIntermixed(int argc, char* argv[])
{
  vtkNew<vtkAnalyticPhantomSource> src;
  src->SetDimensions(40, 40, 40);
  src->SetPresetToSphere(12);
  src->Update();
  double c[3];
  src->GetOutput()->GetCenter(c);
  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "sphere", 100, 255, 0.9, 0.85, 0.6);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputConnection(src->GetOutputPort());
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);

  // A slanted probe: its left end pokes out of the sphere's front, its right end is inside.
  vtkNew<vtkCylinderSource> cyl;
  cyl->SetRadius(3);
  cyl->SetHeight(44);
  cyl->SetResolution(32);
  cyl->SetCenter(0, 0, 0);
  vtkNew<vtkPolyDataMapper> cm;
  cm->SetInputConnection(cyl->GetOutputPort());
  vtkNew<vtkActor> probe;
  probe->SetMapper(cm);
  probe->SetPosition(c[0], c[1] + 6, c[2]);
  probe->RotateZ(75); // the cylinder's axis is y: turn it toward x, slanted toward the camera
  probe->GetProperty()->SetColor(0.2, 0.5, 0.95);
  // A plane behind the sphere (the camera looks along -y).
  vtkNew<vtkPlaneSource> plane;
  plane->SetOrigin(c[0] - 30, c[1] - 20, c[2] - 30);
  plane->SetPoint1(c[0] + 30, c[1] - 20, c[2] - 30);
  plane->SetPoint2(c[0] - 30, c[1] - 20, c[2] + 30);
  vtkNew<vtkPolyDataMapper> pm;
  pm->SetInputConnection(plane->GetOutputPort());
  vtkNew<vtkActor> wall;
  wall->SetMapper(pm);
  wall->GetProperty()->SetColor(0.4, 0.8, 0.4);

  vtkNew<vtkRenderer> ren;
  ren->SetBackground(0.1, 0.1, 0.15);
  ren->AddActor(probe);
  ren->AddActor(wall);
  ren->AddVolume(vol);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->SetFocalPoint(c);
  cam->SetPosition(c[0] + 10, c[1] + 90, c[2] + 25);
  cam->SetViewUp(0, 0, 1);
  cam->SetViewAngle(30);
  ren->ResetCameraClippingRange();
  vtkNew<vtkRenderWindow> win;
  win->SetSize(300, 300);
  win->SetMultiSamples(0);
  win->AddRenderer(ren);
  win->Render();

  bool ok = true;
  // Reference depths: the volume alone (headless), the scene without the volume.
  vtkNew<vtkImageData> alone;
  mapper->RenderToImage(ren, vol, 300, 300, alone);
  const float* volumeDepth =
    vtkFloatArray::SafeDownCast(alone->GetPointData()->GetArray("Depth"))->GetPointer(0);
  std::vector<float> scene(300 * 300);
  win->GetZbufferData(0, 0, 299, 299, scene.data());
  vol->VisibilityOff();
  win->Render();
  std::vector<float> geometry(300 * 300);
  win->GetZbufferData(0, 0, 299, 299, geometry.data());
  vol->VisibilityOn();
  win->Render();

  int inFront = 0, behind = 0, mismatches = 0;
  for (int p = 0; p < 300 * 300; ++p)
  {
    const float v = volumeDepth[p], g = geometry[p], s = scene[p];
    if (v >= 1.f)
    {
      mismatches += std::fabs(s - g) > 1e-6f; // no volume surface: the geometry's depth
      continue;
    }
    if (v < g - 1e-4f)
    {
      ++inFront; // the sphere hides the wall (or the probe): its depth is written
      mismatches += std::fabs(s - v) > 2e-5f;
    }
    else if (g < v - 1e-4f)
    {
      ++behind; // the probe in front of the sphere: the probe's depth stays
      mismatches += std::fabs(s - g) > 1e-6f;
    }
  }
  std::printf("sphere in front: %d pixels, geometry in front: %d pixels, depth mismatches: %d\n",
    inFront, behind, mismatches);
  ok &= inFront > 5000 && behind > 500 && mismatches < 20;
  const int result = vtkRegressionTestImageThreshold(win, 0.05);

  // The window's depth is read only when something may have drawn there before the volume.
  auto check = [&ok](bool pass, const char* what) {
    std::printf("%s: %s\n", pass ? "ok" : "FAILED", what);
    ok &= pass;
  };
  check(mapper->GetLastDepthRead(), "with the probe and the wall the depth is read");
  auto buffers = [&win](std::vector<float>& z, std::vector<unsigned char>& rgb) {
    z.resize(300 * 300);
    win->GetZbufferData(0, 0, 299, 299, z.data());
    unsigned char* pixels = win->GetPixelData(0, 0, 299, 299, 0);
    rgb.assign(pixels, pixels + 300 * 300 * 3);
    delete[] pixels;
  };
  // Inside a render pass that draws into a framebuffer of its own (vtkSSAOPass's G-buffer) the
  // rays stop at that framebuffer's geometry: the window's depth is stale there (the volume
  // found no surface at all). The frame's hits and the depth it leaves are those of the plain
  // frame (SSAO only darkens colours).
  {
    std::vector<float> plainZ, ssaoZ;
    std::vector<unsigned char> plainRgb, ssaoRgb;
    buffers(plainZ, plainRgb);
    const vtkTypeUInt64 plainHits = mapper->GetLastNumberOfHits();
    vtkNew<vtkRenderStepsPass> steps;
    vtkNew<vtkSSAOPass> ssao;
    ssao->SetDelegatePass(steps);
    ssao->SetRadius(2.0);
    ssao->BlurOff();
    ren->SetPass(ssao);
    win->Render();
    const vtkTypeUInt64 ssaoHits = mapper->GetLastNumberOfHits();
    buffers(ssaoZ, ssaoRgb);
    ren->SetPass(nullptr);
    int depthMismatches = 0;
    for (int p = 0; p < 300 * 300; ++p)
    {
      depthMismatches += std::fabs(ssaoZ[p] - plainZ[p]) > 1e-6f;
    }
    std::printf("vtkSSAOPass: %llu hits (plain frame %llu), %d depth mismatches\n",
      static_cast<unsigned long long>(ssaoHits), static_cast<unsigned long long>(plainHits), depthMismatches);
    check(ssaoHits == plainHits && plainHits > 5000, "with vtkSSAOPass the rays find the plain frame's surfaces");
    check(depthMismatches < 20, "with vtkSSAOPass the volume's depth is that of the plain frame");
    win->Render();
  }
  // A pass whose framebuffer is multisampled: its depth cannot be read, and the mapper says so
  // through its own ErrorEvent (the error is the private display object's, which nobody
  // observes: it was only printed).
  {
    std::vector<std::string> errors;
    vtkNew<vtkCallbackCommand> collect;
    collect->SetClientData(&errors);
    collect->SetCallback([](vtkObject*, unsigned long, void* list, void* message) {
      static_cast<std::vector<std::string>*>(list)->push_back(static_cast<const char*>(message));
    });
    const unsigned long tag = mapper->AddObserver(vtkCommand::ErrorEvent, collect);
    vtkNew<MultisampledPass> pass;
    ren->SetPass(pass);
    win->Render();
    ren->SetPass(nullptr);
    mapper->RemoveObserver(tag);
    pass->ReleaseGraphicsResources(win);
    const bool said = errors.size() == 1 && errors[0].find("multisampled") != std::string::npos;
    std::printf("multisampled pass framebuffer (complete: %d): %zu errors on the mapper%s%s\n", int(pass->Complete),
      errors.size(), errors.empty() ? "" : ": ", errors.empty() ? "" : errors[0].c_str());
    check(pass->Complete, "the test pass's multisampled framebuffer is complete");
    check(said, "a pass framebuffer whose depth cannot be read raises an error on the mapper");
    check(!mapper->GetLastDepthRead(), "and its frame read no depth");
    win->Render();
  }
  // Dual depth peeling of volumes (UseDepthPeelingForVolumes, with translucent geometry)
  // renders volumes once per peel with shaders of its own: the volume was cast six times a
  // frame and came out striped. It is rendered once, after the peeling: the image of the same
  // scene peeled without the option.
  {
    vtkNew<vtkPlaneSource> veil;
    veil->SetOrigin(c[0] - 8, c[1] + 30, c[2] - 8);
    veil->SetPoint1(c[0] + 25, c[1] + 30, c[2] - 8);
    veil->SetPoint2(c[0] - 8, c[1] + 30, c[2] + 25);
    vtkNew<vtkPolyDataMapper> veilMapper;
    veilMapper->SetInputConnection(veil->GetOutputPort());
    vtkNew<vtkActor> glassPlane;
    glassPlane->SetMapper(veilMapper);
    glassPlane->GetProperty()->SetColor(0.2, 0.9, 0.3);
    glassPlane->GetProperty()->SetOpacity(0.5);
    ren->AddActor(glassPlane);
    ren->UseDepthPeelingOn();
    ren->SetMaximumNumberOfPeels(4);
    ren->SetOcclusionRatio(0);
    int casts = 0;
    vtkNew<vtkCallbackCommand> counter;
    counter->SetClientData(&casts);
    counter->SetCallback([](vtkObject*, unsigned long, void* n, void*) { ++*static_cast<int*>(n); });
    const unsigned long tag = mapper->AddObserver(vtkCommand::StartEvent, counter);
    std::vector<float> peeledZ, volumesZ;
    std::vector<unsigned char> peeledRgb, volumesRgb;
    win->Render();
    buffers(peeledZ, peeledRgb);
    ren->UseDepthPeelingForVolumesOn();
    casts = 0;
    win->Render();
    buffers(volumesZ, volumesRgb);
    const int castsPerFrame = casts;
    mapper->RemoveObserver(tag);
    int differing = 0;
    for (std::size_t k = 0; k < peeledRgb.size(); ++k)
    {
      differing += std::abs(int(peeledRgb[k]) - int(volumesRgb[k])) > 2;
    }
    std::printf("depth peeling for volumes: %d ray casts a frame, %d colour values differ from peeling without it\n",
      castsPerFrame, differing);
    check(castsPerFrame == 1, "depth peeling for volumes casts the rays once a frame");
    check(differing == 0 && peeledZ == volumesZ, "and gives the image of peeling without it");
    // One mapper for two volumes: each is rendered after the peeling (the second was lost).
    vtkNew<vtkVolume> twin;
    twin->SetMapper(mapper);
    twin->SetPosition(-22, 0, 0);
    ren->AddVolume(twin);
    ren->UseDepthPeelingForVolumesOff();
    win->Render();
    buffers(peeledZ, peeledRgb);
    ren->UseDepthPeelingForVolumesOn();
    win->Render();
    buffers(volumesZ, volumesRgb);
    ren->RemoveVolume(twin);
    differing = 0;
    for (std::size_t k = 0; k < peeledRgb.size(); ++k)
    {
      differing += std::abs(int(peeledRgb[k]) - int(volumesRgb[k])) > 2;
    }
    check(differing == 0 && peeledZ == volumesZ, "two volumes of one mapper: both drawn after the peeling");
    ren->UseDepthPeelingForVolumesOff();
    ren->UseDepthPeelingOff();
    ren->RemoveActor(glassPlane);
    win->Render();
  }
  // The window frame's image (48 bytes a pixel, and the depth read) is part of the extra memory.
  const vtkTypeUInt64 frameBytes = mapper->GetFrameMemorySize();
  check(frameBytes == 300u * 300u * (48u + 2 * 4u) && mapper->GetExtraMemorySize() > frameBytes,
    "the frame's image is counted in the extra memory");
  probe->VisibilityOff();
  wall->VisibilityOff();
  win->Render();
  check(!mapper->GetLastDepthRead(), "the volume alone (the actors hidden) reads no depth");
  check(mapper->GetFrameMemorySize() == 300u * 300u * 48u, "and keeps no depth buffers");
  // Its frame is the one a read would give: an empty actor (drawing nothing, but rendered)
  // forces the read; colour and depth must stay the same, bit for bit.
  std::vector<float> solo, forced;
  std::vector<unsigned char> soloRgb, forcedRgb;
  buffers(solo, soloRgb);
  vtkNew<vtkPolyData> nothing;
  vtkNew<vtkPolyDataMapper> nothingMapper;
  nothingMapper->SetInputData(nothing);
  vtkNew<vtkActor> empty;
  empty->SetMapper(nothingMapper);
  ren->AddActor(empty);
  ren->GetCullers()->RemoveAllItems(); // the frustum culler drops a prop without bounds
  win->Render();
  check(mapper->GetLastDepthRead(), "an empty actor rendered before the volume makes it read");
  buffers(forced, forcedRgb);
  check(solo == forced && soloRgb == forcedRgb, "the frame without the read equals the read's");
  ren->RemoveActor(empty);
  int soloMismatches = 0;
  for (int p = 0; p < 300 * 300; ++p)
  {
    soloMismatches += std::fabs(solo[p] - std::min(volumeDepth[p], 1.f)) > 2e-5f;
  }
  std::printf("volume alone: %d depth mismatches\n", soloMismatches);
  check(soloMismatches < 20, "the volume alone writes its own depth");
  // A 2D actor may draw 3D parts in the opaque pass (a caption's leader): it counts.
  vtkNew<vtkPolyDataMapper2D> overlayMapper;
  overlayMapper->SetInputConnection(plane->GetOutputPort());
  vtkNew<vtkActor2D> overlay;
  overlay->SetMapper(overlayMapper);
  ren->AddActor2D(overlay);
  win->Render();
  check(mapper->GetLastDepthRead(), "a 2D actor makes the depth read");
  ren->RemoveActor2D(overlay);
  win->Render();
  check(!mapper->GetLastDepthRead(), "without it, no read again");
  ren->PreserveDepthBufferOn();
  win->Render();
  check(mapper->GetLastDepthRead(), "a renderer that preserves the depth buffer makes it read");
  ren->PreserveDepthBufferOff();
  win->EraseOff();
  win->Render();
  check(mapper->GetLastDepthRead(), "a window that does not erase makes it read");
  win->EraseOn();
  ren->EraseOff();
  win->Render();
  check(mapper->GetLastDepthRead(), "a renderer that does not erase makes it read");
  ren->EraseOn();
  // A second attributed volume: the first renders before it (and reads nothing), the second
  // after the first (and reads).
  vtkNew<vtkAttributedVolumeMapper> second;
  second->SetInputConnection(src->GetOutputPort());
  second->SetObjectTable(table);
  vtkNew<vtkVolume> other;
  other->SetMapper(second);
  other->SetPosition(0, -60, 0);
  ren->AddVolume(other);
  win->Render();
  check(!mapper->GetLastDepthRead() && second->GetLastDepthRead(),
    "of two volumes the second reads the depth");

  // A translucent volume writes no depth (as VTK's own volumes): an opaque volume behind it,
  // drawn after it, shows through it (its rays used to stop at the translucent surface).
  vtkNew<vtkAttributedObjectTable> glass;
  glass->SetObject(1, "glass", 100, 255, 0.9, 0.85, 0.6);
  glass->SetOpacity(1, 0.4);
  mapper->SetObjectTable(glass);
  other->SetPosition(0, -30, 0);
  vtkNew<vtkImageData> behindAlone;
  second->RenderToImage(ren, other, 300, 300, behindAlone);
  const float* behindDepth =
    vtkFloatArray::SafeDownCast(behindAlone->GetPointData()->GetArray("Depth"))->GetPointer(0);
  other->VisibilityOff();
  win->Render();
  std::vector<float> glassZ, bothZ, sortedZ, reorderedZ;
  std::vector<unsigned char> glassRgb, bothRgb, sortedRgb, reorderedRgb;
  buffers(glassZ, glassRgb);
  other->VisibilityOn();
  win->Render();
  buffers(bothZ, bothRgb);
  int covered = 0, seen = 0, glassDepths = 0;
  for (int p = 0; p < 300 * 300; ++p)
  {
    glassDepths += volumeDepth[p] < 1.f && glassZ[p] < 1.f;
    if (volumeDepth[p] < 1.f && behindDepth[p] < 1.f)
    {
      ++covered;
      bool differs = false;
      for (int k = 0; k < 3; ++k)
      {
        differs |= std::abs(int(bothRgb[3 * p + k]) - int(glassRgb[3 * p + k])) > 8;
      }
      seen += differs;
    }
  }
  std::printf("translucent volume: %d pixels wrote depth; the volume behind it: %d of %d pixels seen\n",
    glassDepths, seen, covered);
  check(glassDepths == 0, "a translucent volume writes no depth");
  check(covered > 1000 && seen > covered * 9 / 10, "an opaque volume behind a translucent one shows through it");
  // Drawn back to front (the renderer's culler sorts them), the translucent one in front is
  // composited over the other: the image of the volumes added in that order.
  vtkNew<vtkFrustumCoverageCuller> sorter;
  sorter->SetSortingStyleToBackToFront();
  ren->GetCullers()->AddItem(sorter);
  win->Render();
  buffers(sortedZ, sortedRgb);
  ren->GetCullers()->RemoveAllItems();
  ren->RemoveVolume(vol);
  ren->AddVolume(vol); // now after `other`
  win->Render();
  buffers(reorderedZ, reorderedRgb);
  check(sortedRgb == reorderedRgb && sortedZ == reorderedZ && sortedRgb != bothRgb,
    "sorted back to front, the translucent volume in front is composited over the other");
  return ok && result == vtkRegressionTester::PASSED ? EXIT_SUCCESS : EXIT_FAILURE;
}
