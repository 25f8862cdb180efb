/**
 * @class   vtkAttributedObjectTable
 * @brief   the objects of a labelled volume: label -> name, intensity range, colour, material
 *
 * One entry per label value of the label map. A sample of the volume belongs to the object of a
 * label in its 2x2x2 neighbourhood whose classification condition holds there (Tiede et al.,
 * "High Quality Rendering of Attributed Volume Data", §2.2):
 *  - a *threshold* object: the interpolated gray value of its classification volume lies in
 *    [Lower, Upper];
 *  - a *manual* object (no threshold boundary, e.g. hand-segmented): the interpolated binary
 *    indicator of its label is >= 0.5 (§2.5).
 * Labels absent from the table are unclassified (never drawn). Ranges may touch (one surface),
 * leave a gap (two surfaces) or overlap (the rules of §2.3 decide).
 *
 * Two modification times: GetMTime() changes with anything; GetClassificationMTime() only with
 * what decides membership (labels, ranges, manual flags, classification volumes, visibility), so
 * a mapper keeps its acceleration structures when only colours or materials change.
 *
 * @sa vtkAttributedVolumeMapper
 */
#ifndef vtkAttributedObjectTable_h
#define vtkAttributedObjectTable_h

#include "vtkAttributedVolumeModule.h" // for export macro
#include "vtkObject.h"

#include <memory> // for std::unique_ptr
#include <string> // for Entry::Name

class VTKATTRIBUTEDVOLUME_EXPORT vtkAttributedObjectTable : public vtkObject
{
public:
  static vtkAttributedObjectTable* New();
  vtkTypeMacro(vtkAttributedObjectTable, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /**
   * Adds the object of a label, or replaces it, with a threshold range and a colour (other
   * properties default: opaque, visible, threshold-classified on volume 0, ambient 0.1, diffuse
   * 0.9, specular 0.2, power 10). Returns its index. Colour components are in [0, 1] (divide a
   * colour table's 0-255 values by 255); others are an error (-1, the table unchanged).
   */
  int SetObject(vtkIdType label, const char* name, double lower, double upper, double r, double g,
    double b);
  /// Adds a manually segmented object (classified by its label indicator, no range).
  int SetManualObject(vtkIdType label, const char* name, double r, double g, double b);
  void RemoveObject(vtkIdType label);
  void RemoveAllObjects();

  int GetNumberOfObjects() const;
  /// Label of the object at index i (0 <= i < GetNumberOfObjects()), or -1.
  vtkIdType GetLabel(int i) const;
  /// Index of the object of a label, or -1.
  int FindObject(vtkIdType label) const;
  bool HasLabel(vtkIdType label) const { return this->FindObject(label) >= 0; }

  ///@{
  /**
   * Per-label properties. Setting a property of a label that is not in the table is an error
   * (vtkErrorMacro); getters return defaults for it. Setting the value a property already has
   * changes neither modification time.
   */
  void SetName(vtkIdType label, const char* name);
  const char* GetName(vtkIdType label) const;
  void SetRange(vtkIdType label, double lower, double upper);
  void GetRange(vtkIdType label, double range[2]) const;
  void SetColor(vtkIdType label, double r, double g, double b);
  void GetColor(vtkIdType label, double rgb[3]) const;
  void SetOpacity(vtkIdType label, double opacity);
  double GetOpacity(vtkIdType label) const;
  void SetVisibility(vtkIdType label, bool visible);
  bool GetVisibility(vtkIdType label) const;
  void SetManual(vtkIdType label, bool manual);
  bool GetManual(vtkIdType label) const;
  /// Which classification volume the range applies to (0: the mapper's gray-value array; at most
  /// 3, the mapper's last).
  void SetClassificationVolume(vtkIdType label, int volume);
  int GetClassificationVolume(vtkIdType label) const;
  /**
   * Classification by an ellipsoid in RGB space (paper §3.1, as for the Visible Human's colour
   * cross-sections) instead of the intensity range: the object is where the colour volume
   * (vtkAttributedVolumeMapper::SetColorArrayName), trilinearly interpolated, lies inside the
   * ellipsoid with this centre (0..255 per channel), semi-axis lengths `radii` (> 0) along the
   * three orthonormal directions `axes` (row-wise, 9 values; nullptr, or the overload without
   * `axes`, which Python can call: the R, G, B axes). ClearColorEllipsoid returns to the range.
   */
  void SetColorEllipsoid(vtkIdType label, const double centre[3], const double radii[3], const double axes[9]);
  void SetColorEllipsoid(vtkIdType label, const double centre[3], const double radii[3]);
  void ClearColorEllipsoid(vtkIdType label);
  bool GetColorClassified(vtkIdType label) const;
  void SetMaterial(vtkIdType label, double ambient, double diffuse, double specular,
    double specularPower);
  void GetMaterial(vtkIdType label, double material[4]) const;
  /// The same, returned (in Python: table.GetColor(1) gives (r, g, b)); the values stay until
  /// the next of these calls.
  double* GetRange(vtkIdType label) VTK_SIZEHINT(2);
  double* GetColor(vtkIdType label) VTK_SIZEHINT(3);
  double* GetMaterial(vtkIdType label) VTK_SIZEHINT(4);
  ///@}

  /// Shows or hides every object.
  void SetAllVisible(bool visible);
  /// Thresholding off for the whole scene (paper fig. 17): every object classified by its
  /// interpolated label indicator (true), or every one by its range again (false).
  void SetAllManual(bool manual);

  /// Time of the last change of what decides membership (not colours or materials).
  vtkMTimeType GetClassificationMTime() const;

  /// Replaces this table's contents by a copy of another's.
  void DeepCopy(vtkAttributedObjectTable* other);

#if !defined(__VTK_WRAP__)
  struct Entry
  {
    vtkIdType Label = 0;
    std::string Name;
    double Lower = 0, Upper = 0;
    double Color[3] = { 1, 1, 1 };
    double Opacity = 1;
    bool Visible = true;
    bool Manual = false;
    int Volume = 0;
    double Ambient = 0.1, Diffuse = 0.9, Specular = 0.2, SpecularPower = 10;
    bool ColorClass = false;
    double ColorCentre[3] = { 0, 0, 0 };
    double ColorMetric[9] = { 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // row-wise: |M (rgb - centre)| <= 1
  };
  /// The entry at index i (C++ only; nullptr if out of range).
  const Entry* GetEntry(int i) const;
#endif

protected:
  vtkAttributedObjectTable();
  ~vtkAttributedObjectTable() override;

private:
  vtkAttributedObjectTable(const vtkAttributedObjectTable&) = delete;
  void operator=(const vtkAttributedObjectTable&) = delete;

  struct Internals;
  std::unique_ptr<Internals> Impl;
  double Returned[4] = { 0, 0, 0, 0 }; // what GetRange/GetColor/GetMaterial(label) return
#if !defined(__VTK_WRAP__)
  Entry* Find(vtkIdType label, const char* what);
  const Entry* Find(vtkIdType label) const;
  void SetAll(bool Entry::*flag, bool value);
#endif
  /// SetObject and SetManualObject: the entry whole, then one ModifiedEvent.
  int StoreObject(vtkIdType label, const char* name, double lower, double upper, double r, double g, double b,
    bool manual);
  void ClassificationModified();
};

#endif
