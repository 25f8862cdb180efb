// TestAttributedObjectTableReader: the label tables of 3D Slicer, FreeSurfer, ITK-SNAP and
// mricron, written into the test's temporary folder, read into a vtkAttributedObjectTable:
// names, colours, opacity, visibility, the default range and manual flag, auto-detection,
// malformed lines (an error naming file and line, the table untouched), palettes, and the real
// mricron AAL list with its palette when mricron-data is installed.
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedObjectTableReader.h"

#include "vtkCommand.h"
#include "vtkNew.h"
#include "vtkTestUtilities.h"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <sys/stat.h>

#include "avolCheck.h"

namespace
{

std::string tempDir;

/// Counts errors and warnings of the reader (and keeps them off the output window).
class Messages : public vtkCommand
{
public:
  static Messages* New() { return new Messages; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings)++;
    this->Last = data ? static_cast<const char*>(data) : "";
  }
  int Errors = 0, Warnings = 0;
  std::string Last;
};

std::string Write(const std::string& name, const std::string& text)
{
  const std::string path = tempDir + "/" + name;
  std::ofstream f(path, std::ios::binary);
  f << text;
  return path;
}

bool Near(double a, double b, double tol = 1e-12)
{
  return std::fabs(a - b) <= tol;
}

bool ColorIs(vtkAttributedObjectTable* t, vtkIdType label, double r, double g, double b)
{
  double c[3];
  t->GetColor(label, c);
  return Near(c[0], r / 255.0) && Near(c[1], g / 255.0) && Near(c[2], b / 255.0);
}

struct Fixture
{
  vtkNew<vtkAttributedObjectTableReader> Reader;
  vtkNew<Messages> Log;
  vtkNew<vtkAttributedObjectTable> Table;
  Fixture()
  {
    this->Reader->AddObserver(vtkCommand::ErrorEvent, this->Log);
    this->Reader->AddObserver(vtkCommand::WarningEvent, this->Log);
  }
  int Read(const std::string& path, int format = vtkAttributedObjectTableReader::AUTO)
  {
    this->Reader->SetFileName(path.c_str());
    this->Reader->SetFormat(format);
    return this->Reader->Read(this->Table);
  }
};

void TestSlicer()
{
  Fixture f;
  // Windows line ends and a byte-order mark, as Slicer on Windows writes them.
  const std::string path = Write("slicer.txt",
    "\xEF\xBB\xBF# Color table file C:/data/Segmentation-label_ColorTable.ctbl\r\n# 4 values\r\n"
    "0 Background 0 0 0 0\r\n1 artery 216 101 79 255\r\n  2 bone 241 214 145 128\r\n"
    "\r\n3 connective_tissue 111 184 210 255\r\n");
  CHECK(f.Read(path) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::SLICER);
  CHECK(f.Reader->GetNumberOfObjectsRead() == 4);
  CHECK(f.Table->GetNumberOfObjects() == 4);
  CHECK(std::string(f.Table->GetName(1)) == "artery");
  CHECK(std::string(f.Table->GetName(3)) == "connective_tissue");
  CHECK(ColorIs(f.Table, 1, 216, 101, 79));
  CHECK(ColorIs(f.Table, 2, 241, 214, 145));
  CHECK(Near(f.Table->GetOpacity(0), 0.0));
  CHECK(Near(f.Table->GetOpacity(1), 1.0));
  CHECK(Near(f.Table->GetOpacity(2), 128 / 255.0));
  CHECK(f.Table->GetVisibility(1));
  double r[2];
  f.Table->GetRange(2, r);
  CHECK(r[0] == -VTK_DOUBLE_MAX && r[1] == VTK_DOUBLE_MAX);
  CHECK(!f.Table->GetManual(2));
  CHECK(f.Log->Errors == 0 && f.Log->Warnings == 0);

  // A .ctbl without the header is Slicer's by its extension.
  const std::string ctbl = Write("noheader.ctbl", "0 Background 0 0 0 0\n5 tumour 255 0 0 0\n");
  CHECK(f.Read(ctbl) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::SLICER);
  CHECK(Near(f.Table->GetOpacity(5), 0.0)); // Slicer's alpha is an opacity, whatever the values

  // A procedural (continuous) colour map is not a label table.
  const std::string proc = Write("procedural.txt", "# Color procedural file /x.txt\n# 2 points\n0 0 0 0\n255 1 1 1\n");
  CHECK(f.Read(proc) == 0);
  CHECK(f.Log->Last.find("procedural") != std::string::npos);
  CHECK(f.Table->GetNumberOfObjects() == 2); // untouched
}

