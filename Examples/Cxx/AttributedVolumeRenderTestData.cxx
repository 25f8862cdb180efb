// avol-render-testdata: inputs and checks for the tests of attributedvolume-render
// (Examples/Render.cmake). Not installed.
//
//   avol-render-testdata write DIR           the phantom in every input format, tables, bad files
//   avol-render-testdata check-png FILE W H  a W x H PNG with more than one colour
//   avol-render-testdata check-vti FILE W H [XMIN XMAX YMIN YMAX ZMIN ZMAX]
//                                            the mapper's arrays; hit positions inside the box
//   avol-render-testdata same-png A B        the two PNGs have identical pixels
#include "vtkAnalyticPhantomSource.h"

#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMatrix4x4.h"
#include "vtkMetaImageWriter.h"
#include "vtkNIFTIImageWriter.h"
#include "vtkNew.h"
#include "vtkPNGReader.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"
#include "vtkUnsignedCharArray.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <set>
#include <string>
#include <vector>

namespace
{
int Fail(const std::string& message)
{
  std::fprintf(stderr, "avol-render-testdata: %s\n", message.c_str());
  return 1;
}

bool WriteText(const std::string& path, const std::string& text)
{
  std::ofstream f(path, std::ios::binary);
  f << text;
  return bool(f);
}

/// An image with only one array of `source` (as its scalars), optionally with another spacing.
vtkSmartPointer<vtkImageData> OneArray(vtkImageData* source, const char* name, double spacing = 0)
{
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->CopyStructure(source);
  if (spacing > 0)
  {
    out->SetSpacing(spacing, spacing, spacing);
  }
  out->GetPointData()->SetScalars(source->GetPointData()->GetArray(name));
  return out;
}

bool WriteVTI(vtkImageData* image, const std::string& path)
{
  vtkNew<vtkXMLImageDataWriter> w;
  w->SetInputData(image);
  w->SetFileName(path.c_str());
  return w->Write() == 1;
}

/// A raw little-endian NRRD of an unsigned char image (VTK has no NRRD writer).
bool WriteNRRD(vtkImageData* image, const std::string& path)
{
  vtkDataArray* a = image->GetPointData()->GetScalars();
  if (!a || a->GetDataType() != VTK_UNSIGNED_CHAR)
  {
    return false;
  }
  int d[3];
  image->GetDimensions(d);
  const double* s = image->GetSpacing();
  std::ofstream f(path, std::ios::binary);
  f << "NRRD0004\ntype: unsigned char\ndimension: 3\nsizes: " << d[0] << " " << d[1] << " " << d[2]
    << "\nspacings: " << s[0] << " " << s[1] << " " << s[2] << "\nencoding: raw\n\n";
  f.write(static_cast<const char*>(a->GetVoidPointer(0)), std::streamsize(a->GetNumberOfTuples()));
  return bool(f);
}

int Write(const std::string& dir)
{
  vtkNew<vtkAnalyticPhantomSource> src;
  src->SetPresetToNestedShells(); // labels 1, 2, 3 at levels 80, 160, 240 on a 64^3 grid
  src->SetGrayScalarTypeToUnsignedChar();
  src->Update();
  vtkImageData* phantom = src->GetOutput();
  vtkNew<vtkAnalyticPhantomSource> small;
  small->SetPresetToNestedShells();
  small->SetDimensions(32, 32, 32);
  small->Update();

  bool ok = WriteVTI(phantom, dir + "/phantom.vti") &&
    WriteVTI(OneArray(phantom, "Intensity"), dir + "/gray.vti") &&
    WriteVTI(OneArray(phantom, "Labels"), dir + "/labels.vti") &&
    WriteVTI(OneArray(small->GetOutput(), "Labels"), dir + "/labels-dims.vti") &&
    WriteVTI(OneArray(phantom, "Labels", 1.5), dir + "/labels-spacing.vti") &&
    WriteNRRD(OneArray(phantom, "Labels"), dir + "/labels.nrrd");

  // NIfTI with an sform that moves the volume to (100, 200, 300).
  vtkNew<vtkMatrix4x4> sform;
  sform->SetElement(0, 3, 100);
  sform->SetElement(1, 3, 200);
  sform->SetElement(2, 3, 300);
  for (const char* name : { "Intensity", "Labels" })
  {
    vtkNew<vtkNIFTIImageWriter> w;
    w->SetInputData(OneArray(phantom, name));
    w->SetSFormMatrix(sform);
    const std::string path = dir + (name[0] == 'I' ? "/gray.nii.gz" : "/labels.nii.gz");
    w->SetFileName(path.c_str());
    w->Write();
    ok = ok && w->GetErrorCode() == 0;
  }
  {
    vtkNew<vtkMetaImageWriter> w;
    w->SetInputData(OneArray(phantom, "Intensity"));
    w->SetFileName((dir + "/gray.mha").c_str());
    w->Write();
    ok = ok && w->GetErrorCode() == 0;
  }

  ok = ok &&
    WriteText(dir + "/shells.ctbl",
      "# Color table file shells.ctbl\n# 4 values\n0 Background 0 0 0 0\n1 outer_shell 140 190 240 "
      "255\n2 middle_shell 240 190 115 255\n3 core 230 75 65 255\n") &&
    WriteText(dir + "/bad.ctbl",
      "# Color table file bad.ctbl\n1 outer_shell 140 190 240 255\n2 middle_shell 240 190\n") &&
    WriteText(dir + "/garbage.nii", "this is not a NIfTI file\n") &&
    WriteText(dir + "/volume.xyz", "unknown format\n");
  return ok ? 0 : Fail("could not write the test data into " + dir);
}

vtkSmartPointer<vtkImageData> ReadPNG(const std::string& path)
{
  vtkNew<vtkPNGReader> r;
  if (!r->CanReadFile(path.c_str()))
  {
    return nullptr;
  }
  r->SetFileName(path.c_str());
  r->Update();
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->ShallowCopy(r->GetOutput());
  return out;
}

int CheckPNG(const std::string& path, int w, int h)
{
  vtkSmartPointer<vtkImageData> img = ReadPNG(path);
  if (!img)
  {
    return Fail(path + " is missing or not a PNG");
  }
  int d[3];
  img->GetDimensions(d);
  if (d[0] != w || d[1] != h)
  {
    return Fail(path + " is " + std::to_string(d[0]) + " x " + std::to_string(d[1]) + ", expected " +
      std::to_string(w) + " x " + std::to_string(h));
  }
  vtkDataArray* a = img->GetPointData()->GetScalars();
  std::set<std::vector<double>> colours;
  std::vector<double> t(std::size_t(a->GetNumberOfComponents()));
  for (vtkIdType i = 0; i < a->GetNumberOfTuples() && colours.size() < 2; ++i)
  {
    a->GetTuple(i, t.data());
    colours.insert(t);
  }
  if (colours.size() < 2)
  {
    return Fail(path + " has a single colour: nothing was drawn");
  }
  std::printf("%s: %d x %d, %d components\n", path.c_str(), d[0], d[1], a->GetNumberOfComponents());
  return 0;
}

int CheckVTI(const std::string& path, int w, int h, const std::vector<double>& box)
{
  vtkNew<vtkXMLImageDataReader> r;
  if (!r->CanReadFile(path.c_str()))
  {
    return Fail(path + " is missing or not a VTK XML image");
  }
  r->SetFileName(path.c_str());
  r->Update();
  vtkImageData* img = r->GetOutput();
  int d[3];
  img->GetDimensions(d);
  if (d[0] != w || d[1] != h || d[2] != 1)
  {
    return Fail(path + ": wrong dimensions");
  }
  for (const char* name : { "Color", "Position", "Normal", "Label", "Depth" })
  {
    if (!img->GetPointData()->GetArray(name))
    {
      return Fail(path + ": no array " + name);
    }
  }
  vtkDataArray* depth = img->GetPointData()->GetArray("Depth");
  vtkDataArray* pos = img->GetPointData()->GetArray("Position");
  vtkIdType hits = 0;
  for (vtkIdType i = 0; i < depth->GetNumberOfTuples(); ++i)
  {
    if (depth->GetComponent(i, 0) >= 1.0)
    {
      continue;
    }
    ++hits;
    if (box.size() == 6)
    {
      for (int k = 0; k < 3; ++k)
      {
        const double p = pos->GetComponent(i, k);
        if (p < box[2 * k] || p > box[2 * k + 1])
        {
          return Fail(path + ": hit position " + std::to_string(p) + " (axis " + std::to_string(k) +
            ") outside [" + std::to_string(box[2 * k]) + ", " + std::to_string(box[2 * k + 1]) + "]");
        }
      }
    }
  }
  if (hits == 0)
  {
    return Fail(path + ": no pixel hit a surface");
  }
  std::printf("%s: %lld hits\n", path.c_str(), static_cast<long long>(hits));
  return 0;
}

int SamePNG(const std::string& a, const std::string& b)
{
  vtkSmartPointer<vtkImageData> x = ReadPNG(a), y = ReadPNG(b);
  if (!x || !y)
  {
    return Fail("cannot read " + a + " or " + b);
  }
  vtkDataArray* p = x->GetPointData()->GetScalars();
  vtkDataArray* q = y->GetPointData()->GetScalars();
  if (p->GetNumberOfValues() != q->GetNumberOfValues())
  {
    return Fail(a + " and " + b + " differ in size");
  }
  for (vtkIdType i = 0; i < p->GetNumberOfValues(); ++i)
  {
    if (p->GetVariantValue(i) != q->GetVariantValue(i))
    {
      return Fail(a + " and " + b + " differ at value " + std::to_string(i));
    }
  }
  std::printf("%s and %s are identical\n", a.c_str(), b.c_str());
  return 0;
}
} // namespace

int main(int argc, char* argv[])
{
  const std::string cmd = argc > 1 ? argv[1] : "";
  if (cmd == "write" && argc == 3)
  {
    return Write(argv[2]);
  }
  if (cmd == "check-png" && argc == 5)
  {
    return CheckPNG(argv[2], std::atoi(argv[3]), std::atoi(argv[4]));
  }
  if (cmd == "check-vti" && (argc == 5 || argc == 11))
  {
    std::vector<double> box;
    for (int i = 5; i < argc; ++i)
    {
      box.push_back(std::atof(argv[i]));
    }
    return CheckVTI(argv[2], std::atoi(argv[3]), std::atoi(argv[4]), box);
  }
  if (cmd == "same-png" && argc == 4)
  {
    return SamePNG(argv[2], argv[3]);
  }
  return Fail("usage: write DIR | check-png FILE W H | check-vti FILE W H [box] | same-png A B");
}
