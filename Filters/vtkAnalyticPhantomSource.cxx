// vtkAnalyticPhantomSource.cxx: the VTK face of avol::phantom (Mapper/Core/avolPhantom.h).
// This file turns the VTK state into a plain Scene + Grid + VoxelizeOptions and back; all the
// geometry lives in the core.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAnalyticPhantomSourceInternals.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <new>
#include <string>
#include <vector>

namespace
{
using avol::dmat3;
using avol::dvec3;
namespace phantom = avol::phantom;

dvec3 Vec(const double v[3])
{
  return dvec3(v[0], v[1], v[2]);
}

bool GrayTypeOf(int vtkType, phantom::ScalarType& type)
{
  switch (vtkType)
  {
    case VTK_UNSIGNED_CHAR:
      type = phantom::ScalarType::UInt8;
      return true;
    case VTK_UNSIGNED_SHORT:
      type = phantom::ScalarType::UInt16;
      return true;
    case VTK_SHORT:
      type = phantom::ScalarType::Int16;
      return true;
    case VTK_FLOAT:
      type = phantom::ScalarType::Float32;
      return true;
    case VTK_DOUBLE:
      type = phantom::ScalarType::Float64;
      return true;
    default:
      return false;
  }
}

// The grid's direction with orthonormal columns (Gram-Schmidt), so that presets stay rigid
// shapes in a sheared grid; identity if degenerate.
dmat3 OrthonormalFrame(const dmat3& direction)
{
  const dvec3 x = direction[0];
  dvec3 y = direction[1];
  if (!(glm::length(x) > 0.0))
  {
    return dmat3(1.0);
  }
  const dvec3 ex = glm::normalize(x);
  y -= glm::dot(y, ex) * ex;
  if (!(glm::length(y) > 0.0))
  {
    return dmat3(1.0);
  }
  const dvec3 ey = glm::normalize(y);
  dvec3 ez = glm::cross(ex, ey);
  if (glm::dot(ez, direction[2]) < 0.0)
  {
    ez = -ez; // keep the handedness of the grid
  }
  return dmat3(ex, ey, ez);
}
} // namespace

// Shapes as the user gave them; a manual helix's tube radius is resolved (in voxels of the
// current spacing) each time the scene is built.
struct vtkAnalyticPhantomSource::vtkInternals
{
  struct Record
  {
    phantom::Shape shape;
    bool tubeRadiusFromVoxels = false;
  };
  std::vector<Record> Shapes;
  phantom::Scene Scene;
  vtkMTimeType SceneTime = 0;
  std::string SceneProblem; // empty if the scene (and grid) are valid

  int Add(vtkObject* owner, const phantom::Shape& shape, bool tubeRadiusFromVoxels = false)
  {
    this->Shapes.push_back({ shape, tubeRadiusFromVoxels });
    owner->Modified();
    return static_cast<int>(this->Shapes.size()) - 1;
  }
};

vtkStandardNewMacro(vtkAnalyticPhantomSource);

vtkAnalyticPhantomSource::vtkAnalyticPhantomSource()
  : GrayScalarType(VTK_FLOAT)
  , LabelScalarType(VTK_UNSIGNED_CHAR)
  , GrayArrayName("Intensity")
  , LabelArrayName("Labels")
  , Supersampling(4)
  , NoiseStdDev(0.0)
  , Seed(0)
  , Manual(false)
  , ManualGrayValue(100.0)
  , ManualHelixTubeRadius(0.5)
  , BackgroundLevel(0.0)
  , NumberOfThreads(0)
  , Internals(new vtkInternals)
{
  this->SetNumberOfInputPorts(0);
  for (int i = 0; i < 3; ++i)
  {
    this->Dimensions[i] = 64;
    this->Spacing[i] = 1.0;
    this->Origin[i] = 0.0;
    this->PSFSigma[i] = 0.0;
  }
  for (int i = 0; i < 9; ++i)
  {
    this->DirectionMatrix[i] = (i % 4 == 0) ? 1.0 : 0.0;
  }
}

vtkAnalyticPhantomSource::~vtkAnalyticPhantomSource() = default;

// ---- Conversions to the core -----------------------------------------------------------------