void TestFreeSurfer()
{
  Fixture f;
  const std::string path = Write("FreeSurferColorLUT.txt",
    "#$Id: FreeSurferColorLUT.txt,v 1.70 2011/08/19 nicks Exp $\n\n"
    "#No. Label Name:                            R   G   B   A\n\n"
    "0   Unknown                                 0   0   0   0\n"
    "2   Left-Cerebral-White-Matter              245 245 245 0\n"
    "17  Left-Hippocampus                        220 216 20  0\n"
    "99  Half-Transparent                        10  20  30  128\n"
    "100 Invisible                               1   2   3   255\n");
  CHECK(f.Read(path) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::FREESURFER);
  CHECK(f.Table->GetNumberOfObjects() == 5);
  CHECK(std::string(f.Table->GetName(17)) == "Left-Hippocampus");
  CHECK(ColorIs(f.Table, 17, 220, 216, 20));
  // FreeSurfer's A is a transparency: 0 is opaque.
  CHECK(Near(f.Table->GetOpacity(2), 1.0));
  CHECK(Near(f.Table->GetOpacity(99), 127 / 255.0));
  CHECK(Near(f.Table->GetOpacity(100), 0.0));

  // Tissue-type column (embedded ctabs); no header, no telling name: 7 fields are FreeSurfer's.
  const std::string tt = Write("ctab-tt.txt", "0 Unknown 0 0 0 0 0\n3 ctx-lh 205 62 78 0 1\n");
  CHECK(f.Read(tt) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::FREESURFER);
  CHECK(ColorIs(f.Table, 3, 205, 62, 78) && Near(f.Table->GetOpacity(3), 1.0));

  // Six fields without header: all alphas 0 -> FreeSurfer (opaque); otherwise Slicer.
  const std::string zero = Write("plain-zero.txt", "1 a 10 20 30 0\n2 b 40 50 60 0\n");
  CHECK(f.Read(zero) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::FREESURFER);
  CHECK(Near(f.Table->GetOpacity(1), 1.0));
  const std::string some = Write("plain-some.txt", "0 bg 0 0 0 0\n1 a 10 20 30 255\n");
  CHECK(f.Read(some) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::SLICER);
  CHECK(Near(f.Table->GetOpacity(1), 1.0) && Near(f.Table->GetOpacity(0), 0.0));
  // Forcing the format overrides the detection.
  CHECK(f.Read(some, vtkAttributedObjectTableReader::FREESURFER) == 1);
  CHECK(Near(f.Table->GetOpacity(1), 0.0) && Near(f.Table->GetOpacity(0), 1.0));
  CHECK(f.Log->Errors == 0);
}

