// Ellipsoid classes in RGB space (paper §3.1): an object classified by where the interpolated
// colour volume lies inside an ellipsoid (centre, semi-axes, orientation), not by a gray range.
// The phantom is a colour volume only (one label everywhere, gray values all 0): a ball whose
// colour blends from the background's blue to a red over four voxels,
// w = clamp((R - r) / 4 + 1/2, 0, 1). The colour is affine in w, so the class boundary is the
// level set w = w* of the trilinearly interpolated w, w* where the blend line leaves the
// ellipsoid (solved here in closed form): the exact surface is the sphere of radius
// R + 4 (1/2 - w*), up to the interpolation error of r (h^2 / 8R) and 8-bit colours. Checks: every hit lies on it within
// 0.05 voxel with a normal within a few degrees, for the linear (closed form only), bisection
// and Illinois locators; the classical DDA classifies by the voxel colour; without a colour
// volume the mapper refuses with a clear error.
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"

#include "avolVTKTestUtilities.h"

#include <cmath>
#include <cstdio>
#include <string>

namespace
{
constexpr int N = 48;
constexpr double R = 12.0;
constexpr double Ramp = 4.0; // voxels over which the colour blends
const double C[3] = { 23.4, 24.1, 23.7 };
const double Blue[3] = { 40, 60, 200 }, Red[3] = { 220, 80, 60 };

struct Stats
{
  int Hits = 0;
  double MaxDistance = 0, MeanAngle = 0;
};

Stats Measure(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol, double radius)
{
  Stats s;
  vtkNew<vtkImageData> out;
  if (!m->RenderToImage(ren, vol, 128, 128, out))
    return s;
  auto* label = vtkIntArray::SafeDownCast(out->GetPointData()->GetArray("Label"));
  auto* pos = vtkDoubleArray::SafeDownCast(out->GetPointData()->GetArray("Position"));
  auto* nrm = vtkFloatArray::SafeDownCast(out->GetPointData()->GetArray("Normal"));
  double angles = 0;
  for (vtkIdType p = 0; p < label->GetNumberOfTuples(); ++p)
  {
    if (!label->GetValue(p))
      continue;
    const double* x = pos->GetPointer(3 * p);
    const float* n = nrm->GetPointer(3 * p);
    const double d[3] = { x[0] - C[0], x[1] - C[1], x[2] - C[2] };
    const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
    s.MaxDistance = std::max(s.MaxDistance, std::fabs(r - radius));
    const double c = (d[0] * n[0] + d[1] * n[1] + d[2] * n[2]) / r;
    angles += std::acos(std::min(1.0, std::fabs(c))) * 180 / M_PI;
    ++s.Hits;
  }
  s.MeanAngle = s.Hits ? angles / s.Hits : 0;
  return s;
}
} // namespace

