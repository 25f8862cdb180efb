// avolScenes.h: the scenes the demo, the tests and the benchmarks share.
//
//  - The Colin27 MR head of Debian's mricron-data (ch2.nii.gz) with the AAL atlas (aal.nii.gz,
//    116 regions on the same 181 x 217 x 181 grid): skin by threshold on the label-0 voxels,
//    the atlas regions by a gray-matter threshold.
//  - Cameras by anatomical name for it.
#ifndef avolScenes_h
#define avolScenes_h

#include "vtkAttributedObjectTable.h"

#include "vtkCamera.h"
#include "vtkDataArray.h"
#include "vtkImageData.h"
#include "vtkMath.h"
#include "vtkMatrix4x4.h"
#include "vtkNIFTIImageReader.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkSmartPointer.h"

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/stat.h>

namespace avol
{
namespace scenes
{

inline std::string MricronTemplates()
{
  const char* env = std::getenv("AVOL_MRICRON_TEMPLATES");
  return env ? env : "/usr/share/mricron/templates";
}

inline bool FileExists(const std::string& path)
{
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

struct Head
{
  vtkSmartPointer<vtkImageData> Image; // "Intensity" (ch2, active scalars) and "Labels" (aal)
  vtkSmartPointer<vtkMatrix4x4> IndexToRAS; // the NIfTI qform (else sform): the vtkVolume's user matrix
  std::string Problem;                  // why it could not be loaded (empty when loaded)
};

/// Loads ch2 + aal from mricron-data. Skin and atlas thresholds suit ch2's 0..254 scale.
inline Head LoadColin27()
{
  Head h;
  const std::string dir = MricronTemplates();
  const std::string gray = dir + "/ch2.nii.gz", atlas = dir + "/aal.nii.gz";
  if (!FileExists(gray) || !FileExists(atlas))
  {
    h.Problem = "mricron-data is not installed (" + gray + ")";
    return h;
  }
  vtkNew<vtkNIFTIImageReader> g, a;
  g->SetFileName(gray.c_str());
  a->SetFileName(atlas.c_str());
  g->Update();
  a->Update();
  h.Image = vtkSmartPointer<vtkImageData>::New();
  h.Image->ShallowCopy(g->GetOutput());
  h.Image->GetPointData()->GetScalars()->SetName("Intensity");
  vtkSmartPointer<vtkDataArray> labels;
  labels.TakeReference(a->GetOutput()->GetPointData()->GetScalars()->NewInstance());
  labels->ShallowCopy(a->GetOutput()->GetPointData()->GetScalars());
  labels->SetName("Labels");
  h.Image->GetPointData()->AddArray(labels);
  h.IndexToRAS = vtkSmartPointer<vtkMatrix4x4>::New();
  // ch2.nii.gz carries only an sform: use the qform if there is one, else the sform.
  if (vtkMatrix4x4* q = g->GetQFormMatrix())
  {
    h.IndexToRAS->DeepCopy(q);
  }
  else if (vtkMatrix4x4* sform = g->GetSFormMatrix())
  {
    h.IndexToRAS->DeepCopy(sform);
  }
  return h;
}

/// Distinct colours by the golden angle in hue.
inline void RegionColor(int i, double rgb[3])
{
  const double hue = std::fmod(i * 0.618033988749895, 1.0);
  vtkMath::HSVToRGB(hue, 0.55, 0.95, rgb, rgb + 1, rgb + 2);
}

/// Skin (label 0, gray >= 35) and the 116 AAL regions (gray >= 55), names from aal.nii.txt.
inline void FillHeadTable(vtkAttributedObjectTable* table)
{
  table->RemoveAllObjects();
  table->SetObject(0, "skin", 35, 255, 0.95, 0.78, 0.66);
  std::ifstream names(MricronTemplates() + "/aal.nii.txt");
  std::string line;
  std::string name[117];
  while (std::getline(names, line))
  {
    std::istringstream in(line);
    int index;
    std::string n;
    if (in >> index >> n && index > 0 && index <= 116)
    {
      name[index] = n;
    }
  }
  for (int i = 1; i <= 116; ++i)
  {
    double rgb[3];
    RegionColor(i, rgb);
    table->SetObject(i, name[i].empty() ? ("region " + std::to_string(i)).c_str() : name[i].c_str(),
      55, 255, rgb[0], rgb[1], rgb[2]);
  }
}

/// A camera looking at `centre` (world) from an anatomical direction of the RAS frame:
/// "anterior", "posterior", "left", "right", "superior", "inferior".
inline void LookFrom(vtkCamera* cam, const double centre[3], const std::string& view, double distance)
{
  double d[3] = { 0, 1, 0 }, up[3] = { 0, 0, 1 };
  if (view == "posterior")
    d[1] = -1;
  else if (view == "left")
    d[0] = -1, d[1] = 0;
  else if (view == "right")
    d[0] = 1, d[1] = 0;
  else if (view == "superior")
    d[1] = 0, d[2] = 1, up[1] = 1, up[2] = 0;
  else if (view == "inferior")
    d[1] = 0, d[2] = -1, up[1] = 1, up[2] = 0;
  cam->SetFocalPoint(centre);
  cam->SetPosition(centre[0] + distance * d[0], centre[1] + distance * d[1], centre[2] + distance * d[2]);
  cam->SetViewUp(up);
}

} // namespace scenes
} // namespace avol

#endif
