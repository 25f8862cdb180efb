// Regression images of vtkAttributedVolumeMapper in a real render window (paper fig. 1, 8, 9):
// a magnified partial-volume sphere, three viewports side by side — classical voxel DDA, point
// sampling of the nearest label, and reclassification with bisection.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkRegressionTestImage.h"
#include "vtkRenderWindow.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

int TestAttributedVolumeMapperViews(int argc, char* argv[])
{
  vtkNew<vtkAnalyticPhantomSource> src;
  src->SetDimensions(40, 40, 40);
  src->SetPresetToSphere(12);
  src->Update();
  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "sphere", 100, 255, 0.95, 0.8, 0.55);
  double c[3];
  src->GetOutput()->GetCenter(c);

  vtkNew<vtkRenderWindow> win;
  win->SetSize(600, 200);
  win->SetMultiSamples(0);
  const int modes[3] = { vtkAttributedVolumeMapper::VOXEL_DDA,
    vtkAttributedVolumeMapper::POINT_NEAREST, vtkAttributedVolumeMapper::RECLASSIFY };
  for (int v = 0; v < 3; ++v)
  {
    vtkNew<vtkAttributedVolumeMapper> mapper;
    mapper->SetInputConnection(src->GetOutputPort());
    mapper->SetObjectTable(table);
    mapper->SetRenderMode(modes[v]);
    vtkNew<vtkVolume> vol;
    vol->SetMapper(mapper);
    vtkNew<vtkRenderer> ren;
    ren->SetViewport(v / 3.0, 0, (v + 1) / 3.0, 1);
    ren->SetBackground(0.1, 0.12, 0.16);
    ren->AddVolume(vol);
    // About 8 pixels per voxel on the upper left of the sphere.
    vtkCamera* cam = ren->GetActiveCamera();
    cam->ParallelProjectionOn();
    const double f[3] = { c[0] - 6, c[1] - 4, c[2] + 6 };
    cam->SetFocalPoint(f);
    cam->SetPosition(f[0] - 100, f[1] - 30, f[2] + 20);
    cam->SetViewUp(0, 0, 1);
    cam->SetParallelScale(12.5);
    ren->ResetCameraClippingRange();
    win->AddRenderer(ren);
  }
  win->Render();
  const int result = vtkRegressionTestImageThreshold(win, 0.05);
  return result == vtkRegressionTester::PASSED ? EXIT_SUCCESS : EXIT_FAILURE;
}
