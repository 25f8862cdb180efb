// Multi-modality (paper §2.5.1, fig. 15): objects classified in their own volume. Two
// modalities on one grid: "CT" is bright in sphere A (label region 1) and in a decoy sphere D
// (label region 2); "MR" is bright in sphere B (region 2) and in a decoy E (region 1). Bone
// (label 1) is classified from CT, soft tissue (label 2) from MR: only then are A and B drawn
// and the decoys not. Every hit of label 1 must lie on A and every hit of label 2 on B (exact
// spheres), with the second modality given as an array of the input and as its own image;
// wrong set-ups fail with a clear error.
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
#include <string>

namespace
{
int Failures = 0;
void Check(bool ok, const std::string& what)
{
  if (!ok)
  {
    ++Failures;
    std::printf("FAILED: %s\n", what.c_str());
  }
}

constexpr int N = 40;
constexpr double R = 6.0;
const double A[3] = { 10.3, 14.2, 20.1 }, E[3] = { 10.6, 27.4, 19.7 }; // region x < 20
const double B[3] = { 29.4, 14.6, 19.8 }, D[3] = { 29.1, 27.1, 20.4 }; // region x >= 20

double Ramp(const double c[3], int i, int j, int k)
{
  const double r = std::sqrt((i - c[0]) * (i - c[0]) + (j - c[1]) * (j - c[1]) + (k - c[2]) * (k - c[2]));
  return std::min(1.0, std::max(0.0, R - r + 0.5));
}

double SphereDistance(const double c[3], const double* x)
{
  return std::fabs(std::sqrt((x[0] - c[0]) * (x[0] - c[0]) + (x[1] - c[1]) * (x[1] - c[1]) + (x[2] - c[2]) * (x[2] - c[2])) - R);
}

vtkSmartPointer<vtkUnsignedCharArray> Modality(const char* name, const double* bright, const double* decoy)
{
  auto a = vtkSmartPointer<vtkUnsignedCharArray>::New();
  a->SetName(name);
  a->SetNumberOfTuples(N * N * N);
  vtkIdType p = 0;
  for (int k = 0; k < N; ++k)
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i, ++p)
        a->SetValue(p, static_cast<unsigned char>(std::lround(20 + 180 * std::max(Ramp(bright, i, j, k), Ramp(decoy, i, j, k)))));
  return a;
}

struct Counts
{
  int Bone = 0, Tissue = 0, BoneOff = 0, TissueOff = 0;
};

Counts Render(vtkAttributedVolumeMapper* m, vtkRenderer* ren, vtkVolume* vol)
{
  Counts c;
  vtkNew<vtkImageData> out;
  if (!m->RenderToImage(ren, vol, 160, 160, out))
  {
    return c;
  }
  auto* label = vtkIntArray::SafeDownCast(out->GetPointData()->GetArray("Label"));
  auto* pos = vtkDoubleArray::SafeDownCast(out->GetPointData()->GetArray("Position"));
  for (vtkIdType p = 0; p < label->GetNumberOfTuples(); ++p)
  {
    const double* x = pos->GetPointer(3 * p);
    if (label->GetValue(p) == 1)
    {
      ++c.Bone;
      c.BoneOff += SphereDistance(A, x) > 0.3;
    }
    else if (label->GetValue(p) == 2)
    {
      ++c.Tissue;
      c.TissueOff += SphereDistance(B, x) > 0.3;
    }
  }
  return c;
}
} // namespace