avol::phantom::Grid vtkAnalyticPhantomSourceAccess::GetGrid(vtkAnalyticPhantomSource* self)
{
  phantom::Grid grid;
  grid.dims = { { self->Dimensions[0], self->Dimensions[1], self->Dimensions[2] } };
  grid.spacing = Vec(self->Spacing);
  grid.origin = Vec(self->Origin);
  // VTK's matrix is row-major; glm's dmat3 is indexed [column][row].
  for (int r = 0; r < 3; ++r)
  {
    for (int c = 0; c < 3; ++c)
    {
      grid.direction[c][r] = self->DirectionMatrix[3 * r + c];
    }
  }
  return grid;
}

avol::phantom::VoxelizeOptions vtkAnalyticPhantomSourceAccess::GetVoxelizeOptions(
  vtkAnalyticPhantomSource* self)
{
  phantom::VoxelizeOptions options;
  options.supersampling = self->Supersampling;
  options.psfSigma = Vec(self->PSFSigma);
  options.noiseStdDev = self->NoiseStdDev;
  options.seed = self->Seed;
  options.manual = self->Manual;
  options.manualGrayValue = self->ManualGrayValue;
  options.threads = self->NumberOfThreads;
  return options;
}

const avol::phantom::Scene* vtkAnalyticPhantomSourceAccess::GetScene(vtkAnalyticPhantomSource* self,
  std::string* problem)
{
  vtkAnalyticPhantomSource::vtkInternals& internals = *self->Internals;
  if (internals.SceneTime != self->GetMTime())
  {
    const phantom::Grid grid = GetGrid(self);
    const double voxel = std::min({ grid.spacing.x, grid.spacing.y, grid.spacing.z });
    internals.Scene.Clear();
    internals.Scene.SetBackgroundLevel(self->BackgroundLevel);
    for (const auto& record : internals.Shapes)
    {
      phantom::Shape shape = record.shape;
      if (record.tubeRadiusFromVoxels)
      {
        shape.minorRadius = self->ManualHelixTubeRadius * voxel;
      }
      internals.Scene.Add(shape);
    }
    internals.SceneTime = self->GetMTime();
    internals.SceneProblem = grid.Validate();
    if (internals.SceneProblem.empty())
    {
      internals.SceneProblem = internals.Scene.Validate();
    }
    if (internals.SceneProblem.empty() && !(self->ManualHelixTubeRadius > 0.0))
    {
      internals.SceneProblem = "ManualHelixTubeRadius must be > 0";
    }
  }
  if (problem)
  {
    *problem = internals.SceneProblem;
  }
  return internals.SceneProblem.empty() ? &internals.Scene : nullptr;
}

const avol::phantom::Scene* vtkAnalyticPhantomSourceAccess::GetScene(vtkAnalyticPhantomSource* self)
{
  std::string problem;
  const phantom::Scene* scene = GetScene(self, &problem);
  if (!scene)
  {
    vtkErrorWithObjectMacro(self, "Invalid phantom: " << problem);
  }
  return scene;
}

// ---- Shapes
// --------------------------------------------------------------------------------------

int vtkAnalyticPhantomSource::AddSphere(int label,
  double level,
  double cx,
  double cy,
  double cz,
  double radius)
{
  return this->Internals->Add(this, phantom::MakeSphere(label, level, dvec3(cx, cy, cz), radius));
}

int vtkAnalyticPhantomSource::AddEllipsoid(int label,
  double level,
  const double center[3],
  const double radii[3],
  const double rotationXYZDegrees[3])
{
  return this->Internals->Add(this,
    phantom::MakeEllipsoid(
      label, level, Vec(center), Vec(radii), phantom::RotationXYZDegrees(Vec(rotationXYZDegrees))));
}

int vtkAnalyticPhantomSource::AddTorus(int label,
  double level,
  const double center[3],
  const double axis[3],
  double majorRadius,
  double minorRadius)
{
  return this->Internals->Add(
    this, phantom::MakeTorus(label, level, Vec(center), Vec(axis), majorRadius, minorRadius));
}

int vtkAnalyticPhantomSource::AddBox(int label,
  double level,
  const double center[3],
  const double halfSizes[3],
  const double rotationXYZDegrees[3])
{
  return this->Internals->Add(this,
    phantom::MakeBox(label,
      level,
      Vec(center),
      Vec(halfSizes),
      phantom::RotationXYZDegrees(Vec(rotationXYZDegrees))));
}

