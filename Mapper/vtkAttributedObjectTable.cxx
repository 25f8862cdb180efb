#include "vtkAttributedObjectTable.h"

#include "avolFrame.h" // Frame::MaxVolumes

#include "vtkObjectFactory.h"
#include "vtkTimeStamp.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

vtkStandardNewMacro(vtkAttributedObjectTable);

struct vtkAttributedObjectTable::Internals
{
  std::vector<Entry> Entries;
  std::unordered_map<vtkIdType, int> Index;
  vtkTimeStamp ClassificationTime;

  void Reindex()
  {
    this->Index.clear();
    for (std::size_t i = 0; i < this->Entries.size(); ++i)
    {
      this->Index[this->Entries[i].Label] = int(i);
    }
  }
};

vtkAttributedObjectTable::vtkAttributedObjectTable()
  : Impl(new Internals)
{
  this->Impl->ClassificationTime.Modified();
}

vtkAttributedObjectTable::~vtkAttributedObjectTable() = default;

void vtkAttributedObjectTable::ClassificationModified()
{
  this->Modified();
  this->Impl->ClassificationTime.Modified();
}

vtkMTimeType vtkAttributedObjectTable::GetClassificationMTime() const
{
  return this->Impl->ClassificationTime.GetMTime();
}

namespace
{
/// Colours and material coefficients: finite and not negative (NaN or a negative value would
/// shade every pixel of the object black, silently).
bool ValidCoefficient(double x)
{
  return x >= 0 && std::isfinite(x);
}

/// Colour components: in [0, 1] (0-255 values, as colour tables hold them, made every object
/// white, silently).
bool ValidColor(double r, double g, double b)
{
  return r >= 0 && r <= 1 && g >= 0 && g <= 1 && b >= 0 && b <= 1;
}
}

int vtkAttributedObjectTable::SetObject(
  vtkIdType label, const char* name, double lower, double upper, double r, double g, double b)
{
  return this->StoreObject(label, name, lower, upper, r, g, b, false);
}

int vtkAttributedObjectTable::SetManualObject(vtkIdType label, const char* name, double r, double g, double b)
{
  // (The flag is set before the event: an observer of it sees the manual object, not a
  // threshold object of range [0, 0].)
  return this->StoreObject(label, name, 0, 0, r, g, b, true);
}

int vtkAttributedObjectTable::StoreObject(
  vtkIdType label, const char* name, double lower, double upper, double r, double g, double b, bool manual)
{
  if (!(lower <= upper))
  {
    vtkErrorMacro("Object " << label << " (" << (name ? name : "") << "): lower bound " << lower
                            << " is not <= upper bound " << upper << "; object not set.");
    return -1;
  }
  if (!ValidColor(r, g, b))
  {
    vtkErrorMacro("Object " << label << " (" << (name ? name : "") << "): colour " << r << ", " << g << ", " << b
                            << " must be in [0, 1]; object not set.");
    return -1;
  }
  int i = this->FindObject(label);
  if (i < 0)
  {
    i = int(this->Impl->Entries.size());
    this->Impl->Entries.emplace_back();
    this->Impl->Index[label] = i;
  }
  Entry& e = this->Impl->Entries[i];
  e = Entry();
  e.Label = label;
  e.Name = name ? name : "";
  e.Lower = lower;
  e.Upper = upper;
  e.Color[0] = r;
  e.Color[1] = g;
  e.Color[2] = b;
  e.Manual = manual;
  this->ClassificationModified();
  return i;
}

void vtkAttributedObjectTable::RemoveObject(vtkIdType label)
{
  const int i = this->FindObject(label);
  if (i >= 0)
  {
    // Only the entries after i move: O(n - i) instead of rebuilding the whole index.
    std::vector<Entry>& e = this->Impl->Entries;
    this->Impl->Index.erase(label);
    e.erase(e.begin() + i);
    for (std::size_t k = std::size_t(i); k < e.size(); ++k)
    {
      this->Impl->Index[e[k].Label] = int(k);
    }
    this->ClassificationModified();
  }
}

void vtkAttributedObjectTable::RemoveAllObjects()
{
  if (!this->Impl->Entries.empty())
  {
    this->Impl->Entries.clear();
    this->Impl->Index.clear();
    this->ClassificationModified();
  }
}

int vtkAttributedObjectTable::GetNumberOfObjects() const
{
  return int(this->Impl->Entries.size());
}

