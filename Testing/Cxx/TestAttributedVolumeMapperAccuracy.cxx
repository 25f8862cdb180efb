// Accuracy of vtkAttributedVolumeMapper against the exact ground truth of the phantom source
// (metrics of Testing/ACCURACY.md), on the headless path: the partial-volume sphere R = 16 voxels with
// an off-grid centre, plain and with anisotropic spacing, a direction matrix and a vtkVolume
// user matrix; the classical modes must be at least 5x worse in position. A manually segmented
// sphere with the 2^3 trilinear and the 4^3 B-spline label indicator.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAnalyticPhantomSourceInternals.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkRenderer.h"
#include "vtkTransform.h"
#include "vtkVolume.h"

#include "avolVTKTestUtilities.h"

#include <cstdio>

namespace
{
struct Scene
{
  vtkNew<vtkAnalyticPhantomSource> Source;
  vtkNew<vtkAttributedObjectTable> Table;
  vtkNew<vtkAttributedVolumeMapper> Mapper;
  vtkNew<vtkVolume> Volume;
  vtkNew<vtkRenderer> Renderer;

  Scene()
  {
    this->Table->SetObject(1, "sphere", 100, 255, 0.9, 0.8, 0.7);
    this->Mapper->SetInputConnection(this->Source->GetOutputPort());
    this->Mapper->SetObjectTable(this->Table);
    this->Volume->SetMapper(this->Mapper);
    this->Renderer->AddVolume(this->Volume);
  }

  /// Parallel camera on the world centre of shape 0, from an oblique direction.
  void Look(double halfHeight)
  {
    this->Source->Update();
    const avol::phantom::Scene* s = vtkAnalyticPhantomSourceAccess::GetScene(this->Source);
    glm::dvec3 c = s->Shapes()[0].center;
    double w[4] = { c.x, c.y, c.z, 1.0 };
    this->Volume->GetMatrix()->MultiplyPoint(w, w);
    vtkCamera* cam = this->Renderer->GetActiveCamera();
    cam->ParallelProjectionOn();
    cam->SetFocalPoint(w[0], w[1], w[2]);
    cam->SetPosition(w[0] - 150, w[1] - 60, w[2] + 80);
    cam->SetViewUp(0, 0, 1);
    cam->SetParallelScale(halfHeight);
    this->Renderer->ResetCameraClippingRange();
  }

  avol::accuracy::Report Measure(int pixels, double voxel)
  {
    vtkNew<vtkImageData> image;
    if (!this->Mapper->RenderToImage(this->Renderer, this->Volume, pixels, pixels, image))
    {
      return avol::accuracy::Report();
    }
    // Ground truth is in the phantom's (physical) frame: bring the camera rays there.
    const avol::phantom::Scene* s = vtkAnalyticPhantomSourceAccess::GetScene(this->Source);
    avol::accuracy::Camera cam = avol::vtktest::CameraOf(this->Renderer, pixels, pixels);
    const glm::dmat4 toPhysical = glm::inverse(avol::vtktest::ToGlm(this->Volume->GetMatrix()));
    cam.NdcToWorld = toPhysical * cam.NdcToWorld;
    avol::accuracy::Rendered r = avol::vtktest::RenderedOf(image);
    std::vector<double> physical(r.Position, r.Position + 3 * std::size_t(pixels) * pixels);
    std::vector<float> normals(r.Normal, r.Normal + 3 * std::size_t(pixels) * pixels);
    const glm::dmat3 n = glm::transpose(glm::inverse(glm::dmat3(toPhysical)));
    for (std::size_t p = 0; p < physical.size() / 3; ++p)
    {
      const glm::dvec4 x = toPhysical * glm::dvec4(physical[3 * p], physical[3 * p + 1], physical[3 * p + 2], 1);
      const glm::dvec3 m = n * glm::dvec3(normals[3 * p], normals[3 * p + 1], normals[3 * p + 2]);
      for (int k = 0; k < 3; ++k)
      {
        physical[3 * p + k] = x[k];
        normals[3 * p + k] = float(m[k]);
      }
    }
    r.Position = physical.data();
    r.Normal = normals.data();
    return avol::accuracy::Measure(*s, cam, r, voxel);
  }
};

void Print(const char* what, const avol::accuracy::Report& r)
{
  std::printf("%-40s position RMS %.4f p95 %.4f max %.4f voxel | normal mean %.2f p95 %.2f deg | "
              "coverage error %.2f%% (%d true hits)\n",
    what, r.PositionRms, r.PositionP95, r.PositionMax, r.NormalMean, r.NormalP95, r.CoverageError(),
    r.TrueHits);
}

bool Check(bool ok, const char* what)
{
  if (!ok)
  {
    std::printf("FAILED: %s\n", what);
  }
  return ok;
}
} // namespace