int vtkAnalyticPhantomSource::AddHalfSpace(int label,
  double level,
  const double point[3],
  const double normal[3])
{
  return this->Internals->Add(this, phantom::MakeHalfSpace(label, level, Vec(point), Vec(normal)));
}

int vtkAnalyticPhantomSource::AddHelixTube(int label,
  double level,
  const double center[3],
  double helixRadius,
  double pitch,
  double turns,
  double tubeRadius)
{
  const double axis[3] = { 0.0, 0.0, 1.0 };
  return this->AddOrientedHelixTube(
    label, level, center, axis, helixRadius, pitch, turns, tubeRadius);
}

int vtkAnalyticPhantomSource::AddOrientedHelixTube(int label,
  double level,
  const double center[3],
  const double axis[3],
  double helixRadius,
  double pitch,
  double turns,
  double tubeRadius)
{
  return this->Internals->Add(this,
    phantom::MakeHelixTube(
      label, level, Vec(center), Vec(axis), helixRadius, pitch, turns, tubeRadius));
}

int vtkAnalyticPhantomSource::AddManualHelix(int label,
  double level,
  const double center[3],
  double helixRadius,
  double pitch,
  double turns)
{
  // The tube radius is filled in from ManualHelixTubeRadius when the scene is built.
  return this->Internals->Add(this,
    phantom::MakeManualHelix(
      label, level, Vec(center), dvec3(0.0, 0.0, 1.0), helixRadius, pitch, turns, 1.0),
    true);
}

void vtkAnalyticPhantomSource::RemoveAllShapes()
{
  if (!this->Internals->Shapes.empty())
  {
    this->Internals->Shapes.clear();
    this->Modified();
  }
}

int vtkAnalyticPhantomSource::GetNumberOfShapes()
{
  return static_cast<int>(this->Internals->Shapes.size());
}

// ---- Presets -----------------------------------------------------------------------------------

namespace
{
// Where presets are placed: index Dimensions/2 + (0.31, -0.17, 0.43), sizes in voxels of the
// smallest spacing, axes along the grid's orthonormalized directions.
struct PresetFrame
{
  dvec3 center;
  double voxel;
  dmat3 axes;
};

PresetFrame MakePresetFrame(vtkAnalyticPhantomSource* self)
{
  const phantom::Grid grid = vtkAnalyticPhantomSourceAccess::GetGrid(self);
  PresetFrame f;
  const dvec3 index =
    dvec3(0.5 * grid.dims[0], 0.5 * grid.dims[1], 0.5 * grid.dims[2]) + dvec3(0.31, -0.17, 0.43);
  f.center = grid.IndexToPhysical(index);
  f.voxel = std::min({ grid.spacing.x, grid.spacing.y, grid.spacing.z });
  f.axes = OrthonormalFrame(grid.direction);
  return f;
}

constexpr double kPresetLevel = 200.0;
} // namespace

void vtkAnalyticPhantomSource::SetPresetToSphere(double radiusVoxels)
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  this->Internals->Add(
    this, phantom::MakeSphere(1, kPresetLevel, f.center, radiusVoxels * f.voxel));
}

void vtkAnalyticPhantomSource::SetPresetToNestedShells()
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  const double radii[3] = { 24.0, 16.0, 8.0 };
  const double levels[3] = { 80.0, 160.0, 240.0 };
  for (int i = 0; i < 3; ++i)
  {
    this->Internals->Add(this, phantom::MakeSphere(i + 1, levels[i], f.center, radii[i] * f.voxel));
  }
}

void vtkAnalyticPhantomSource::SetPresetToTorus()
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  this->Internals->Add(
    this, phantom::MakeTorus(1, kPresetLevel, f.center, f.axes[2], 22.0 * f.voxel, 6.0 * f.voxel));
}

void vtkAnalyticPhantomSource::SetPresetToObliquePlane()
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  const dvec3 normal = f.axes * glm::normalize(dvec3(1.0, 2.0, 3.0));
  this->Internals->Add(this, phantom::MakeHalfSpace(1, kPresetLevel, f.center, normal));
}

