// The README's C++ snippet in a project of its own: the nested shells, rendered headless.
// Exits 0 if the frame shows the outer shell (label 1) and only it: it is in front of the
// others (the Label array holds the first surface's label).
#include "vtkAnalyticPhantomSource.h"
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkVolume.h"

#include <cstdio>

int main()
{
  vtkNew<vtkRenderer> renderer;
  vtkNew<vtkAnalyticPhantomSource> source;
  source->SetPresetToNestedShells();
  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "outer shell", 40, 119.99, 0.9, 0.7, 0.5);
  table->SetObject(2, "middle shell", 120, 199.99, 0.5, 0.8, 0.5);
  table->SetObject(3, "core", 200, 255, 0.9, 0.3, 0.3);
  table->SetOpacity(1, 0.4);
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputConnection(source->GetOutputPort());
  mapper->SetObjectTable(table);
  mapper->SetSurfaceLocatorToBisection();
  mapper->SetSurfaceTolerance(1e-3);
  vtkNew<vtkVolume> volume;
  volume->SetMapper(mapper);
  renderer->AddVolume(volume);
  renderer->ResetCamera();

  vtkNew<vtkImageData> image;
  if (!mapper->RenderToImage(renderer, volume, 64, 64, image))
  {
    std::printf("RenderToImage failed\n");
    return 1;
  }
  vtkDataArray* labels = image->GetPointData()->GetArray("Label");
  int outer = 0, others = 0;
  for (vtkIdType p = 0; labels && p < labels->GetNumberOfTuples(); ++p)
  {
    const double l = labels->GetTuple1(p);
    outer += l == 1;
    others += l != 0 && l != 1;
  }
  std::printf("%d pixels of the outer shell, %d of others, kernel %s\n", outer, others, mapper->GetLastKernelName());
  return outer > 400 && others == 0 ? 0 : 1;
}
