// The optional effects, each in its own viewport of one window (regression image), and each
// paid for only where the scene has it:
//   (1) shadows of a sphere on a wall object,  (2) four coloured lights,
//   (3) a transparent shell over an opaque core, (4) a clipping plane and cropping cutting the
//   shells (cut faces in the objects' colours).
// For every scene: the counters of the effects it lacks are zero, of those it has non-zero; and
// the specialized kernel equals the generic reference kernel (positions within 1e-5 voxel,
// colours within 1/255).
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkLight.h"
#include "vtkNew.h"
#include "vtkPlane.h"
#include "vtkPointData.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

namespace
{
struct Viewport
{
  vtkNew<vtkAnalyticPhantomSource> Source;
  vtkNew<vtkAttributedObjectTable> Table;
  vtkNew<vtkAttributedVolumeMapper> Mapper;
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkRenderer> Renderer;

  Viewport(double x0, double y0, double x1, double y1)
  {
    this->Mapper->SetInputConnection(this->Source->GetOutputPort());
    this->Mapper->SetObjectTable(this->Table);
    this->Volume->SetMapper(this->Mapper);
    this->Renderer->AddVolume(this->Volume);
    this->Renderer->SetViewport(x0, y0, x1, y1);
    this->Renderer->SetBackground(0.12, 0.12, 0.15);
  }

  void Look(double dx, double dy, double dz)
  {
    this->Source->Update();
    double c[3];
    this->Source->GetOutput()->GetCenter(c);
    vtkCamera* cam = this->Renderer->GetActiveCamera();
    cam->SetFocalPoint(c);
    cam->SetPosition(c[0] + dx, c[1] + dy, c[2] + dz);
    cam->SetViewUp(0, 0, 1);
    cam->SetViewAngle(30);
    this->Renderer->ResetCameraClippingRange();
  }
};

bool Check(bool ok, const std::string& what)
{
  if (!ok)
  {
    std::printf("FAILED: %s\n", what.c_str());
  }
  return ok;
}

/// Specialized vs reference kernel on the headless path.
bool SameAsReference(Viewport& v, const char* name)
{
  vtkNew<vtkImageData> fast, ref;
  v.Mapper->UseReferenceKernelOff();
  v.Mapper->RenderToImage(v.Renderer, v.Volume, 96, 96, fast);
  const std::string kernel = v.Mapper->GetLastKernelName();
  v.Mapper->UseReferenceKernelOn();
  v.Mapper->RenderToImage(v.Renderer, v.Volume, 96, 96, ref);
  v.Mapper->UseReferenceKernelOff();
  auto* fp = vtkDoubleArray::SafeDownCast(fast->GetPointData()->GetArray("Position"));
  auto* rp = vtkDoubleArray::SafeDownCast(ref->GetPointData()->GetArray("Position"));
  auto* fc = vtkUnsignedCharArray::SafeDownCast(fast->GetPointData()->GetArray("Color"));
  auto* rc = vtkUnsignedCharArray::SafeDownCast(ref->GetPointData()->GetArray("Color"));
  double dp = 0;
  int dc = 0;
  for (vtkIdType i = 0; i < fp->GetNumberOfValues(); ++i)
  {
    dp = std::max(dp, std::fabs(fp->GetValue(i) - rp->GetValue(i)));
  }
  for (vtkIdType i = 0; i < fc->GetNumberOfValues(); ++i)
  {
    dc = std::max(dc, std::abs(int(fc->GetValue(i)) - int(rc->GetValue(i))));
  }
  std::printf("%-12s kernel %-28s vs reference: max position difference %.2e, colour %d/255\n",
    name, kernel.c_str(), dp, dc);
  return Check(dp <= 1e-5 && dc <= 1, std::string(name) + ": specialized kernel equals the reference");
}
} // namespace

