// An endoscopic view (paper fig. 12): the camera inside the tube of a torus (R = 22, r = 6
// voxels) looks along it; the wall is the space around the tube, classified by threshold. Every
// ray must hit the wall (the tube is closed), at a position on the exact torus, and the image is
// compared with its baseline.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkDoubleArray.h"
#include "vtkImageData.h"
#include "vtkFloatArray.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

#include <cmath>
#include <cstdio>

int TestAttributedVolumeMapperEndoscopic(int argc, char* argv[])
{
  vtkNew<vtkAnalyticPhantomSource> src;
  src->SetPresetToTorus();
  src->Update();
  double c[3];
  src->GetOutput()->GetCenter(c);
  vtkNew<vtkAttributedObjectTable> table;
  // The background (label 0) below half the torus' level is the wall seen from inside.
  table->SetObject(0, "wall", 0, 100, 0.85, 0.45, 0.4);
  table->SetMaterial(0, 0.15, 0.8, 0.4, 20);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputConnection(src->GetOutputPort());
  mapper->SetObjectTable(table);
  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  // On the tube's centre circle (radius 22 around the grid's z axis), looking along it.
  vtkCamera* cam = ren->GetActiveCamera();
  const double a = 0.3;
  cam->SetPosition(c[0] + 22 * std::cos(a), c[1] + 22 * std::sin(a), c[2] + 1.0);
  const double b = a + 0.5;
  cam->SetFocalPoint(c[0] + 22 * std::cos(b), c[1] + 22 * std::sin(b), c[2]);
  cam->SetViewUp(0, 0, 1);
  cam->SetViewAngle(75);
  cam->SetClippingRange(0.1, 200);

  vtkNew<vtkRenderWindow> win;
  win->SetSize(240, 240);
  win->SetMultiSamples(0);
  win->AddRenderer(ren);
  win->Render();

  vtkNew<vtkImageData> image;
  bool ok = mapper->RenderToImage(ren, vol, 240, 240, image) == 1;
  // The wall is label 0, so "Label" cannot tell hits from misses: the depth does (1 = none).
  vtkFloatArray* depth = vtkFloatArray::SafeDownCast(image->GetPointData()->GetArray("Depth"));
  vtkDoubleArray* pos = vtkDoubleArray::SafeDownCast(image->GetPointData()->GetArray("Position"));
  int misses = 0, far = 0;
  double worst = 0;
  for (vtkIdType p = 0; p < 240 * 240; ++p)
  {
    if (!(depth->GetValue(p) < 1.f))
    {
      ++misses;
      continue;
    }
    double x[3];
    pos->GetTuple(p, x);
    const double d = std::fabs(src->SignedDistance(x, 1));
    worst = std::max(worst, d);
    far += !(d <= 0.25);
  }
  std::printf("endoscopic: %d misses, %d pixels farther than 0.25 voxel from the torus, worst %.3f\n",
    misses, far, worst);
  ok &= misses == 0 && far < 240 * 240 / 100;
  const int result = vtkRegressionTestImageThreshold(win, 0.05);
  return ok && result == vtkRegressionTester::PASSED ? EXIT_SUCCESS : EXIT_FAILURE;
}
