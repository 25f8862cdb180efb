// avolVTKTestUtilities.h: small helpers shared by the VTK tests and benchmarks.
#ifndef avolVTKTestUtilities_h
#define avolVTKTestUtilities_h

#include "avolAccuracy.h"

#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMatrix4x4.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"

#include <string>

namespace avol
{
namespace vtktest
{

inline glm::dmat4 ToGlm(vtkMatrix4x4* m)
{
  glm::dmat4 g;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      g[c][r] = m->GetElement(r, c);
  return g;
}

/// The pixel rays RenderToImage(ren, vol, width, height, ...) casts.
inline accuracy::Camera CameraOf(vtkRenderer* ren, int width, int height)
{
  accuracy::Camera c;
  c.NdcToWorld = glm::inverse(
    ToGlm(ren->GetActiveCamera()->GetCompositeProjectionTransformMatrix(double(width) / height, -1, 1)));
  c.Width = width;
  c.Height = height;
  return c;
}

/// RenderToImage's arrays, for avol::accuracy::Measure.
inline accuracy::Rendered RenderedOf(vtkImageData* image)
{
  accuracy::Rendered r;
  int dims[3];
  image->GetDimensions(dims);
  r.Width = dims[0];
  r.Height = dims[1];
  vtkPointData* pd = image->GetPointData();
  r.Position = vtkDoubleArray::SafeDownCast(pd->GetArray("Position"))->GetPointer(0);
  r.Normal = vtkFloatArray::SafeDownCast(pd->GetArray("Normal"))->GetPointer(0);
  r.Label = vtkIntArray::SafeDownCast(pd->GetArray("Label"))->GetPointer(0);
  return r;
}

/// Counts ErrorEvents of an object and keeps the last message (errors are expected, not shown).
class ErrorObserver : public vtkCommand
{
public:
  static ErrorObserver* New() { return new ErrorObserver; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (event == vtkCommand::ErrorEvent)
    {
      ++this->Errors;
      this->Message = data ? static_cast<const char*>(data) : "";
    }
  }
  int Errors = 0;
  std::string Message;
};

} // namespace vtktest
} // namespace avol

#endif
