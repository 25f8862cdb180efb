// TestAnalyticPhantomSource: the VTK face of the analytic phantom. Output arrays (names,
// types, ranges), streaming (a sub-extent equals the same voxels of the whole extent), the
// direction matrix on the output, progress, ground truth and errors on bad parameters.
#include "vtkAnalyticPhantomSource.h"
#include "vtkAnalyticPhantomSourceInternals.h"

#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkExecutive.h"
#include "vtkImageData.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkTestErrorObserver.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "avolCheck.h"

namespace
{

bool Near(double a, double b, double tol)
{
  return std::abs(a - b) <= tol;
}

// Collects the ProgressEvent values.
class ProgressRecorder : public vtkCommand
{
public:
  static ProgressRecorder* New() { return new ProgressRecorder; }
  void Execute(vtkObject*, unsigned long, void* callData) override
  {
    this->Values.push_back(*static_cast<double*>(callData));
  }
  std::vector<double> Values;
};

void TestDefaultsAndArrays()
{
  vtkNew<vtkAnalyticPhantomSource> source;
  source->SetPresetToSphere(16.0);
  CHECK(source->GetNumberOfShapes() == 1);
  vtkNew<ProgressRecorder> progress;
  source->AddObserver(vtkCommand::ProgressEvent, progress);
  source->Update();
  vtkImageData* image = source->GetOutput();
  int extent[6];
  image->GetExtent(extent);
  CHECK(extent[0] == 0 && extent[1] == 63 && extent[3] == 63 && extent[5] == 63);
  vtkDataArray* gray = image->GetPointData()->GetScalars();
  CHECK(gray && std::string(gray->GetName()) == "Intensity");
  CHECK(gray && gray->GetDataType() == VTK_FLOAT);
  vtkDataArray* labels = image->GetPointData()->GetArray("Labels");
  CHECK(labels && labels->GetDataType() == VTK_UNSIGNED_CHAR);
  CHECK(labels && labels->GetNumberOfTuples() == 64 * 64 * 64);
  double range[2];
  gray->GetRange(range);
  CHECK(Near(range[0], 0.0, 1e-6) && Near(range[1], 200.0, 1e-6));
  labels->GetRange(range);
  CHECK(range[0] == 0.0 && range[1] == 1.0);
  // Partial volume: the sum of gray values is 200 times the sphere's volume in voxels.
  double sum = 0.0;
  for (vtkIdType i = 0; i < gray->GetNumberOfTuples(); ++i)
  {
    sum += gray->GetTuple1(i);
  }
  CHECK(Near(sum / 200.0 / (4.0 / 3.0 * vtkMath::Pi() * 16.0 * 16.0 * 16.0), 1.0, 0.002));
  CHECK(!progress->Values.empty() && Near(progress->Values.back(), 1.0, 1e-12));
  std::ostringstream printed;
  source->Print(printed);
  CHECK(printed.str().find("Supersampling: 4") != std::string::npos);
}

void TestTypesAndNames()
{
  const int grayTypes[] = {
    VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT, VTK_SHORT, VTK_FLOAT, VTK_DOUBLE
  };
  const int labelTypes[] = { VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT };
  for (int grayType : grayTypes)
  {
    for (int labelType : labelTypes)
    {
      vtkNew<vtkAnalyticPhantomSource> source;
      source->SetDimensions(20, 18, 16);
      source->SetPresetToSphere(5.0);
      source->SetGrayScalarType(grayType);
      source->SetLabelScalarType(labelType);
      source->SetGrayArrayName("CT");
      source->SetLabelArrayName("Segmentation");
      source->Update();
      vtkImageData* image = source->GetOutput();
      vtkDataArray* gray = image->GetPointData()->GetScalars();
      vtkDataArray* labels = image->GetPointData()->GetArray("Segmentation");
      CHECK(gray && std::string(gray->GetName()) == "CT" && gray->GetDataType() == grayType);
      CHECK(labels && labels->GetDataType() == labelType);
      CHECK(image->GetScalarType() == grayType);
      CHECK(image->GetNumberOfPoints() == 20 * 18 * 16);
      double range[2];
      gray->GetRange(range);
      CHECK(Near(range[1], 200.0, 0.5));
    }
  }
}

double Rotation[9] = { 0.8660254037844387,
  -0.5,
  0.0,
  0.5,
  0.8660254037844387,
  0.0,
  0.0,
  0.0,
  1.0 }; // 30 degrees about z

vtkSmartPointer<vtkAnalyticPhantomSource> MakeNoisySource()
{
  auto source = vtkSmartPointer<vtkAnalyticPhantomSource>::New();
  source->SetDimensions(40, 36, 32);
  source->SetSpacing(0.9, 1.0, 1.2);
  source->SetOrigin(-3.0, 2.0, 1.0);
  source->SetDirectionMatrix(Rotation);
  source->SetPresetToNestedShells();
  source->SetPSFSigma(0.8);
  source->SetNoiseStdDev(4.0);
  source->SetSeed(99);
  source->SetGrayScalarTypeToShort();
  source->SetLabelScalarTypeToUnsignedShort();
  return source;
}

void TestStreamingAndDirection()
{
  auto whole = MakeNoisySource();
  whole->Update();
  vtkImageData* all = whole->GetOutput();
  vtkMatrix3x3* direction = all->GetDirectionMatrix();
  for (int i = 0; i < 9; ++i)
  {
    CHECK(Near(direction->GetData()[i], Rotation[i], 1e-15));
  }
  CHECK(all->GetSpacing()[2] == 1.2 && all->GetOrigin()[0] == -3.0);

  // The labels are the ground truth at the physical voxel centres (direction included).
  vtkDataArray* labels = all->GetPointData()->GetArray("Labels");
  int mismatches = 0;
  for (int k = 0; k < 32; k += 3)
  {
    for (int j = 0; j < 36; j += 2)
    {
      for (int i = 0; i < 40; ++i)
      {
        double p[3];
        all->TransformIndexToPhysicalPoint(i, j, k, p);
        const int ijk[3] = { i, j, k };
        mismatches +=
          labels->GetTuple1(all->ComputePointId(const_cast<int*>(ijk))) != whole->LabelAt(p);
      }
    }
  }
  CHECK(mismatches == 0);
  double range[2];
  labels->GetRange(range);
  CHECK(range[0] == 0.0 && range[1] == 3.0);

  const int subs[][6] = {
    { 5, 20, 0, 35, 7, 12 }, { 39, 39, 35, 35, 31, 31 }, { 0, 39, 10, 11, 0, 31 }
  };
  for (const auto& sub : subs)
  {
    auto part = MakeNoisySource();
    CHECK(part->UpdateExtent(sub) == 1);
    vtkImageData* piece = part->GetOutput();
    int extent[6];
    piece->GetExtent(extent);
    for (int a = 0; a < 6; ++a)
    {
      CHECK(extent[a] == sub[a]);
    }
    int differences = 0;
    for (int k = sub[4]; k <= sub[5]; ++k)
    {
      for (int j = sub[2]; j <= sub[3]; ++j)
      {
        for (int i = sub[0]; i <= sub[1]; ++i)
        {
          differences += piece->GetScalarComponentAsDouble(i, j, k, 0) !=
            all->GetScalarComponentAsDouble(i, j, k, 0);
          const int ijk[3] = { i, j, k };
          differences += piece->GetPointData()->GetArray("Labels")->GetTuple1(
                           piece->ComputePointId(const_cast<int*>(ijk))) !=
            labels->GetTuple1(all->ComputePointId(const_cast<int*>(ijk)));
        }
      }
    }
    CHECK(differences == 0);
    CHECK(piece->GetDirectionMatrix()->GetData()[1] == Rotation[1]);
  }
}

void TestGroundTruth()
{
  vtkNew<vtkAnalyticPhantomSource> source;
  source->SetPresetToSphere(16.0);
  // Centre: index 32 + (0.31, -0.17, 0.43) with unit spacing and zero origin.
  const double c[3] = { 32.31, 31.83, 32.43 };
  CHECK(Near(source->SignedDistance(c, 1), -16.0, 1e-12));
  CHECK(source->LabelAt(c) == 1);
  CHECK(source->LevelAt(c) == 200.0);
  const double origin[3] = { c[0] - 30.0, c[1] + 8.0, c[2] };
  const double dir[3] = { 2.0, 0.0, 0.0 }; // not unit: normalized by IntersectRay
  double hit[8];
  CHECK(source->IntersectRay(origin, dir, 100.0, hit) == 1);
  CHECK(Near(hit[0], 30.0 - std::sqrt(256.0 - 64.0), 1e-12));
  CHECK(hit[1] == 1.0);
  CHECK(Near(hit[5], -std::sqrt(192.0) / 16.0, 1e-12) && Near(hit[6], 0.5, 1e-12));
  CHECK(source->IntersectRay(origin, dir, 10.0, hit) == 0);
  double n[3];
  const double outside[3] = { c[0], c[1], c[2] + 20.0 };
  source->Normal(outside, 1, n);
  CHECK(Near(n[2], 1.0, 1e-12));

  // The C++-only access gives the same scene the source voxelizes.
  const avol::phantom::Scene* scene = vtkAnalyticPhantomSourceAccess::GetScene(source);
  CHECK(scene && scene->Size() == 1);
  avol::phantom::Hit h;
  CHECK(scene &&
    scene->FirstHit(
      avol::dvec3(origin[0], origin[1], origin[2]), avol::dvec3(1, 0, 0), 0.0, 100.0, h) &&
    Near(h.t, 30.0 - std::sqrt(192.0), 1e-12));
  const avol::phantom::Grid grid = vtkAnalyticPhantomSourceAccess::GetGrid(source);
  CHECK(grid.dims[0] == 64);

  // Nested shells: label 2 is entered at radius 16 (the shell of label 1 lies before it).
  source->SetPresetToNestedShells();
  const double far[3] = { c[0] - 40.0, c[1], c[2] };
  const double x[3] = { 1.0, 0.0, 0.0 };
  CHECK(source->IntersectRay(far, x, 100.0, hit) == 1 && Near(hit[0], 16.0, 1e-12));
  CHECK(source->IntersectRayWithLabel(far, x, 100.0, 2, hit) == 1 && Near(hit[0], 24.0, 1e-12));
  CHECK(hit[1] == 2.0);

  // Manual helix: the one-voxel path has the label, the gray values are constant.
  source->SetPresetToManualHelix();
  CHECK(source->GetManual());
  source->Update();
  vtkDataArray* gray = source->GetOutput()->GetPointData()->GetScalars();
  double range[2];
  gray->GetRange(range);
  CHECK(range[0] == 100.0 && range[1] == 100.0);
  source->GetOutput()->GetPointData()->GetArray("Labels")->GetRange(range);
  CHECK(range[1] == 1.0);
  const double onCurve[3] = { c[0] + 16.0, c[1], c[2] - 18.0 }; // start of the curve
  CHECK(Near(source->SignedDistance(onCurve, 1), -0.5, 1e-9));
}

// A bad parameter must fail the update with a clear error and leave the output empty, even
// after a good run.
void ExpectFailure(vtkAnalyticPhantomSource* source, const std::string& expected)
{
  vtkNew<vtkTest::ErrorObserver> errors;
  vtkNew<vtkTest::ErrorObserver> executiveErrors;
  const unsigned long a = source->AddObserver(vtkCommand::ErrorEvent, errors);
  const unsigned long b =
    source->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, executiveErrors);
  const int ok = source->GetExecutive()->Update();
  CHECK(ok == 0);
  CHECK(errors->CheckErrorMessage(expected) == 0);
  CHECK(source->GetOutput()->GetNumberOfPoints() == 0);
  CHECK(source->GetOutput()->GetPointData()->GetNumberOfArrays() == 0);
  source->RemoveObserver(a);
  source->GetExecutive()->RemoveObserver(b);
}