vtkIdType vtkAttributedObjectTable::GetLabel(int i) const
{
  return i >= 0 && i < this->GetNumberOfObjects() ? this->Impl->Entries[i].Label : -1;
}

int vtkAttributedObjectTable::FindObject(vtkIdType label) const
{
  const auto it = this->Impl->Index.find(label);
  return it == this->Impl->Index.end() ? -1 : it->second;
}

const vtkAttributedObjectTable::Entry* vtkAttributedObjectTable::GetEntry(int i) const
{
  return i >= 0 && i < this->GetNumberOfObjects() ? &this->Impl->Entries[i] : nullptr;
}

vtkAttributedObjectTable::Entry* vtkAttributedObjectTable::Find(vtkIdType label, const char* what)
{
  const int i = this->FindObject(label);
  if (i < 0)
  {
    vtkErrorMacro("Cannot set the " << what << " of label " << label
                                    << ": the label is not in the table (add it with SetObject).");
    return nullptr;
  }
  return &this->Impl->Entries[i];
}

const vtkAttributedObjectTable::Entry* vtkAttributedObjectTable::Find(vtkIdType label) const
{
  const int i = this->FindObject(label);
  return i < 0 ? nullptr : &this->Impl->Entries[i];
}

void vtkAttributedObjectTable::SetName(vtkIdType label, const char* name)
{
  Entry* e = this->Find(label, "name");
  if (e && e->Name != (name ? name : ""))
  {
    e->Name = name ? name : "";
    this->Modified();
  }
}

const char* vtkAttributedObjectTable::GetName(vtkIdType label) const
{
  const Entry* e = this->Find(label);
  return e ? e->Name.c_str() : nullptr;
}

void vtkAttributedObjectTable::SetRange(vtkIdType label, double lower, double upper)
{
  if (!(lower <= upper))
  {
    vtkErrorMacro("Range of label " << label << ": lower bound " << lower
                                    << " is not <= upper bound " << upper << "; range unchanged.");
    return;
  }
  Entry* e = this->Find(label, "range");
  if (e && (e->Lower != lower || e->Upper != upper))
  {
    e->Lower = lower;
    e->Upper = upper;
    this->ClassificationModified();
  }
}

void vtkAttributedObjectTable::GetRange(vtkIdType label, double range[2]) const
{
  const Entry* e = this->Find(label);
  range[0] = e ? e->Lower : 0;
  range[1] = e ? e->Upper : 0;
}

void vtkAttributedObjectTable::SetColor(vtkIdType label, double r, double g, double b)
{
  if (!ValidColor(r, g, b))
  {
    vtkErrorMacro("Colour of object " << label << ": " << r << ", " << g << ", " << b
                                      << " must be in [0, 1]; not set.");
    return;
  }
  Entry* e = this->Find(label, "colour");
  if (e && (e->Color[0] != r || e->Color[1] != g || e->Color[2] != b))
  {
    e->Color[0] = r;
    e->Color[1] = g;
    e->Color[2] = b;
    this->Modified();
  }
}

void vtkAttributedObjectTable::GetColor(vtkIdType label, double rgb[3]) const
{
  const Entry* e = this->Find(label);
  for (int k = 0; k < 3; ++k)
  {
    rgb[k] = e ? e->Color[k] : 1;
  }
}

void vtkAttributedObjectTable::SetOpacity(vtkIdType label, double opacity)
{
  if (!(opacity >= 0 && opacity <= 1))
  {
    vtkErrorMacro("Opacity of label " << label << " must be in [0, 1], not " << opacity << ".");
    return;
  }
  Entry* e = this->Find(label, "opacity");
  if (e && e->Opacity != opacity)
  {
    // Zero opacity hides the object: that changes which macro-cells are empty.
    const bool hiddenChanged = (e->Opacity > 0) != (opacity > 0);
    e->Opacity = opacity;
    hiddenChanged ? this->ClassificationModified() : this->Modified();
  }
}

double vtkAttributedObjectTable::GetOpacity(vtkIdType label) const
{
  const Entry* e = this->Find(label);
  return e ? e->Opacity : 1;
}

void vtkAttributedObjectTable::SetVisibility(vtkIdType label, bool visible)
{
  Entry* e = this->Find(label, "visibility");
  if (e && e->Visible != visible)
  {
    e->Visible = visible;
    this->ClassificationModified();
  }
}