int TestAttributedVolumeMapperAccuracy(int, char*[])
{
  bool ok = true;
  {
    Scene scene;
    scene.Source->SetPresetToSphere(16);
    scene.Mapper->SetSurfaceLocatorToBisection();
    scene.Mapper->SetSurfaceTolerance(1e-3);
    scene.Look(19.2);
    const avol::accuracy::Report rc = scene.Measure(160, 1.0);
    Print("reclassification, bisection 1e-3", rc);
    ok &= Check(rc.TrueHits > 10000, "the sphere fills the view");
    ok &= Check(rc.PositionRms <= 0.05, "position RMS <= 0.05 voxel");
    ok &= Check(rc.NormalMean <= 3.0, "mean normal error <= 3 degrees");
    ok &= Check(rc.CoverageError() < 1.0, "coverage error < 1%");

    scene.Mapper->SetRenderModeToVoxelDDA();
    const avol::accuracy::Report dda = scene.Measure(160, 1.0);
    Print("classical voxel DDA", dda);
    scene.Mapper->SetRenderModeToPointNearest();
    const avol::accuracy::Report nearest = scene.Measure(160, 1.0);
    Print("classical point sampling, nearest label", nearest);
    ok &= Check(dda.PositionRms >= 5 * rc.PositionRms, "voxel DDA at least 5x worse");
    ok &= Check(nearest.PositionRms >= 5 * rc.PositionRms, "point sampling at least 5x worse");
  }
  {
    // The same sphere on an anisotropic, rotated grid, moved by a vtkVolume user matrix: the
    // world <-> index transform must take all of it into account.
    Scene scene;
    scene.Source->SetDimensions(48, 64, 40);
    scene.Source->SetSpacing(1.0, 0.8, 1.3);
    scene.Source->SetOrigin(-20, 5, 12);
    const double c = std::cos(0.5), s = std::sin(0.5);
    const double direction[9] = { c, -s, 0, s, c, 0, 0, 0, 1 };
    scene.Source->SetDirectionMatrix(direction);
    scene.Source->SetPresetToSphere(16);
    vtkNew<vtkTransform> user;
    user->Translate(30, -10, 7);
    user->RotateX(25);
    scene.Volume->SetUserTransform(user);
    scene.Look(0.8 * 19.2);
    const avol::accuracy::Report r = scene.Measure(160, 0.8);
    Print("anisotropic, direction matrix, user matrix", r);
    ok &= Check(r.TrueHits > 10000, "the sphere fills the view");
    ok &= Check(r.PositionRms <= 0.08, "position RMS <= 0.08 voxel");
    ok &= Check(r.NormalMean <= 4.0, "mean normal error <= 4 degrees");
    ok &= Check(r.CoverageError() < 1.0, "coverage error < 1%");
  }
  {
    // A manually segmented sphere (labels from the voxel centres, no gray boundary): attribute
    // interpolation of the label indicator, 2^3 trilinear (the paper's) vs 4^3 cubic B-spline.
    Scene scene;
    scene.Source->SetManual(true);
    scene.Source->SetPresetToSphere(8);
    scene.Table->RemoveAllObjects();
    scene.Table->SetManualObject(1, "manual sphere", 0.9, 0.8, 0.7);
    scene.Look(9.6);
    const avol::accuracy::Report tri = scene.Measure(160, 1.0);
    Print("manual sphere R=8, 2^3 trilinear indicator", tri);
    scene.Mapper->SetAttributeInterpolationToCubicBSpline();
    const avol::accuracy::Report bs = scene.Measure(160, 1.0);
    Print("manual sphere R=8, 4^3 B-spline indicator", bs);
    scene.Mapper->SetRenderModeToVoxelDDA();
    const avol::accuracy::Report dda = scene.Measure(160, 1.0);
    Print("manual sphere R=8, classical voxel DDA", dda);
    ok &= Check(tri.TrueHits > 10000, "the manual sphere fills the view");
    ok &= Check(tri.PositionRms <= 0.2 && tri.NormalMean <= 13, "trilinear indicator: RMS <= 0.2, normal <= 13 deg");
    ok &= Check(bs.PositionRms <= 0.15 && bs.NormalMean <= 13, "B-spline indicator: RMS <= 0.15, normal <= 13 deg");
    ok &= Check(bs.PositionRms < tri.PositionRms, "the B-spline indicator is the more accurate on a sphere");
    ok &= Check(dda.PositionRms > 1.5 * tri.PositionRms, "both beat the voxel DDA");
  }
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
