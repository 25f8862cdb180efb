/**
 * @class   vtkAttributedObjectTableReader
 * @brief   reads the label tables of 3D Slicer, FreeSurfer, ITK-SNAP and mricron into a
 *          vtkAttributedObjectTable
 *
 * A label table names the labels of a label map and gives them a colour; it has no intensity
 * ranges. Every object read gets the intensity range DefaultRange (default: any gray value,
 * [-VTK_DOUBLE_MAX, VTK_DOUBLE_MAX], so the objects are classified by their labels alone: the
 * mapper then places their surfaces at the 0.5 level of the interpolated label indicator, the
 * paper's rule 3), or is marked manual with SetManual(true). Set real ranges afterwards with
 * vtkAttributedObjectTable::SetRange for threshold-classified objects.
 *
 * Formats (SetFormat; AUTO, the default, decides by the file's content and name, see below):
 *  - SLICER: 3D Slicer colour table (.ctbl, .txt), lines `label name R G B A`, all of R, G, B, A
 *    integers in 0..255 and A the opacity (Slicer: "0 Background 0 0 0 0" is see-through).
 *    Slicer writes spaces of names as underscores; names are kept as written. A "# Color
 *    procedural file" (a continuous colour map) is refused.
 *  - FREESURFER: FreeSurferColorLUT.txt, lines `label name R G B A [tissue-type]`. FreeSurfer's
 *    fourth number is a *transparency* (its colortab.c sets alpha = 255 - A), so A = 0, which
 *    every entry of FreeSurferColorLUT.txt has, is opaque: opacity = (255 - A) / 255. The
 *    optional seventh column (tissue type) is ignored.
 *  - ITKSNAP: ITK-SNAP label description file, lines `IDX R G B A VIS MSH "LABEL"`, R, G, B in
 *    0..255, A in [0, 1] (ITK-SNAP calls it "transparency" but 1 is opaque: it is the opacity),
 *    VIS 0/1 the visibility (MSH, the mesh visibility, is ignored), the name in double quotes
 *    (spaces allowed).
 *  - MRICRON: mricron's label list (e.g. templates/aal.nii.txt), lines `index name [code]` (the
 *    optional integer code, e.g. AAL's 2001, is ignored). It has no colours: they come from the
 *    palette LookupTableFileName if set, else from GenerateColor(). The palette is mricron's
 *    binary .lut: 768 bytes, the 256 red values, then the 256 green, then the 256 blue (planar,
 *    not interleaved; checked against templates/aal.nii.lut, whose left/right region pairs have
 *    equal colours only in the planar reading), label i taking entry i. Also accepted: ImageJ's
 *    800-byte variant (a 32-byte header starting "ICOL", then the same 768 bytes) and mricron's
 *    text palettes (lut/blue_otto.lut: lines `S index R G B` after a `*` header; or lines
 *    `index R G B`). Labels beyond 255 get GenerateColor(). Note: the aal.nii.lut of Debian's
 *    mricron-data is mricron's generic label palette (byte-identical to
 *    JHU-WhiteMatter-labels-1mm.nii.lut), not one made for the AAL: entries 21-30, 63, 64 and
 *    113-116 are black. The reader keeps the file's colours as they are.
 *
 * Auto-detection: a `# Color table file` header or the .ctbl extension means SLICER; a header
 * naming ITK-SNAP, or a first entry of 8 or more fields with a quoted name, means ITKSNAP; a
 * header or file name naming FreeSurfer (FreeSurferColorLUT), or 7-field entries, means
 * FREESURFER; entries of 2 or 3 fields mean MRICRON. Six-field entries without a header are
 * Slicer's and FreeSurfer's alike: they are read as FREESURFER when every fourth number is 0
 * (in Slicer's reading that table would be entirely invisible), else as SLICER. GetLastFormat()
 * tells which format the last Read used.
 *
 * Lines whose first non-blank character is `#` are comments; blank lines are skipped; Windows
 * line ends and a UTF-8 byte-order mark are accepted. Labels are integers. A label given twice
 * is warned about, and its first entry is used (FreeSurfer's behaviour). Label 0 (the
 * background of most label maps) is read like any other entry.
 *
 * Read() replaces the table's contents. A malformed line (wrong number of fields, a number out
 * of range or not a number, a missing quote) makes Read fail with a vtkErrorMacro naming the
 * file and the line; the table is then left exactly as it was (nothing half-read is used).
 * GetErrorMessage() returns the message of the last failure.
 *
 * @code
 * vtkNew<vtkAttributedObjectTableReader> reader;
 * reader->SetFileName("/usr/share/mricron/templates/aal.nii.txt");
 * reader->SetLookupTableFileName("/usr/share/mricron/templates/aal.nii.lut");
 * reader->SetDefaultRange(55, 255); // gray matter of ch2.nii.gz
 * if (!reader->Read(table)) { ... reader->GetErrorMessage() ... }
 * @endcode
 *
 * @sa vtkAttributedObjectTable vtkAttributedVolumeMapper
 */