void TestITKSNAP()
{
  Fixture f;
  const std::string path = Write("labels.label",
    "################################################\n"
    "# ITK-SnAP Label Description File\n"
    "# File format: \n"
    "# IDX   -R-  -G-  -B-  -A--  VIS MSH  LABEL\n"
    "################################################\n"
    "    0     0    0    0        0  0  0    \"Clear Label\"\n"
    "    1   255    0    0        1  1  1    \"Left ventricle\"\n"
    "    2     0  255    0      0.5  1  0    \"Myocardium #2\"\n"
    "    3     0    0  255        1  0  1    \"\"\n");
  CHECK(f.Read(path) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::ITKSNAP);
  CHECK(f.Table->GetNumberOfObjects() == 4);
  CHECK(std::string(f.Table->GetName(0)) == "Clear Label");
  CHECK(std::string(f.Table->GetName(1)) == "Left ventricle");
  CHECK(std::string(f.Table->GetName(2)) == "Myocardium #2");
  CHECK(std::string(f.Table->GetName(3)).empty());
  CHECK(ColorIs(f.Table, 1, 255, 0, 0));
  CHECK(Near(f.Table->GetOpacity(2), 0.5));
  CHECK(!f.Table->GetVisibility(0) && f.Table->GetVisibility(1) && !f.Table->GetVisibility(3));
  // Without the header: recognized by the quoted names.
  const std::string bare = Write("snap.txt", "1 10 20 30 1 1 1 \"a b\"\n");
  CHECK(f.Read(bare) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::ITKSNAP);
  CHECK(f.Log->Errors == 0);
}

void TestMricron()
{
  Fixture f;
  // aal.nii.txt-like (space separated, code column, CRLF, blank lines at the end) and
  // JHU-like (tabs, no code).
  const std::string aal = Write("atlas.nii.txt", "1 Precentral_L 2001\r\n2 Precentral_R 2002\r\n300 Far 9\r\n\r\n\r\n");
  const std::string jhu = Write("jhu.nii.txt", "0\tUnclassified\r\n1\tMiddle_cerebellar_peduncle\r\n");
  CHECK(f.Read(aal) == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::MRICRON);
  CHECK(f.Table->GetNumberOfObjects() == 3);
  CHECK(std::string(f.Table->GetName(2)) == "Precentral_R");
  double expected[3], c[3];
  vtkAttributedObjectTableReader::GenerateColor(2, expected);
  f.Table->GetColor(2, c);
  CHECK(Near(c[0], expected[0]) && Near(c[1], expected[1]) && Near(c[2], expected[2]));
  CHECK(f.Read(jhu) == 1);
  CHECK(std::string(f.Table->GetName(0)) == "Unclassified");

  // A binary palette: planar, 256 red, 256 green, 256 blue.
  std::string lut(768, '\0');
  for (int i = 0; i < 256; ++i)
  {
    lut[i] = char(i);
    lut[256 + i] = char(255 - i);
    lut[512 + i] = char((7 * i) & 255);
  }
  const std::string lutPath = Write("atlas.nii.lut", lut);
  f.Reader->SetLookupTableFileName(lutPath.c_str());
  CHECK(f.Read(aal) == 1);
  CHECK(ColorIs(f.Table, 1, 1, 254, 7));
  CHECK(ColorIs(f.Table, 2, 2, 253, 14));
  vtkAttributedObjectTableReader::GenerateColor(300, expected); // beyond the palette
  f.Table->GetColor(300, c);
  CHECK(Near(c[0], expected[0]) && Near(c[1], expected[1]) && Near(c[2], expected[2]));
  // ImageJ's 800-byte variant and a text palette.
  const std::string icol = Write("icol.lut", std::string("ICOL") + std::string(28, '\0') + lut);
  f.Reader->SetLookupTableFileName(icol.c_str());
  CHECK(f.Read(aal) == 1 && ColorIs(f.Table, 2, 2, 253, 14));
  const std::string text = Write("text.lut", "* s=byte\tindex\tred\tgreen\tblue\nS\t0\t0\t0\t0\nS\t1\t250\t0\t255\nS\t2\t245\t1\t2\n");
  f.Reader->SetLookupTableFileName(text.c_str());
  CHECK(f.Read(aal) == 1 && ColorIs(f.Table, 1, 250, 0, 255) && ColorIs(f.Table, 2, 245, 1, 2));
  // A palette of the wrong size: error, table unchanged.
  const std::string shortLut = Write("short.lut", std::string(700, '\x01'));
  f.Reader->SetLookupTableFileName(shortLut.c_str());
  CHECK(f.Read(jhu) == 0);
  CHECK(f.Log->Last.find("768 bytes") != std::string::npos);
  CHECK(f.Table->GetNumberOfObjects() == 3 && f.Table->HasLabel(300));
  f.Reader->SetLookupTableFileName(nullptr);

  // Default range and manual flag go to every object.
  f.Reader->SetDefaultRange(35, 255);
  f.Reader->ManualOn();
  CHECK(f.Read(aal) == 1);
  double r[2];
  f.Table->GetRange(1, r);
  CHECK(r[0] == 35 && r[1] == 255);
  CHECK(f.Table->GetManual(1) && f.Table->GetManual(300));
  // An empty default range is refused.
  f.Reader->SetDefaultRange(10, 5);
  CHECK(f.Read(aal) == 0);
  CHECK(f.Table->GetManual(1)); // untouched
}