int TestAttributedVolumeMapperMultiModality(int, char*[])
{
  vtkNew<vtkImageData> image;
  image->SetDimensions(N, N, N);
  vtkNew<vtkUnsignedCharArray> labels;
  labels->SetName("Labels");
  labels->SetNumberOfTuples(N * N * N);
  for (vtkIdType p = 0; p < labels->GetNumberOfTuples(); ++p)
  {
    labels->SetValue(p, p % N < 20 ? 1 : 2);
  }
  auto ct = Modality("CT", A, D);
  auto mr = Modality("MR", B, E);
  image->GetPointData()->SetScalars(ct);
  image->GetPointData()->AddArray(labels);
  image->GetPointData()->AddArray(mr);

  vtkNew<vtkAttributedObjectTable> table;
  table->SetObject(1, "bone", 110, 255, 0.95, 0.95, 0.85);
  table->SetObject(2, "soft tissue", 110, 255, 0.9, 0.5, 0.5);
  table->SetClassificationVolume(2, 1);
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
  cam->SetFocalPoint(19.5, 19.5, 19.5);
  cam->SetPosition(19.5, 19.5, 120);
  cam->SetViewUp(0, 1, 0);
  cam->SetParallelScale(21);
  ren->ResetCameraClippingRange();

  // Without the second modality, object 2 names a volume that does not exist: a clear error.
  Counts c = Render(mapper, ren, vol);
  Check(errors->Errors == 1 && errors->Message.find("volume 1") != std::string::npos,
    "an object naming a missing volume is refused (" + errors->Message + ")");

  // Everything from CT alone (the single-modality mistake): label 2 shows the decoy D.
  table->SetClassificationVolume(2, 0);
  c = Render(mapper, ren, vol);
  std::printf("CT only:          bone %d hits (%d off sphere A), tissue %d hits (%d off sphere B)\n", c.Bone,
    c.BoneOff, c.Tissue, c.TissueOff);
  Check(c.Tissue > 500 && c.TissueOff > 0.9 * c.Tissue, "from CT alone, soft tissue is the decoy");

  // MR as an array of the input.
  table->SetClassificationVolume(2, 1);
  mapper->SetClassificationArrayName(1, "MR");
  c = Render(mapper, ren, vol);
  std::printf("MR as an array:   bone %d hits (%d off sphere A), tissue %d hits (%d off sphere B); %s\n", c.Bone,
    c.BoneOff, c.Tissue, c.TissueOff, mapper->GetLastKernelName());
  Check(c.Bone > 500 && c.BoneOff == 0, "bone from CT lies on sphere A");
  Check(c.Tissue > 500 && c.TissueOff == 0, "soft tissue from MR lies on sphere B");
  Check(std::string(mapper->GetLastKernelName()).find("MultiVolume") != std::string::npos,
    "the multi-volume kernel runs");
  const vtkTypeUInt64 interpolations = mapper->GetLastNumberOfInterpolations();

  // MR as its own image on the same grid (array by name, then its active scalars).
  vtkNew<vtkImageData> mrImage;
  mrImage->SetDimensions(N, N, N);
  mrImage->GetPointData()->SetScalars(mr);
  mapper->SetClassificationVolumeData(1, mrImage);
  const Counts own = Render(mapper, ren, vol);
  Check(own.Bone == c.Bone && own.Tissue == c.Tissue && own.BoneOff == 0 && own.TissueOff == 0,
    "MR as its own image: the same picture");
  Check(mapper->GetLastNumberOfInterpolations() == interpolations, "the same interpolations, each volume once per sample");
  mapper->SetClassificationArrayName(1, nullptr);
  const Counts scalars = Render(mapper, ren, vol);
  Check(scalars.Bone == c.Bone && scalars.Tissue == c.Tissue, "MR image's active scalars: the same picture");

  // A second modality on another grid: refused.
  vtkNew<vtkImageData> small;
  small->SetDimensions(N / 2, N, N);
  small->AllocateScalars(VTK_UNSIGNED_CHAR, 1);
  mapper->SetClassificationVolumeData(1, small);
  const int before = errors->Errors;
  Render(mapper, ren, vol);
  Check(errors->Errors == before + 1 && errors->Message.find("grid") != std::string::npos,
    "a modality on another grid is refused (" + errors->Message + ")");
  return Failures ? EXIT_FAILURE : EXIT_SUCCESS;
}