bool vtkAttributedObjectTable::GetVisibility(vtkIdType label) const
{
  const Entry* e = this->Find(label);
  return e ? e->Visible : false;
}

void vtkAttributedObjectTable::SetAllManual(bool manual)
{
  this->SetAll(&Entry::Manual, manual);
}

void vtkAttributedObjectTable::SetAllVisible(bool visible)
{
  this->SetAll(&Entry::Visible, visible);
}

void vtkAttributedObjectTable::SetAll(bool Entry::*flag, bool value)
{
  bool changed = false;
  for (Entry& e : this->Impl->Entries)
  {
    changed |= e.*flag != value;
    e.*flag = value;
  }
  if (changed)
  {
    this->ClassificationModified();
  }
}

void vtkAttributedObjectTable::SetManual(vtkIdType label, bool manual)
{
  Entry* e = this->Find(label, "manual flag");
  if (e && e->Manual != manual)
  {
    e->Manual = manual;
    this->ClassificationModified();
  }
}

void vtkAttributedObjectTable::SetColorEllipsoid(
  vtkIdType label, const double centre[3], const double radii[3], const double axes[9])
{
  Entry* e = this->Find(label, "colour ellipsoid");
  if (!e)
  {
    return;
  }
  static const double identity[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 };
  const double* r = axes ? axes : identity;
  for (int a = 0; a < 3; ++a)
  {
    // (A radius whose inverse a float does not hold, below about 3e-39, made the kernels'
    // metric infinite: nothing classified, not even the centre's colour.)
    if (!(radii[a] > 0) || !std::isfinite(radii[a]) || !(1.0 / radii[a] < double(FLT_MAX)))
    {
      vtkErrorMacro("Colour ellipsoid of object " << label << ": radii must be finite and above 3e-39 (a float holds their inverse); not set.");
      return;
    }
    if (!std::isfinite(centre[a]))
    {
      vtkErrorMacro("Colour ellipsoid of object " << label << ": the centre must be finite; not set.");
      return;
    }
    const double n = std::sqrt(r[3 * a] * r[3 * a] + r[3 * a + 1] * r[3 * a + 1] + r[3 * a + 2] * r[3 * a + 2]);
    if (!(std::fabs(n - 1) < 1e-6))
    {
      vtkErrorMacro("Colour ellipsoid of object " << label << ": axis " << a << " is not a unit vector; not set.");
      return;
    }
    const int b = (a + 1) % 3;
    const double dot = r[3 * a] * r[3 * b] + r[3 * a + 1] * r[3 * b + 1] + r[3 * a + 2] * r[3 * b + 2];
    if (!(std::fabs(dot) < 1e-6))
    {
      vtkErrorMacro("Colour ellipsoid of object " << label << ": axes " << a << " and " << b
                                                  << " are not orthogonal; not set.");
      return;
    }
  }
  // M = diag(1 / radii) x axes: row a projects onto axis a and scales by its radius.
  double metric[9];
  for (int a = 0; a < 3; ++a)
  {
    for (int k = 0; k < 3; ++k)
    {
      metric[3 * a + k] = r[3 * a + k] / radii[a];
    }
  }
  if (e->ColorClass && std::equal(centre, centre + 3, e->ColorCentre) &&
    std::equal(metric, metric + 9, e->ColorMetric))
  {
    return; // the ellipsoid it has
  }
  e->ColorClass = true;
  std::copy(centre, centre + 3, e->ColorCentre);
  std::copy(metric, metric + 9, e->ColorMetric);
  this->ClassificationModified();
}

void vtkAttributedObjectTable::SetColorEllipsoid(
  vtkIdType label, const double centre[3], const double radii[3])
{
  this->SetColorEllipsoid(label, centre, radii, nullptr);
}

void vtkAttributedObjectTable::ClearColorEllipsoid(vtkIdType label)
{
  Entry* e = this->Find(label, "colour ellipsoid");
  if (e && e->ColorClass)
  {
    e->ColorClass = false;
    this->ClassificationModified();
  }
}

bool vtkAttributedObjectTable::GetColorClassified(vtkIdType label) const
{
  const Entry* e = this->Find(label);
  return e ? e->ColorClass : false;
}

bool vtkAttributedObjectTable::GetManual(vtkIdType label) const
{
  const Entry* e = this->Find(label);
  return e ? e->Manual : false;
}