/// Each malformed file: Read fails, the message names file and line, the table is unchanged.
void TestMalformed()
{
  struct Case
  {
    const char* File;
    const char* Text;
    int Format;
    const char* Expect; // substring of the message
  };
  const Case cases[] = {
    { "bad-fields.ctbl", "# Color table file\n1 a 1 2 3 255\n2 b 1 2 3\n", 0, "bad-fields.ctbl:3: expected" },
    { "bad-byte.ctbl", "# Color table file\n1 a 1 2 300 255\n", 0, "bad-byte.ctbl:2: the blue value \"300\"" },
    { "bad-label.ctbl", "# Color table file\n\n#\nx1 a 1 2 3 255\n", 0, "bad-label.ctbl:4: the label \"x1\"" },
    { "bad-fs.txt", "#$Id: FreeSurferColorLUT.txt\n0 Unknown 0 0 0 0\n1 Left 1 2 3 0 x\n", 0,
      "bad-fs.txt:3: the tissue type" },
    { "bad-snap.txt", "# ITK-SnAP Label Description File\n1 255 0 0 1 1 1 \"ok\"\n2 0 255 0 1.5 1 1 \"a\"\n", 0,
      "bad-snap.txt:3: the alpha value \"1.5\"" },
    { "bad-quote.txt", "# ITK-SnAP Label Description File\n1 255 0 0 1 1 1 \"unterminated\n", 0,
      "bad-quote.txt:2: the label name has no closing quote" },
    { "bad-vis.txt", "# ITK-SnAP Label Description File\n1 255 0 0 1 2 1 \"a\"\n", 0,
      "bad-vis.txt:2: the visibility flags" },
    { "bad-mricron.txt", "1 Precentral_L 2001\n2 Precentral_R 2002 extra\n", 0, "bad-mricron.txt:2: expected 'index name [code]'" },
    { "bad-code.txt", "1 Precentral_L 2001\n2 Precentral_R code\n", 4, "bad-code.txt:2: the code \"code\"" },
    { "forced.ctbl", "# Color table file\n1 a 1 2 3 255\n", 3, "forced.ctbl:2: the quoted label name is missing" },
    { "empty.txt", "# nothing\n\n", 0, "empty.txt" },
    { "unknown.txt", "1 2 3 4 5\n", 0, "Cannot tell the format" },
  };
  for (const Case& c : cases)
  {
    Fixture f;
    f.Table->SetObject(42, "before", 1, 2, 0.1, 0.2, 0.3);
    const vtkMTimeType before = f.Table->GetMTime();
    const int ok = f.Read(Write(c.File, c.Text), c.Format);
    CHECK(ok == 0);
    CHECK(f.Log->Errors == 1);
    if (f.Log->Last.find(c.Expect) == std::string::npos ||
      std::string(f.Reader->GetErrorMessage()).find(c.Expect) == std::string::npos)
    {
      std::cerr << "For " << c.File << " expected \"" << c.Expect << "\" in: " << f.Log->Last << std::endl;
      ++failures;
    }
    CHECK(f.Table->GetNumberOfObjects() == 1 && f.Table->HasLabel(42));
    CHECK(std::string(f.Table->GetName(42)) == "before");
    CHECK(f.Table->GetMTime() == before);
  }

  Fixture f;
  CHECK(f.Read(tempDir + "/does-not-exist.ctbl") == 0);
  CHECK(std::string(f.Reader->GetErrorMessage()).find("cannot open") != std::string::npos);
  CHECK(f.Read(Write("binary.ctbl", std::string("\x01\x02\0\x03", 4))) == 0);
  CHECK(std::string(f.Reader->GetErrorMessage()).find("binary") != std::string::npos);
  f.Reader->SetFileName(nullptr);
  CHECK(f.Reader->Read(f.Table) == 0);
  CHECK(f.Reader->Read(nullptr) == 0);

  // A directory opens as a file and fails on its first read (libstdc++ threw from there): an
  // error, as the table file and as the palette, and the table is unchanged.
  Fixture dir;
  dir.Table->SetObject(42, "before", 1, 2, 0.1, 0.2, 0.3);
  const vtkMTimeType beforeDir = dir.Table->GetMTime();
  CHECK(dir.Read(tempDir) == 0);
  CHECK(dir.Log->Errors == 1);
  CHECK(std::string(dir.Reader->GetErrorMessage()).find(tempDir + " is a directory") !=
    std::string::npos);
  dir.Reader->SetLookupTableFileName(tempDir.c_str());
  CHECK(dir.Read(Write("dir-palette.txt", "1 Precentral_L 2001\n")) == 0);
  CHECK(dir.Log->Errors == 2);
  CHECK(std::string(dir.Reader->GetErrorMessage()).find("cannot read the palette: " + tempDir +
          " is a directory") != std::string::npos);
  CHECK(dir.Table->GetNumberOfObjects() == 1 && dir.Table->GetMTime() == beforeDir);
  // /dev/zero never ends: refused once it is larger than any label table.
  struct stat zero;
  if (::stat("/dev/zero", &zero) == 0)
  {
    dir.Reader->SetLookupTableFileName(nullptr);
    CHECK(dir.Read("/dev/zero") == 0);
    CHECK(std::string(dir.Reader->GetErrorMessage()).find("too large") != std::string::npos);
    CHECK(dir.Table->GetNumberOfObjects() == 1 && dir.Table->GetMTime() == beforeDir);
  }

  // A duplicate label is a warning; the first entry wins (FreeSurfer's behaviour).
  Fixture d;
  CHECK(d.Read(Write("dup.ctbl", "1 first 1 2 3 255\n1 second 4 5 6 255\n")) == 1);
  CHECK(d.Log->Warnings == 1 && d.Log->Errors == 0);
  CHECK(d.Log->Last.find("dup.ctbl:2") != std::string::npos);
  CHECK(std::string(d.Table->GetName(1)) == "first");
  CHECK(std::string(d.Reader->GetErrorMessage()).empty());
  // A palette for a table that has colours is ignored with a warning.
  d.Reader->SetLookupTableFileName("/nonexistent.lut");
  CHECK(d.Read(Write("haslut.ctbl", "1 first 1 2 3 255\n")) == 1);
  CHECK(d.Log->Warnings == 2);
}