int TestAttributedVolumeMapperEffects(int argc, char* argv[])
{
  bool ok = true;
  vtkNew<vtkRenderWindow> win;
  win->SetSize(400, 400);
  win->SetMultiSamples(0);

  // (1) Shadows: a sphere in front of a wall, lit from the upper left.
  Viewport shadows(0, 0.5, 0.5, 1);
  {
    const double wallCentre[3] = { 32, 50, 32 }, wallHalf[3] = { 30, 3, 30 }, none[3] = { 0, 0, 0 };
    shadows.Source->AddBox(2, 120, wallCentre, wallHalf, none);
    shadows.Source->AddSphere(1, 200, 30.3, 28.8, 33.4, 11);
    shadows.Table->SetObject(1, "sphere", 160, 255, 0.95, 0.7, 0.4);
    shadows.Table->SetObject(2, "wall", 60, 159.99, 0.8, 0.8, 0.85);
    shadows.Mapper->ShadowsOn();
    shadows.Look(0, -170, 20);
    vtkNew<vtkLight> light;
    light->SetLightTypeToSceneLight();
    light->SetPosition(-60, -100, 90);
    light->SetFocalPoint(32, 32, 32);
    shadows.Renderer->AddLight(light);
    win->AddRenderer(shadows.Renderer);
  }
  // (2) Four coloured lights on a torus.
  Viewport lights(0.5, 0.5, 1, 1);
  {
    lights.Source->SetPresetToTorus();
    lights.Table->SetObject(1, "torus", 100, 255, 1, 1, 1);
    lights.Look(-40, -120, 90);
    const double colours[4][3] = { { 1, 0.3, 0.3 }, { 0.3, 1, 0.3 }, { 0.3, 0.4, 1 }, { 0.8, 0.8, 0.8 } };
    const double positions[4][3] = { { -100, 0, 60 }, { 100, 0, 60 }, { 0, -100, 60 }, { 0, 0, 150 } };
    for (int l = 0; l < 4; ++l)
    {
      vtkNew<vtkLight> light;
      light->SetLightTypeToSceneLight();
      light->SetPosition(positions[l]);
      light->SetFocalPoint(32, 32, 32);
      light->SetColor(colours[l][0], colours[l][1], colours[l][2]);
      light->SetIntensity(0.6);
      lights.Renderer->AddLight(light);
    }
    win->AddRenderer(lights.Renderer);
  }
  // (3) Transparency: the outer shell at 35% over the middle shell and the core.
  Viewport glass(0, 0, 0.5, 0.5);
  {
    glass.Source->SetPresetToNestedShells();
    glass.Table->SetObject(1, "outer", 40, 119.99, 0.55, 0.75, 0.95);
    glass.Table->SetOpacity(1, 0.35);
    glass.Table->SetObject(2, "middle", 120, 199.99, 0.95, 0.75, 0.45);
    glass.Table->SetOpacity(2, 0.5);
    glass.Table->SetObject(3, "core", 200, 255, 0.9, 0.3, 0.25);
    glass.Look(-90, -110, 70);
    win->AddRenderer(glass.Renderer);
  }
  // (4) A clipping plane through the shells, and cropping away one octant.
  Viewport cut(0.5, 0, 1, 0.5);
  {
    cut.Source->SetPresetToNestedShells();
    cut.Table->SetObject(1, "outer", 40, 119.99, 0.55, 0.75, 0.95);
    cut.Table->SetObject(2, "middle", 120, 199.99, 0.95, 0.75, 0.45);
    cut.Table->SetObject(3, "core", 200, 255, 0.9, 0.3, 0.25);
    cut.Look(-90, -110, 70);
    vtkNew<vtkPlane> plane;
    plane->SetOrigin(32, 32, 40);
    plane->SetNormal(0, 0, -1); // keep z <= 40
    cut.Mapper->AddClippingPlane(plane);
    cut.Mapper->CroppingOn();
    cut.Mapper->SetCroppingRegionPlanes(32, 64, 32, 64, 0, 64);
    // Every region but the column x < 32, y < 32 (regions 0, 9, 18: the octants facing us).
    cut.Mapper->SetCroppingRegionFlags(0x7ffffff & ~((1 << 0) | (1 << 9) | (1 << 18)));
    win->AddRenderer(cut.Renderer);
  }
  win->Render();

  // Counters: each effect is paid only where the scene has it.
  Viewport* all[4] = { &shadows, &lights, &glass, &cut };
  const char* names[4] = { "shadows", "four lights", "transparency", "clipping" };
  vtkNew<vtkImageData> img;
  for (int v = 0; v < 4; ++v)
  {
    vtkAttributedVolumeMapper* m = all[v]->Mapper;
    ok &= Check(m->RenderToImage(all[v]->Renderer, all[v]->Volume, 96, 96, img) == 1, names[v]);
    std::printf("%-12s rays %llu samples %llu hits %llu shadow rays %llu clipped rays %llu colour fetches %llu\n",
      names[v], (unsigned long long)m->GetLastNumberOfRays(), (unsigned long long)m->GetLastNumberOfSamples(),
      (unsigned long long)m->GetLastNumberOfHits(), (unsigned long long)m->GetLastNumberOfShadowRays(),
      (unsigned long long)m->GetLastNumberOfClippedRays(), (unsigned long long)m->GetLastNumberOfColorFetches());
    ok &= Check((m->GetLastNumberOfShadowRays() > 0) == (v == 0), std::string(names[v]) + ": shadow rays");
    ok &= Check((m->GetLastNumberOfClippedRays() > 0) == (v == 3), std::string(names[v]) + ": clipped rays");
    ok &= Check(m->GetLastNumberOfColorFetches() == 0, std::string(names[v]) + ": no colour volume");
    ok &= Check(m->GetLastNumberOfAttributeInterpolations() == 0 || v == 0,
      std::string(names[v]) + ": no attribute interpolation");
  }
  // Transparency: more surfaces than rays that hit (several surfaces per pixel).
  glass.Mapper->RenderToImage(glass.Renderer, glass.Volume, 96, 96, img);
  int covered = 0;
  auto* colour = vtkUnsignedCharArray::SafeDownCast(img->GetPointData()->GetArray("Color"));
  for (vtkIdType p = 0; p < 96 * 96; ++p)
  {
    covered += colour->GetValue(4 * p + 3) > 0;
  }
  ok &= Check(glass.Mapper->GetLastNumberOfHits() > vtkTypeUInt64(covered) + vtkTypeUInt64(covered) / 4,
    "transparency composites several surfaces per pixel");
  for (int v = 0; v < 4; ++v)
  {
    ok &= SameAsReference(*all[v], names[v]);
  }
  const int result = vtkRegressionTestImageThreshold(win, 0.05);
  return ok && result == vtkRegressionTester::PASSED ? EXIT_SUCCESS : EXIT_FAILURE;
}