void vtkAttributedObjectTable::SetClassificationVolume(vtkIdType label, int volume)
{
  if (volume < 0 || volume >= avol::Frame::MaxVolumes)
  {
    vtkErrorMacro("Classification volume of label " << label << " must be in 0.." << avol::Frame::MaxVolumes - 1
                                                     << ", not " << volume);
    return;
  }
  Entry* e = this->Find(label, "classification volume");
  if (e && e->Volume != volume)
  {
    e->Volume = volume;
    this->ClassificationModified();
  }
}

int vtkAttributedObjectTable::GetClassificationVolume(vtkIdType label) const
{
  const Entry* e = this->Find(label);
  return e ? e->Volume : 0;
}

void vtkAttributedObjectTable::SetMaterial(
  vtkIdType label, double ambient, double diffuse, double specular, double specularPower)
{
  if (!ValidCoefficient(ambient) || !ValidCoefficient(diffuse) || !ValidCoefficient(specular) ||
    !ValidCoefficient(specularPower))
  {
    vtkErrorMacro("Material of object " << label << ": ambient " << ambient << ", diffuse " << diffuse
                                        << ", specular " << specular << ", power " << specularPower
                                        << " must be finite and not negative; not set.");
    return;
  }
  Entry* e = this->Find(label, "material");
  if (e &&
    (e->Ambient != ambient || e->Diffuse != diffuse || e->Specular != specular ||
      e->SpecularPower != specularPower))
  {
    e->Ambient = ambient;
    e->Diffuse = diffuse;
    e->Specular = specular;
    e->SpecularPower = specularPower;
    this->Modified();
  }
}

double* vtkAttributedObjectTable::GetRange(vtkIdType label)
{
  this->GetRange(label, this->Returned);
  return this->Returned;
}

double* vtkAttributedObjectTable::GetColor(vtkIdType label)
{
  this->GetColor(label, this->Returned);
  return this->Returned;
}

double* vtkAttributedObjectTable::GetMaterial(vtkIdType label)
{
  this->GetMaterial(label, this->Returned);
  return this->Returned;
}

void vtkAttributedObjectTable::GetMaterial(vtkIdType label, double material[4]) const
{
  const Entry* e = this->Find(label);
  const Entry d;
  const Entry& x = e ? *e : d;
  material[0] = x.Ambient;
  material[1] = x.Diffuse;
  material[2] = x.Specular;
  material[3] = x.SpecularPower;
}

void vtkAttributedObjectTable::DeepCopy(vtkAttributedObjectTable* other)
{
  if (!other)
  {
    vtkErrorMacro("DeepCopy needs a table to copy; this one is unchanged.");
    return;
  }
  if (other != this)
  {
    this->Impl->Entries = other->Impl->Entries;
    this->Impl->Reindex();
    this->ClassificationModified();
  }
}

void vtkAttributedObjectTable::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "ClassificationMTime: " << this->GetClassificationMTime() << "\n";
  os << indent << "NumberOfObjects: " << this->GetNumberOfObjects() << "\n";
  vtkIndent next = indent.GetNextIndent();
  for (const Entry& e : this->Impl->Entries)
  {
    // Every member of the entry, whichever classification is in use (a manual object keeps its
    // range, an ellipsoid-classified one its range and manual flag, for when they come back).
    os << next << e.Label << " \"" << e.Name << "\"" << (e.Manual ? " manual" : "")
       << (e.ColorClass ? " colour-classified" : "") << " range [" << e.Lower << ", " << e.Upper
       << "] on volume " << e.Volume << " colour (" << e.Color[0] << ", " << e.Color[1] << ", "
       << e.Color[2] << ") opacity " << e.Opacity << (e.Visible ? " visible" : " hidden")
       << " material ambient " << e.Ambient << " diffuse " << e.Diffuse << " specular "
       << e.Specular << " power " << e.SpecularPower << "\n";
    if (e.ColorClass)
    {
      const double* m = e.ColorMetric;
      os << next.GetNextIndent() << "RGB ellipsoid around (" << e.ColorCentre[0] << ", "
         << e.ColorCentre[1] << ", " << e.ColorCentre[2] << "), metric (" << m[0] << ", " << m[1]
         << ", " << m[2] << "; " << m[3] << ", " << m[4] << ", " << m[5] << "; " << m[6] << ", "
         << m[7] << ", " << m[8] << ")\n";
    }
  }
}