void TestNames()
{
  using R = vtkAttributedObjectTableReader;
  CHECK(R::GetFormatFromString("FreeSurfer") == R::FREESURFER);
  CHECK(R::GetFormatFromString("itk-snap") == R::ITKSNAP);
  CHECK(R::GetFormatFromString("mricron") == R::MRICRON);
  CHECK(R::GetFormatFromString("slicer") == R::SLICER);
  CHECK(R::GetFormatFromString("auto") == R::AUTO);
  CHECK(R::GetFormatFromString("csv") == -1);
  CHECK(std::string(R::GetFormatAsString(R::ITKSNAP)) == "itksnap");
  CHECK(R::GetFormatAsString(99) == nullptr);
  double a[3], b[3];
  R::GenerateColor(1, a);
  R::GenerateColor(2, b);
  CHECK(!(Near(a[0], b[0]) && Near(a[1], b[1]) && Near(a[2], b[2])));
  R::GenerateColor(-3, a); // negative labels too
  CHECK(a[0] >= 0 && a[0] <= 1 && a[1] >= 0 && a[1] <= 1 && a[2] >= 0 && a[2] <= 1);
}

/// The real AAL list and palette of Debian's mricron-data.
void TestAAL()
{
  const char* env = std::getenv("AVOL_MRICRON_TEMPLATES");
  const std::string dir = env ? env : "/usr/share/mricron/templates";
  struct stat st;
  if (::stat((dir + "/aal.nii.txt").c_str(), &st) != 0 || ::stat((dir + "/aal.nii.lut").c_str(), &st) != 0)
  {
    std::cout << "mricron-data not installed: AAL part skipped" << std::endl;
    return;
  }
  Fixture f;
  f.Reader->SetLookupTableFileName((dir + "/aal.nii.lut").c_str());
  f.Reader->SetDefaultRange(55, 255);
  CHECK(f.Read(dir + "/aal.nii.txt") == 1);
  CHECK(f.Reader->GetLastFormat() == vtkAttributedObjectTableReader::MRICRON);
  CHECK(f.Table->GetNumberOfObjects() == 116);
  CHECK(f.Table->GetLabel(0) == 1 && f.Table->GetLabel(115) == 116);
  CHECK(std::string(f.Table->GetName(1)) == "Precentral_L");
  CHECK(std::string(f.Table->GetName(2)) == "Precentral_R");
  CHECK(std::string(f.Table->GetName(116)) == "Vermis_10");
  CHECK(!f.Table->HasLabel(0));
  // The palette is planar (256 R, 256 G, 256 B): left/right pairs share a colour.
  CHECK(ColorIs(f.Table, 1, 204, 204, 204) && ColorIs(f.Table, 2, 204, 204, 204));
  CHECK(ColorIs(f.Table, 3, 203, 149, 149) && ColorIs(f.Table, 4, 203, 149, 149));
  CHECK(ColorIs(f.Table, 5, 61, 61, 203));
  // ... and it is mricron's generic palette: some AAL regions are black in it.
  CHECK(ColorIs(f.Table, 21, 0, 0, 0) && ColorIs(f.Table, 116, 0, 0, 0));
  double r[2];
  f.Table->GetRange(60, r);
  CHECK(r[0] == 55 && r[1] == 255);
  CHECK(f.Log->Errors == 0 && f.Log->Warnings == 0);
}
} // namespace

int TestAttributedObjectTableReader(int argc, char* argv[])
{
  char* t = vtkTestUtilities::GetArgOrEnvOrDefault("-T", argc, argv, "VTK_TEMP_DIR", "Testing/Temporary");
  tempDir = std::string(t) + "/TestAttributedObjectTableReader";
  delete[] t;
  ::mkdir(tempDir.c_str(), 0755);

  TestSlicer();
  TestFreeSurfer();
  TestITKSNAP();
  TestMricron();
  TestMalformed();
  TestNames();
  TestAAL();

  vtkNew<vtkAttributedObjectTableReader> r;
  std::ostringstream os;
  r->Print(os);
  CHECK(os.str().find("DefaultRange") != std::string::npos);

  if (failures)
  {
    std::cerr << failures << " check(s) failed" << std::endl;
    return EXIT_FAILURE;
  }
  return EXIT_SUCCESS;
}