void vtkAnalyticPhantomSource::SetPresetToHelix(double tubeRadiusVoxels)
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  this->Internals->Add(this,
    phantom::MakeHelixTube(1,
      kPresetLevel,
      f.center,
      f.axes[2],
      16.0 * f.voxel,
      12.0 * f.voxel,
      3.0,
      tubeRadiusVoxels * f.voxel));
}

void vtkAnalyticPhantomSource::SetPresetToManualHelix()
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  this->Internals->Add(this,
    phantom::MakeManualHelix(
      1, kPresetLevel, f.center, f.axes[2], 16.0 * f.voxel, 12.0 * f.voxel, 3.0, 1.0),
    true);
  this->SetManual(true);
}

void vtkAnalyticPhantomSource::SetPresetToEllipsoid()
{
  const PresetFrame f = MakePresetFrame(this);
  this->Internals->Shapes.clear();
  this->Internals->Add(this,
    phantom::MakeEllipsoid(1,
      kPresetLevel,
      f.center,
      dvec3(20.0, 13.0, 8.0) * f.voxel,
      f.axes * phantom::RotationXYZDegrees(dvec3(30.0, 45.0, 60.0))));
}

// ---- Ground truth
// --------------------------------------------------------------------------------

double vtkAnalyticPhantomSource::SignedDistance(const double p[3], int label)
{
  const phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(this);
  return scene ? scene->SignedDistance(Vec(p), label) : std::numeric_limits<double>::quiet_NaN();
}

void vtkAnalyticPhantomSource::Normal(const double p[3], int label, double n[3])
{
  const phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(this);
  const dvec3 normal = scene ? scene->Normal(Vec(p), label) : dvec3(0.0);
  for (int i = 0; i < 3; ++i)
  {
    n[i] = normal[i];
  }
}

int vtkAnalyticPhantomSource::LabelAt(const double p[3])
{
  const phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(this);
  return scene ? scene->LabelAt(Vec(p)) : 0;
}

double vtkAnalyticPhantomSource::LevelAt(const double p[3])
{
  const phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(this);
  return scene ? scene->LevelAt(Vec(p)) : std::numeric_limits<double>::quiet_NaN();
}

namespace
{
int IntersectScene(vtkAnalyticPhantomSource* self,
  const double origin[3],
  const double direction[3],
  double tmax,
  const std::function<bool(int)>& visible,
  double result[8])
{
  std::fill(result, result + 8, 0.0);
  const phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(self);
  const dvec3 d = Vec(direction);
  if (!scene)
  {
    return 0;
  }
  if (!(glm::length(d) > 0.0) || !std::isfinite(glm::length(d)))
  {
    vtkErrorWithObjectMacro(self, "IntersectRay: the direction must be a non-zero finite vector");
    return 0;
  }
  phantom::Hit hit;
  if (!scene->FirstHit(Vec(origin), glm::normalize(d), 0.0, tmax, visible, hit))
  {
    return 0;
  }
  const double values[8] = { hit.t,
    static_cast<double>(hit.label),
    hit.point.x,
    hit.point.y,
    hit.point.z,
    hit.normal.x,
    hit.normal.y,
    hit.normal.z };
  std::copy(values, values + 8, result);
  return 1;
}
} // namespace

int vtkAnalyticPhantomSource::IntersectRay(const double origin[3],
  const double direction[3],
  double tmax,
  double result[8])
{
  return IntersectScene(
    this, origin, direction, tmax, [](int label) { return label != 0; }, result);
}

int vtkAnalyticPhantomSource::IntersectRayWithLabel(const double origin[3],
  const double direction[3],
  double tmax,
  int label,
  double result[8])
{
  return IntersectScene(
    this, origin, direction, tmax, [label](int l) { return l == label; }, result);
}

// ---- Pipeline
// ------------------------------------------------------------------------------------