int TestAttributedVolumeMapperColorClasses(int, char*[])
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(N, N, N);
  vtkNew<vtkUnsignedCharArray> gray, labels, rgb;
  gray->SetName("Gray");
  gray->SetNumberOfTuples(N * N * N);
  gray->Fill(0);
  labels->SetName("Labels");
  labels->SetNumberOfTuples(N * N * N);
  labels->Fill(1);
  rgb->SetName("RGB");
  rgb->SetNumberOfComponents(3);
  rgb->SetNumberOfTuples(N * N * N);
  vtkIdType p = 0;
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i, ++p)
      {
        const double r = std::sqrt((i - C[0]) * (i - C[0]) + (j - C[1]) * (j - C[1]) + (k - C[2]) * (k - C[2]));
        const double w = std::min(1.0, std::max(0.0, (R - r) / Ramp + 0.5));
        for (int c = 0; c < 3; ++c)
          rgb->SetComponent(p, c, (1 - w) * Blue[c] + w * Red[c]); // whole numbers: exact in uchar only at w = 0, 1
      }
  image->GetPointData()->SetScalars(gray);
  image->GetPointData()->AddArray(labels);
  image->GetPointData()->AddArray(rgb);

  // The ellipsoid: around the red, semi-axes 90, 50, 40 along a rotated frame.
  const double centre[3] = { 220, 80, 60 }, radii[3] = { 90, 50, 40 };
  const double a = 0.4, ca = std::cos(a), sa = std::sin(a);
  const double axes[9] = { ca, sa, 0, -sa, ca, 0, 0, 0, 1 };
  // w* where the blend (1 - w) Blue + w Red leaves it: |M (Blue - Red)| (1 - w) = 1.
  double q = 0;
  for (int r = 0; r < 3; ++r)
  {
    double u = 0;
    for (int c = 0; c < 3; ++c)
      u += axes[3 * r + c] * (Blue[c] - Red[c]) / radii[r];
    q += u * u;
  }
  const double wStar = 1 - 1 / std::sqrt(q);
  const double radius = R + Ramp * (0.5 - wStar);
  std::printf("class boundary at w* = %.4f: the exact surface is the sphere of radius %.4f\n", wStar, radius);

  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "red tissue", 0, 255, 0.9, 0.4, 0.3);
  table->SetColorEllipsoid(1, centre, radii, axes);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputDataObject(image);
  mapper->SetObjectTable(table);
  vtkNew<avol::vtktest::ErrorObserver> errors;
  mapper->AddObserver(vtkCommand::ErrorEvent, errors);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(C);
  cam->SetPosition(C[0] - 80, C[1] - 50, C[2] + 60);
  cam->SetViewUp(0, 0, 1);
  cam->SetParallelScale(R + 2);
  ren->ResetCameraClippingRange(0, N - 1, 0, N - 1, 0, N - 1);

  bool ok = true;
  auto check = [&ok](bool c, const std::string& what) {
    if (!c)
    {
      ok = false;
      std::printf("FAILED: %s\n", what.c_str());
    }
  };
  // No colour volume: refused.
  vtkNew<vtkImageData> none;
  check(!mapper->RenderToImage(ren, vol, 32, 32, none) && errors->Message.find("colour volume") != std::string::npos,
    "an RGB class without a colour volume is refused (" + errors->Message + ")");
  mapper->SetColorArrayName("RGB");
  const struct
  {
    const char* Name;
    int Locator;
    double Bound;
  } locators[] = { { "linear (closed form)", vtkAttributedVolumeMapper::LOCATE_LINEAR, 0.05 },
    { "bisection 1e-3", vtkAttributedVolumeMapper::LOCATE_BISECTION, 0.05 },
    { "Illinois 1e-3", vtkAttributedVolumeMapper::LOCATE_ILLINOIS, 0.05 } };
  for (const auto& l : locators)
  {
    mapper->SetSurfaceLocator(l.Locator);
    const Stats s = Measure(mapper, ren, vol, radius);
    std::printf("%-22s %5d hits, max |r - R*| %.4f voxel, mean normal error %.2f deg\n", l.Name, s.Hits,
      s.MaxDistance, s.MeanAngle);
    check(s.Hits > 6000, std::string(l.Name) + ": the ball fills the view");
    check(s.MaxDistance <= l.Bound, std::string(l.Name) + ": hits on the class boundary");
    check(s.MeanAngle <= 3.0, std::string(l.Name) + ": normals from the colour field");
  }
  // Classical voxel DDA: the voxel colour, a staircase within a voxel of the boundary.
  mapper->SetRenderModeToVoxelDDA();
  const Stats dda = Measure(mapper, ren, vol, radius);
  std::printf("%-22s %5d hits, max |r - R*| %.4f voxel\n", "classical voxel DDA", dda.Hits, dda.MaxDistance);
  check(dda.Hits > 6000 && dda.MaxDistance <= 1.5, "voxel DDA: the voxel colour classifies");
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
