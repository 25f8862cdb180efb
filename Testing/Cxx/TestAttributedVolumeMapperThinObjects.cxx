// Thin manual objects (paper §2.4, §2.5, fig. 4 and fig. 16): the one-voxel-thin 26-connected
// manual helix of vtkAnalyticPhantomSource, magnified, seen from the side. For each attribute
// interpolation the test counts the 4-connected pieces of the silhouette and the gaps: pixels
// whose exact ray passes through the helix's core (the tube of radius 0.25 voxel around its
// curve) but that the mapper did not hit. The paper's fig. 16 renders the helix "with B-spline
// interpolation and a slightly lower threshold to improve connectivity": with the 4^3 B-spline
// indicator at threshold 0.2 the helix must be one piece, and miss at most 1% of the core
// pixels: the voxel path itself is up to ~0.5 voxel off the exact curve in places (its
// digitization), where the core tube leaves the labelled voxels (AVOL_PRINT_GAPS=1 lists those
// pixels: they recur once per turn, at the same phase of the helix). The 2^3 trilinear
// indicator at 0.5 breaks at the corner links (indicator 2/8 there); reported, not asserted.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

#include "avolVTKTestUtilities.h"

#include <cstdio>
#include <cstdlib>
#include <vector>

namespace
{
struct Silhouette
{
  int Pieces = 0, Gaps = 0, CorePixels = 0, Hits = 0;
};

/// 4-connected components of the hit pixels.
int Pieces(const std::vector<int>& label, int w, int h)
{
  std::vector<char> seen(label.size(), 0);
  std::vector<int> stack;
  int pieces = 0;
  for (int start = 0; start < w * h; ++start)
  {
    if (!label[start] || seen[start])
      continue;
    ++pieces;
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty())
    {
      const int p = stack.back();
      stack.pop_back();
      const int i = p % w, j = p / w;
      const int next[4][2] = { { i - 1, j }, { i + 1, j }, { i, j - 1 }, { i, j + 1 } };
      for (const auto& n : next)
      {
        if (n[0] < 0 || n[1] < 0 || n[0] >= w || n[1] >= h)
          continue;
        const int q = n[1] * w + n[0];
        if (label[q] && !seen[q])
        {
          seen[q] = 1;
          stack.push_back(q);
        }
      }
    }
  }
  return pieces;
}

Silhouette Measure(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol, vtkAnalyticPhantomSource* src,
  int size)
{
  Silhouette s;
  vtkNew<vtkImageData> out;
  if (!m->RenderToImage(ren, vol, size, size, out))
    return s;
  auto* l = vtkIntArray::SafeDownCast(out->GetPointData()->GetArray("Label"));
  std::vector<int> label(l->GetPointer(0), l->GetPointer(0) + size * size);
  const avol::accuracy::Camera cam = avol::vtktest::CameraOf(ren, size, size);
  for (int j = 0; j < size; ++j)
    for (int i = 0; i < size; ++i)
    {
      glm::dvec3 o, d;
      double len;
      cam.Ray(i, j, o, d, len);
      double origin[3] = { o.x, o.y, o.z }, dir[3] = { d.x, d.y, d.z }, hit[8];
      const bool core = src->IntersectRay(origin, dir, len, hit) == 1;
      const int p = j * size + i;
      s.CorePixels += core;
      s.Gaps += core && !label[p];
      if (core && !label[p] && std::getenv("AVOL_PRINT_GAPS"))
        std::printf("gap at pixel %d %d: core hit at %.2f %.2f %.2f\n", i, j, hit[2], hit[3], hit[4]);
      s.Hits += label[p] != 0;
    }
  s.Pieces = Pieces(label, size, size);
  return s;
}
} // namespace

int TestAttributedVolumeMapperThinObjects(int, char*[])
{
  vtkNew<vtkAnalyticPhantomSource> src;
  src->SetManualHelixTubeRadius(0.25); // the truth: the helix's core
  src->SetPresetToManualHelix();
  vtkNew<vtkAttributedObjectTable> table;
  table->SetManualObject(1, "helix", 0.9, 0.4, 0.3);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputConnection(src->GetOutputPort());
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  src->Update();
  double b[6];
  src->GetOutput()->GetBounds(b);
  vtkCamera* cam = ren->GetActiveCamera();
  cam->ParallelProjectionOn();
  cam->SetFocalPoint(0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]));
  cam->SetPosition(0.5 * (b[0] + b[1]) + 20, 0.5 * (b[2] + b[3]) - 200, 0.5 * (b[4] + b[5]) + 35);
  cam->SetViewUp(0, 0, 1);
  cam->SetParallelScale(0.5 * (b[5] - b[4]) + 2);
  ren->ResetCameraClippingRange(b);
  const int size = 256; // about 4 pixels per voxel

  struct Setting
  {
    const char* Name;
    int Attributes;
    double Threshold;
    bool MustConnect;
  };
  const Setting settings[] = {
    { "2^3 trilinear indicator, threshold 0.5", vtkAttributedVolumeMapper::ATTRIBUTE_TRILINEAR, 0.5, false },
    { "4^3 B-spline indicator, threshold 0.5", vtkAttributedVolumeMapper::ATTRIBUTE_CUBIC_BSPLINE, 0.5, false },
    { "2^3 trilinear indicator, threshold 0.2", vtkAttributedVolumeMapper::ATTRIBUTE_TRILINEAR, 0.2, false },
    { "4^3 B-spline indicator, threshold 0.2", vtkAttributedVolumeMapper::ATTRIBUTE_CUBIC_BSPLINE, 0.2, true },
  };
  bool ok = true;
  for (const Setting& s : settings)
  {
    mapper->SetAttributeInterpolation(s.Attributes);
    mapper->SetAttributeThreshold(s.Threshold);
    const Silhouette r = Measure(mapper, ren, vol, src, size);
    std::printf("%-42s %3d pieces, %4d of %d core pixels missed, %5d hits\n", s.Name, r.Pieces, r.Gaps,
      r.CorePixels, r.Hits);
    if (s.MustConnect && !(r.Pieces == 1 && 100 * r.Gaps <= r.CorePixels && r.CorePixels > 1000))
    {
      std::printf("FAILED: %s: the helix must be one piece, at most 1%% of its core missed\n", s.Name);
      ok = false;
    }
  }
  return ok ? EXIT_SUCCESS : EXIT_FAILURE;
}
