// Two neighbouring manual objects (paper §2.5, fig. 5) on a phantom: a ball split by a plane
// into two labels, both manually segmented (the gray values carry no boundary; thresholding off
// for the whole scene, fig. 17). The two objects' surfaces are complementary: seen along the
// splitting plane (where a crack would show), every pixel whose exact ray meets the ball's core
// (radius R - 1) is drawn, by exactly one of the two objects; and rendering each object alone,
// the pixels they cover never both start at the same point (no overlap) — checked for the 2^3
// trilinear and the 4^3 B-spline indicators.
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkDoubleArray.h"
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
#include <vector>

namespace
{
constexpr int N = 40;
constexpr double R = 13.0;
const double C[3] = { 19.6, 19.3, 19.45 };
constexpr double SplitX = 19.5; // label 1 for x < SplitX, 2 beyond: a plane between voxel columns

struct Frame
{
  std::vector<int> Label;
  std::vector<double> Position;
};

Frame Render(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol, int size)
{
  Frame f;
  vtkNew<vtkImageData> out;
  if (!m->RenderToImage(ren, vol, size, size, out))
    return f;
  auto* l = vtkIntArray::SafeDownCast(out->GetPointData()->GetArray("Label"));
  auto* p = vtkDoubleArray::SafeDownCast(out->GetPointData()->GetArray("Position"));
  f.Label.assign(l->GetPointer(0), l->GetPointer(0) + size * size);
  f.Position.assign(p->GetPointer(0), p->GetPointer(0) + 3 * size * size);
  return f;
}
} // namespace

int TestAttributedVolumeMapperManualObjects(int, char*[])
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(N, N, N);
  vtkNew<vtkUnsignedCharArray> gray, labels;
  gray->SetName("Gray");
  gray->SetNumberOfTuples(N * N * N);
  gray->Fill(100);
  labels->SetName("Labels");
  labels->SetNumberOfTuples(N * N * N);
  vtkIdType n = 0;
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i, ++n)
      {
        const double r = std::sqrt((i - C[0]) * (i - C[0]) + (j - C[1]) * (j - C[1]) + (k - C[2]) * (k - C[2]));
        labels->SetValue(n, r > R ? 0 : (i < SplitX ? 1 : 2));
      }
  image->GetPointData()->SetScalars(gray);
  image->GetPointData()->AddArray(labels);

  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "left half", 0, 255, 0.9, 0.5, 0.4);
  table->SetObject(2, "right half", 0, 255, 0.4, 0.6, 0.9);
  table->SetAllManual(true);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputDataObject(image);
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(SplitX, C[1], C[2]);
  cam->SetPosition(SplitX + 1.5, C[1] - 100, C[2] + 4); // almost along the splitting plane
  cam->SetViewUp(0, 0, 1);
  cam->SetParallelScale(R + 1);
  ren->ResetCameraClippingRange(0, N - 1, 0, N - 1, 0, N - 1);
  const int size = 160;

  bool ok = true;
  const int kernels[] = { vtkAttributedVolumeMapper::ATTRIBUTE_TRILINEAR, vtkAttributedVolumeMapper::ATTRIBUTE_CUBIC_BSPLINE };
  for (int kernel : kernels)
  {
    mapper->SetAttributeInterpolation(kernel);
    table->SetAllVisible(true);
    const Frame both = Render(mapper, ren, vol, size);
    table->SetVisibility(2, false);
    const Frame one = Render(mapper, ren, vol, size);
    table->SetVisibility(2, true);
    table->SetVisibility(1, false);
    const Frame two = Render(mapper, ren, vol, size);
    const avol::accuracy::Camera c = avol::vtktest::CameraOf(ren, size, size);
    int core = 0, cracks = 0, overlaps = 0, split = 0;
    for (int j = 0; j < size; ++j)
      for (int i = 0; i < size; ++i)
      {
        const std::size_t p = std::size_t(j) * size + i;
        glm::dvec3 o, d;
        double len;
        c.Ray(i, j, o, d, len);
        // Does the exact ray meet the core ball (radius R - 1)?
        const glm::dvec3 m = o - glm::dvec3(C[0], C[1], C[2]);
        const double b = glm::dot(m, d), q = glm::dot(m, m) - (R - 1) * (R - 1);
        if (b * b - q >= 0)
        {
          ++core;
          cracks += both.Label[p] == 0;
        }
        // Each alone: where both are drawn, their first points differ (no shared volume).
        if (one.Label[p] && two.Label[p])
        {
          ++split;
          const double* x1 = &one.Position[3 * p];
          const double* x2 = &two.Position[3 * p];
          const double dx = x1[0] - x2[0], dy = x1[1] - x2[1], dz = x1[2] - x2[2];
          overlaps += std::sqrt(dx * dx + dy * dy + dz * dz) < 1e-9;
        }
      }
    std::printf("%s: %d core pixels, %d cracks; %d pixels drawn by each object alone, %d at one point\n",
      kernel == vtkAttributedVolumeMapper::ATTRIBUTE_TRILINEAR ? "2^3 trilinear" : "4^3 B-spline", core, cracks,
      split, overlaps);
    if (core < 5000 || cracks != 0 || overlaps != 0)
    {
      std::printf("FAILED: the two manual halves must cover the ball without crack or overlap\n");
      ok = false;
    }
  }
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