void TestErrors()
{
  vtkNew<vtkAnalyticPhantomSource> source;
  source->SetDimensions(16, 16, 16);
  source->SetPresetToSphere(4.0);
  source->Update();
  CHECK(source->GetOutput()->GetNumberOfPoints() == 16 * 16 * 16);

  const int shapes = source->AddSphere(2, 100.0, 8.0, 8.0, 8.0, -1.0);
  CHECK(shapes == 1);
  ExpectFailure(source, "sphere radius must be > 0");
  source->SetPresetToSphere(4.0);

  source->SetDimensions(16, 0, 16);
  ExpectFailure(source, "dimensions must be >= 1");
  source->SetDimensions(16, 16, 16);

  source->SetSpacing(1.0, -1.0, 1.0);
  ExpectFailure(source, "spacing must be > 0");
  source->SetSpacing(1.0, 1.0, 1.0);

  source->SetSupersampling(0);
  ExpectFailure(source, "Supersampling must be 1 to 64");
  source->SetSupersampling(1000); // 10^9 samples per boundary voxel: refused, not run
  ExpectFailure(source, "Supersampling must be 1 to 64");
  source->SetSupersampling(4);

  source->SetPSFSigma(1e6); // a kernel of millions of taps per voxel: refused, not run
  ExpectFailure(source, "PSFSigma must be 0 to 64");
  source->SetPSFSigma(0.0);

  const double singular[9] = { 1, 0, 0, 0, 1, 0, 1, 0, 0 };
  source->SetDirectionMatrix(singular);
  ExpectFailure(source, "direction matrix must be non-singular");
  const double identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  source->SetDirectionMatrix(identity);

  const double centre[3] = { 8, 8, 8 };
  const double zero[3] = { 0, 0, 0 };
  source->AddTorus(3, 50.0, centre, zero, 4.0, 1.0);
  ExpectFailure(source, "torus axis");
  source->SetPresetToSphere(4.0);

  source->AddSphere(300, 50.0, 8.0, 8.0, 8.0, 2.0);
  ExpectFailure(source, "does not fit LabelScalarType");
  source->SetLabelScalarTypeToUnsignedShort();
  source->Update();
  CHECK(source->GetOutput()->GetNumberOfPoints() == 16 * 16 * 16);

  source->SetGrayScalarType(VTK_INT);
  ExpectFailure(source, "GrayScalarType must be");
  source->SetGrayScalarTypeToFloat();

  // Gray values that would be +-inf (1e308 overflowed the noise, the partial-volume sum or the
  // float) and spacings whose distances overflow or vanish (an all-background volume) are
  // refused.
  source->SetNoiseStdDev(1e308);
  ExpectFailure(source, "gray values could reach");
  source->SetNoiseStdDev(0.0);
  source->AddSphere(1, 1e308, 8.0, 8.0, 8.0, 3.0);
  ExpectFailure(source, "gray values could reach");
  source->SetPresetToSphere(4.0);
  source->AddSphere(1, 1e39, 8.0, 8.0, 8.0, 3.0);
  ExpectFailure(source, "float32");
  source->SetGrayScalarTypeToDouble();
  source->Update();
  CHECK(source->GetOutput()->GetNumberOfPoints() == 16 * 16 * 16);
  double range[2];
  source->GetOutput()->GetPointData()->GetScalars()->GetRange(range);
  CHECK(range[0] == 0.0 && range[1] == 1e39);
  source->SetGrayScalarTypeToFloat();
  for (double h : { 1e300, 1e-300 })
  {
    source->SetSpacing(h, h, h);
    source->SetPresetToSphere(4.0);
    ExpectFailure(source, "spacing must be 1e-100 to 1e+100");
  }
  source->SetSpacing(1e-90, 1e-90, 1e-90);
  source->SetPresetToSphere(4.0);
  source->Update();
  source->GetOutput()->GetPointData()->GetArray("Labels")->GetRange(range);
  CHECK(range[0] == 0.0 && range[1] == 1.0);
  source->SetSpacing(1.0, 1.0, 1.0);
  source->SetPresetToSphere(4.0);

  // A manual helix of a million turns: the turns in the grid, in a fraction of a second (the
  // whole curve took 43 s and gave an empty label map, while LabelAt said 1).
  {
    vtkNew<vtkAnalyticPhantomSource> helix;
    helix->SetDimensions(16, 16, 16);
    helix->AddManualHelix(1, 200.0, centre, 4.0, 3.0, 1e6);
    helix->Update();
    vtkDataArray* labels = helix->GetOutput()->GetPointData()->GetArray("Labels");
    CHECK(labels && labels->GetNumberOfTuples() == 16 * 16 * 16);
    int labelled = 0;
    for (vtkIdType i = 0; labels && i < labels->GetNumberOfTuples(); ++i)
    {
      labelled += labels->GetTuple1(i) == 1;
    }
    CHECK(labelled > 80);
    const double onCurve[3] = { 12.0, 8.0, 8.0 };
    CHECK(helix->LabelAt(onCurve) == 1);
    CHECK(labels && labels->GetTuple1(helix->GetOutput()->FindPoint(12.0, 8.0, 8.0)) == 1);
    // Too long to walk within the grid: refused.
    helix->RemoveAllShapes();
    helix->AddManualHelix(1, 200.0, centre, 2e4, 3.0, 8.0);
    ExpectFailure(helix, "the manual helix's centre curve runs");
  }

  // Ground-truth queries on a bad scene report an error and return NaN.
  source->AddSphere(1, 1.0, 0.0, 0.0, 0.0, 0.0);
  vtkNew<vtkTest::ErrorObserver> errors;
  source->AddObserver(vtkCommand::ErrorEvent, errors);
  CHECK(std::isnan(source->SignedDistance(centre, 1)));
  CHECK(errors->CheckErrorMessage("Invalid phantom") == 0);
}
} // namespace

int TestAnalyticPhantomSource(int, char*[])
{
  TestDefaultsAndArrays();
  TestTypesAndNames();
  TestStreamingAndDirection();
  TestGroundTruth();
  TestErrors();
  if (failures)
  {
    std::cerr << failures << " check(s) failed" << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