namespace
{
// Everything RequestInformation and RequestData need to check; empty if fine.
std::string ProblemWith(vtkAnalyticPhantomSource* self, const phantom::Scene*& scene)
{
  std::string problem;
  scene = vtkAnalyticPhantomSourceAccess::GetScene(self, &problem);
  if (!scene)
  {
    return problem;
  }
  phantom::ScalarType type;
  if (!GrayTypeOf(self->GetGrayScalarType(), type))
  {
    return "GrayScalarType must be VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT, VTK_SHORT, VTK_FLOAT "
           "or VTK_DOUBLE, got " +
      std::to_string(self->GetGrayScalarType());
  }
  const int labelType = self->GetLabelScalarType();
  if (labelType != VTK_UNSIGNED_CHAR && labelType != VTK_UNSIGNED_SHORT)
  {
    return "LabelScalarType must be VTK_UNSIGNED_CHAR or VTK_UNSIGNED_SHORT, got " +
      std::to_string(labelType);
  }
  const int maxLabel = labelType == VTK_UNSIGNED_CHAR ? 255 : 65535;
  for (const phantom::Shape& s : scene->Shapes())
  {
    if (s.label > maxLabel)
    {
      return "label " + std::to_string(s.label) + " does not fit LabelScalarType (max " +
        std::to_string(maxLabel) + ")";
    }
  }
  // The upper bounds keep a request finite: Supersampling^3 samples per boundary voxel, and a
  // Gaussian kernel of about 6 PSFSigma + 1 taps per axis and voxel.
  if (self->GetSupersampling() < 1 || self->GetSupersampling() > 64)
  {
    return "Supersampling must be 1 to 64, got " + std::to_string(self->GetSupersampling());
  }
  const double* sigma = self->GetPSFSigma();
  if (!(sigma[0] >= 0.0 && sigma[1] >= 0.0 && sigma[2] >= 0.0 && sigma[0] <= 64.0 && sigma[1] <= 64.0 &&
        sigma[2] <= 64.0))
  {
    return "PSFSigma must be 0 to 64 voxels";
  }
  if (!(self->GetNoiseStdDev() >= 0.0))
  {
    return "NoiseStdDev must be >= 0";
  }
  if (std::string(self->GetGrayArrayName()).empty() ||
    std::string(self->GetLabelArrayName()).empty() ||
    std::string(self->GetGrayArrayName()) == self->GetLabelArrayName())
  {
    return "GrayArrayName and LabelArrayName must be non-empty and different";
  }
  return std::string();
}
} // namespace

int vtkAnalyticPhantomSource::RequestInformation(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  const phantom::Scene* scene = nullptr;
  const std::string problem = ProblemWith(this, scene);
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    // Leave nothing of a previous run behind.
    const int empty[6] = { 0, -1, 0, -1, 0, -1 };
    outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), empty, 6);
    if (vtkDataObject* output = outInfo->Get(vtkDataObject::DATA_OBJECT()))
    {
      output->Initialize();
    }
    return 0;
  }
  const int whole[6] = {
    0, this->Dimensions[0] - 1, 0, this->Dimensions[1] - 1, 0, this->Dimensions[2] - 1
  };
  outInfo->Set(vtkStreamingDemandDrivenPipeline::WHOLE_EXTENT(), whole, 6);
  outInfo->Set(vtkDataObject::SPACING(), this->Spacing, 3);
  outInfo->Set(vtkDataObject::ORIGIN(), this->Origin, 3);
  outInfo->Set(vtkDataObject::DIRECTION(), this->DirectionMatrix, 9);
  outInfo->Set(vtkAlgorithm::CAN_PRODUCE_SUB_EXTENT(), 1);
  vtkDataObject::SetPointDataActiveScalarInfo(outInfo, this->GrayScalarType, 1);
  return 1;
}