#ifndef vtkAttributedObjectTableReader_h
#define vtkAttributedObjectTableReader_h

#include "vtkAttributedVolumeModule.h" // for export macro
#include "vtkObject.h"

#include <string> // for ErrorMessage

class vtkAttributedObjectTable;

class VTKATTRIBUTEDVOLUME_EXPORT vtkAttributedObjectTableReader : public vtkObject
{
public:
  static vtkAttributedObjectTableReader* New();
  vtkTypeMacro(vtkAttributedObjectTableReader, vtkObject);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  enum Formats
  {
    AUTO = 0,
    SLICER = 1,
    FREESURFER = 2,
    ITKSNAP = 3,
    MRICRON = 4
  };

  ///@{
  /// The label table to read.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /// The format of FileName (default AUTO: detected from its content and name).
  vtkSetClampMacro(Format, int, AUTO, MRICRON);
  vtkGetMacro(Format, int);
  void SetFormatToAuto() { this->SetFormat(AUTO); }
  void SetFormatToSlicer() { this->SetFormat(SLICER); }
  void SetFormatToFreeSurfer() { this->SetFormat(FREESURFER); }
  void SetFormatToITKSNAP() { this->SetFormat(ITKSNAP); }
  void SetFormatToMricron() { this->SetFormat(MRICRON); }
  ///@}

  /// The format the last successful Read used (the detected one with AUTO); AUTO before.
  vtkGetMacro(LastFormat, int);

  /// "auto", "slicer", "freesurfer", "itksnap", "mricron" (nullptr for other values).
  static const char* GetFormatAsString(int format);
  /// The format of one of those names (case-insensitive), or -1.
  static int GetFormatFromString(const char* name);

  ///@{
  /**
   * mricron's palette (.lut) for a MRICRON label list. Optional: without it the labels get
   * GenerateColor(). Ignored, with a warning, for the other formats (they carry colours).
   */
  vtkSetStringMacro(LookupTableFileName);
  vtkGetStringMacro(LookupTableFileName);
  ///@}

  ///@{
  /// The intensity range every object read gets (default [-VTK_DOUBLE_MAX, VTK_DOUBLE_MAX]).
  vtkSetVector2Macro(DefaultRange, double);
  vtkGetVector2Macro(DefaultRange, double);
  ///@}

  ///@{
  /// Mark every object read manual (classified by its label indicator, §2.5). Default off.
  vtkSetMacro(Manual, bool);
  vtkGetMacro(Manual, bool);
  vtkBooleanMacro(Manual, bool);
  ///@}

  /**
   * Reads FileName into `table`, replacing its contents. Returns 1 on success, 0 on error
   * (reported with vtkErrorMacro; the table is then unchanged).
   */
  int Read(vtkAttributedObjectTable* table);

  /// The message of the last failed Read ("" after a successful one).
  const char* GetErrorMessage() const { return this->ErrorMessage.c_str(); }

  /// The number of entries the last successful Read produced.
  vtkGetMacro(NumberOfObjectsRead, int);

  /**
   * The colour given to a label without one: hues spaced by the golden angle, so neighbouring
   * label values get distinct colours (saturation 0.55, value 0.95).
   */
  static void GenerateColor(vtkIdType label, double rgb[3]);

protected:
  vtkAttributedObjectTableReader();
  ~vtkAttributedObjectTableReader() override;

  char* FileName = nullptr;
  char* LookupTableFileName = nullptr;
  int Format = AUTO;
  int LastFormat = AUTO;
  double DefaultRange[2];
  bool Manual = false;
  int NumberOfObjectsRead = 0;

private:
  vtkAttributedObjectTableReader(const vtkAttributedObjectTableReader&) = delete;
  void operator=(const vtkAttributedObjectTableReader&) = delete;

  std::string ErrorMessage;
  void Fail(const std::string& message);
  /// Read without the guard against running out of memory.
  int ReadTable(vtkAttributedObjectTable* table);
};

#endif
