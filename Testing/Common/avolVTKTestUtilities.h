// avolVTKTestUtilities.h: small helpers shared by the VTK tests and benchmarks.
#ifndef avolVTKTestUtilities_h
#define avolVTKTestUtilities_h

#include "avolAccuracy.h"

#include "vtkAttributedVolumeMapper.h"
#include "vtkCallbackCommand.h"
#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkMatrix4x4.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"

#include <string>
#include <vector>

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

/// What a mapper's frames announce while it lives: StartEvents, EndEvents, every
/// ProgressEvent's value and the mapper's data builds at it. While Abort is set it sets the
/// mapper's AbortExecute at a report in [AbortFrom, AbortBelow).
struct FrameEvents
{
  std::vector<double> Progress;
  std::vector<int> BuildsAt;
  int Starts = 0, Ends = 0;
  bool Abort = false;
  double AbortFrom = 0, AbortBelow = 2;

  explicit FrameEvents(vtkAttributedVolumeMapper* mapper)
    : Mapper(mapper)
  {
    this->Observer->SetClientData(this);
    this->Observer->SetCallback([](vtkObject*, unsigned long event, void* client, void* data) {
      FrameEvents& l = *static_cast<FrameEvents*>(client);
      if (event == vtkCommand::StartEvent)
        ++l.Starts;
      else if (event == vtkCommand::EndEvent)
        ++l.Ends;
      else
      {
        const double f = *static_cast<double*>(data);
        l.Progress.push_back(f);
        l.BuildsAt.push_back(l.Mapper->GetNumberOfDataBuilds());
        if (l.Abort && f >= l.AbortFrom && f < l.AbortBelow)
          l.Mapper->SetAbortExecute(1);
      }
    });
    int k = 0;
    for (unsigned long e : { vtkCommand::StartEvent, vtkCommand::ProgressEvent, vtkCommand::EndEvent })
      this->Tags[k++] = mapper->AddObserver(e, this->Observer);
  }
  ~FrameEvents()
  {
    for (unsigned long tag : this->Tags)
      this->Mapper->RemoveObserver(tag);
  }
  FrameEvents(const FrameEvents&) = delete;
  FrameEvents& operator=(const FrameEvents&) = delete;
  /// Forgets the frames so far, and stops aborting.
  void Clear()
  {
    this->Progress.clear();
    this->BuildsAt.clear();
    this->Starts = this->Ends = 0;
    this->Abort = false;
    this->AbortFrom = 0;
    this->AbortBelow = 2;
  }
  /// Whether the reports rise strictly from above 0 to 1, at least `least` of them.
  bool Rising(std::size_t least) const
  {
    bool rising = this->Progress.size() >= least && !this->Progress.empty() && this->Progress.back() == 1.0;
    for (std::size_t i = 1; i < this->Progress.size(); ++i)
      rising = rising && this->Progress[i] > this->Progress[i - 1] && this->Progress[i - 1] > 0;
    return rising;
  }

private:
  vtkAttributedVolumeMapper* Mapper;
  vtkNew<vtkCallbackCommand> Observer;
  unsigned long Tags[3] = { 0, 0, 0 };
};

} // namespace vtktest
} // namespace avol

#endif