int vtkAnalyticPhantomSource::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkImageData* output = vtkImageData::GetData(outInfo);
  if (!output)
  {
    vtkErrorMacro(<< "No image output");
    return 0;
  }
  output->Initialize();
  const phantom::Scene* scene = nullptr;
  const std::string problem = ProblemWith(this, scene);
  if (!problem.empty())
  {
    vtkErrorMacro(<< problem);
    return 0;
  }

  int extent[6];
  outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_EXTENT(), extent);
  output->SetExtent(extent);
  output->SetSpacing(this->Spacing);
  output->SetOrigin(this->Origin);
  output->SetDirectionMatrix(this->DirectionMatrix);

  // Running out of memory (a huge grid) is an error of this request, not of the program.
  try
  {
    return [&]() -> int {
      const vtkIdType count = output->GetNumberOfPoints();
      vtkSmartPointer<vtkDataArray> gray =
        vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(this->GrayScalarType));
      vtkSmartPointer<vtkDataArray> labels =
        vtkSmartPointer<vtkDataArray>::Take(vtkDataArray::CreateDataArray(this->LabelScalarType));
      gray->SetName(this->GrayArrayName.c_str());
      labels->SetName(this->LabelArrayName.c_str());
      gray->SetNumberOfTuples(count);
      labels->SetNumberOfTuples(count);
      output->GetPointData()->SetScalars(gray);
      output->GetPointData()->AddArray(labels);
      if (count == 0)
      {
        return 1;
      }

      phantom::VoxelBuffers buffers;
      GrayTypeOf(this->GrayScalarType, buffers.grayType);
      buffers.gray = gray->GetVoidPointer(0);
      buffers.labelType = this->LabelScalarType == VTK_UNSIGNED_CHAR ? phantom::ScalarType::UInt8
                                                                     : phantom::ScalarType::UInt16;
      buffers.labels = labels->GetVoidPointer(0);
      phantom::VoxelizeOptions options = vtkAnalyticPhantomSourceAccess::GetVoxelizeOptions(this);
      options.progress = [this](double fraction) { this->UpdateProgress(fraction); };
      options.abort = [this]() { return this->GetAbortExecute() != 0; };
      const phantom::Extent ext{ { extent[0], extent[1], extent[2], extent[3], extent[4], extent[5] } };
      std::string error;
      const phantom::VoxelizeStatus status = phantom::Voxelize(
        *scene, vtkAnalyticPhantomSourceAccess::GetGrid(this), ext, options, buffers, &error);
      if (status == phantom::VoxelizeStatus::InvalidArguments)
      {
        output->Initialize();
        vtkErrorMacro(<< "Cannot voxelize: " << error);
        return 0;
      }
      if (status == phantom::VoxelizeStatus::Aborted)
      {
        output->Initialize(); // an aborted run leaves no half-filled volume behind
      }
      return 1;
    }();
  }
  catch (const std::bad_alloc&)
  {
    output->Initialize();
    vtkErrorMacro(<< "Out of memory for a " << (extent[1] - extent[0] + 1) << " x " << (extent[3] - extent[2] + 1)
                  << " x " << (extent[5] - extent[4] + 1) << " phantom.");
    return 0;
  }
}

// ---- Printing
// ------------------------------------------------------------------------------------

void vtkAnalyticPhantomSource::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Dimensions: (" << this->Dimensions[0] << ", " << this->Dimensions[1] << ", "
     << this->Dimensions[2] << ")\n";
  os << indent << "Spacing: (" << this->Spacing[0] << ", " << this->Spacing[1] << ", "
     << this->Spacing[2] << ")\n";
  os << indent << "Origin: (" << this->Origin[0] << ", " << this->Origin[1] << ", "
     << this->Origin[2] << ")\n";
  os << indent << "DirectionMatrix:";
  for (int i = 0; i < 9; ++i)
  {
    os << " " << this->DirectionMatrix[i];
  }
  os << "\n";
  os << indent << "GrayScalarType: " << vtkImageScalarTypeNameMacro(this->GrayScalarType) << "\n";
  os << indent << "LabelScalarType: " << vtkImageScalarTypeNameMacro(this->LabelScalarType) << "\n";
  os << indent << "GrayArrayName: " << this->GrayArrayName << "\n";
  os << indent << "LabelArrayName: " << this->LabelArrayName << "\n";
  os << indent << "Supersampling: " << this->Supersampling << "\n";
  os << indent << "PSFSigma: (" << this->PSFSigma[0] << ", " << this->PSFSigma[1] << ", "
     << this->PSFSigma[2] << ")\n";
  os << indent << "NoiseStdDev: " << this->NoiseStdDev << "\n";
  os << indent << "Seed: " << this->Seed << "\n";
  os << indent << "Manual: " << (this->Manual ? "On" : "Off") << "\n";
  os << indent << "ManualGrayValue: " << this->ManualGrayValue << "\n";
  os << indent << "ManualHelixTubeRadius: " << this->ManualHelixTubeRadius << "\n";
  os << indent << "BackgroundLevel: " << this->BackgroundLevel << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "NumberOfShapes: " << this->Internals->Shapes.size() << "\n";
}
