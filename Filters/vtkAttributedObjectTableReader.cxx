#include "vtkAttributedObjectTableReader.h"

#include "vtkAttributedObjectTable.h"
#include "vtkMath.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <string>
#include <vector>

#include <sys/stat.h>

vtkStandardNewMacro(vtkAttributedObjectTableReader);

namespace
{
/// One entry of a label table as read, before it goes into a vtkAttributedObjectTable.
struct Parsed
{
  vtkIdType Label = 0;
  std::string Name;
  double Rgb[3] = { 1, 1, 1 };
  bool HasColor = true;
  double Opacity = 1;
  bool Visible = true;
  int Line = 0;
};

/// A line of the file that is neither blank nor a comment.
struct DataLine
{
  int Number;
  std::string Text;
};

std::string ToLower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

std::string Trim(const std::string& s)
{
  const auto b = s.find_first_not_of(" \t\r\n\f\v");
  if (b == std::string::npos)
  {
    return std::string();
  }
  const auto e = s.find_last_not_of(" \t\r\n\f\v");
  return s.substr(b, e - b + 1);
}

std::vector<std::string> Split(const std::string& s)
{
  std::vector<std::string> out;
  std::istringstream in(s);
  std::string t;
  while (in >> t)
  {
    out.push_back(t);
  }
  return out;
}

bool ParseInteger(const std::string& s, long long& v)
{
  if (s.empty())
  {
    return false;
  }
  errno = 0;
  char* end = nullptr;
  v = std::strtoll(s.c_str(), &end, 10);
  return errno == 0 && end && *end == '\0';
}

bool ParseReal(const std::string& s, double& v)
{
  if (s.empty())
  {
    return false;
  }
  errno = 0;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return errno == 0 && end && *end == '\0' && std::isfinite(v);
}

std::string BaseName(const std::string& path)
{
  const auto slash = path.find_last_of("/\\");
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string Extension(const std::string& path)
{
  const std::string base = BaseName(path);
  const auto dot = base.find_last_of('.');
  return dot == std::string::npos ? std::string() : ToLower(base.substr(dot));
}

/// Label tables and palettes are small: a bigger file is not one (and /dev/zero ends here).
constexpr std::size_t kMaxFileSize = std::size_t(64) << 20;

/// The file's bytes, or false (with a message) if it cannot be read.
bool Slurp(const std::string& path, std::string& bytes, std::string& err)
{
  // A directory opens as a file and fails on the first read.
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && (st.st_mode & S_IFMT) == S_IFDIR)
  {
    err = path + " is a directory";
    return false;
  }
  // libstdc++'s filebuf throws std::ios_base::failure from a failed read(2) (EIO, EISDIR) even
  // when the stream's exceptions are off; that, and running out of memory, is a read error.
  try
  {
    std::ifstream in(path, std::ios::binary);
    if (!in)
    {
      err = "cannot open " + path;
      return false;
    }
    bytes.clear();
    char chunk[65536];
    while (in)
    {
      in.read(chunk, sizeof(chunk));
      bytes.append(chunk, static_cast<std::size_t>(in.gcount()));
      if (bytes.size() > kMaxFileSize)
      {
        err = path + " is larger than " + std::to_string(kMaxFileSize >> 20) +
          " MiB, too large for a label table or palette";
        bytes.clear();
        return false;
      }
    }
    if (in.bad())
    {
      err = "error while reading " + path;
      return false;
    }
  }
  catch (const std::exception& e)
  {
    err = "error while reading " + path + " (" + e.what() + ")";
    bytes.clear();
    return false;
  }
  return true;
}

/// Splits a text file into lines (LF or CRLF), drops a UTF-8 byte-order mark.
std::vector<std::string> Lines(const std::string& bytes)
{
  std::vector<std::string> lines;
  std::size_t start = bytes.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  while (start <= bytes.size())
  {
    std::size_t end = bytes.find('\n', start);
    if (end == std::string::npos)
    {
      end = bytes.size();
    }
    std::string line = bytes.substr(start, end - start);
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    lines.push_back(line);
    start = end + 1;
  }
  return lines;
}

bool IsComment(const std::string& trimmed)
{
  return !trimmed.empty() && trimmed[0] == '#';
}

/// "file:line: " for messages.
std::string Where(const std::string& file, int line)
{
  return file + ":" + std::to_string(line) + ": ";
}

std::string Quote(const std::string& text)
{
  std::string t = Trim(text);
  if (t.size() > 80)
  {
    t = t.substr(0, 77) + "...";
  }
  return "\"" + t + "\"";
}

const char* Expected(int format)
{
  switch (format)
  {
    case vtkAttributedObjectTableReader::SLICER:
      return "'label name R G B A' (3D Slicer colour table, values 0-255)";
    case vtkAttributedObjectTableReader::FREESURFER:
      return "'label name R G B A [tissue-type]' (FreeSurfer colour LUT, values 0-255)";
    case vtkAttributedObjectTableReader::ITKSNAP:
      return "'IDX R G B A VIS MSH \"LABEL\"' (ITK-SNAP label description, R G B 0-255, A 0-1, "
             "VIS and MSH 0 or 1)";
    case vtkAttributedObjectTableReader::MRICRON:
      return "'index name [code]' (mricron label list)";
    default:
      return "a label table entry";
  }
}

bool LabelOf(const std::string& token, vtkIdType& label)
{
  long long v;
  if (!ParseInteger(token, v) || v < VTK_ID_MIN || v > VTK_ID_MAX)
  {
    return false;
  }
  label = vtkIdType(v);
  return true;
}

bool Byte(const std::string& token, double& value)
{
  long long v;
  if (!ParseInteger(token, v) || v < 0 || v > 255)
  {
    return false;
  }
  value = double(v);
  return true;
}

/// Parses one data line of a Slicer or FreeSurfer table (they share the layout).
bool ParseSlicerLike(int format, const DataLine& l, const std::string& file, Parsed& p, std::string& err)
{
  const std::vector<std::string> f = Split(l.Text);
  const bool fs = format == vtkAttributedObjectTableReader::FREESURFER;
  const std::size_t n = f.size();
  if (n != 6 && !(fs && n == 7))
  {
    err = Where(file, l.Number) + "expected " + Expected(format) + ", found " + std::to_string(n) +
      " field" + (n == 1 ? "" : "s") + " in " + Quote(l.Text);
    return false;
  }
  if (!LabelOf(f[0], p.Label))
  {
    err = Where(file, l.Number) + "the label \"" + f[0] + "\" is not an integer (expected " +
      Expected(format) + ")";
    return false;
  }
  p.Name = f[1];
  double rgba[4];
  static const char* const what[4] = { "red", "green", "blue", "alpha" };
  for (int k = 0; k < 4; ++k)
  {
    if (!Byte(f[2 + k], rgba[k]))
    {
      err = Where(file, l.Number) + "the " + what[k] + " value \"" + f[2 + k] +
        "\" is not an integer in 0..255 (expected " + Expected(format) + ")";
      return false;
    }
  }
  long long tissue;
  if (n == 7 && !ParseInteger(f[6], tissue))
  {
    err = Where(file, l.Number) + "the tissue type \"" + f[6] + "\" is not an integer (expected " +
      Expected(format) + ")";
    return false;
  }
  for (int k = 0; k < 3; ++k)
  {
    p.Rgb[k] = rgba[k] / 255.0;
  }
  // FreeSurfer's fourth number is a transparency: colortab.c sets alpha = 255 - A.
  p.Opacity = fs ? (255.0 - rgba[3]) / 255.0 : rgba[3] / 255.0;
  p.Line = l.Number;
  return true;
}

bool ParseITKSNAP(const DataLine& l, const std::string& file, Parsed& p, std::string& err)
{
  const int format = vtkAttributedObjectTableReader::ITKSNAP;
  const std::string& t = l.Text;
  const auto q0 = t.find('"');
  const auto q1 = q0 == std::string::npos ? q0 : t.find('"', q0 + 1);
  if (q0 == std::string::npos || q1 == std::string::npos)
  {
    err = Where(file, l.Number) + (q0 == std::string::npos ? "the quoted label name is missing"
                                                             : "the label name has no closing quote") +
      " (expected " + Expected(format) + ") in " + Quote(t);
    return false;
  }
  if (!Trim(t.substr(q1 + 1)).empty())
  {
    err = Where(file, l.Number) + "unexpected text after the label name (expected " +
      Expected(format) + ") in " + Quote(t);
    return false;
  }
  const std::vector<std::string> f = Split(t.substr(0, q0));
  if (f.size() != 7)
  {
    err = Where(file, l.Number) + "expected " + Expected(format) + ", found " +
      std::to_string(f.size()) + " numbers before the name in " + Quote(t);
    return false;
  }
  if (!LabelOf(f[0], p.Label))
  {
    err = Where(file, l.Number) + "the label \"" + f[0] + "\" is not an integer (expected " +
      Expected(format) + ")";
    return false;
  }
  static const char* const what[3] = { "red", "green", "blue" };
  for (int k = 0; k < 3; ++k)
  {
    double v;
    if (!Byte(f[1 + k], v))
    {
      err = Where(file, l.Number) + "the " + what[k] + " value \"" + f[1 + k] +
        "\" is not an integer in 0..255 (expected " + Expected(format) + ")";
      return false;
    }
    p.Rgb[k] = v / 255.0;
  }
  double a;
  if (!ParseReal(f[4], a) || a < 0 || a > 1)
  {
    err = Where(file, l.Number) + "the alpha value \"" + f[4] + "\" is not a number in [0, 1] (expected " +
      Expected(format) + ")";
    return false;
  }
  long long vis, msh;
  if (!ParseInteger(f[5], vis) || (vis != 0 && vis != 1) || !ParseInteger(f[6], msh) ||
    (msh != 0 && msh != 1))
  {
    err = Where(file, l.Number) + "the visibility flags \"" + f[5] + " " + f[6] +
      "\" are not 0 or 1 (expected " + Expected(format) + ")";
    return false;
  }
  p.Opacity = a;
  p.Visible = vis == 1;
  p.Name = t.substr(q0 + 1, q1 - q0 - 1);
  p.Line = l.Number;
  return true;
}

bool ParseMricron(const DataLine& l, const std::string& file, Parsed& p, std::string& err)
{
  const int format = vtkAttributedObjectTableReader::MRICRON;
  const std::vector<std::string> f = Split(l.Text);
  if (f.size() != 2 && f.size() != 3)
  {
    err = Where(file, l.Number) + "expected " + Expected(format) + ", found " +
      std::to_string(f.size()) + " field" + (f.size() == 1 ? "" : "s") + " in " + Quote(l.Text);
    return false;
  }
  if (!LabelOf(f[0], p.Label))
  {
    err = Where(file, l.Number) + "the index \"" + f[0] + "\" is not an integer (expected " +
      Expected(format) + ")";
    return false;
  }
  long long code;
  if (f.size() == 3 && !ParseInteger(f[2], code))
  {
    err = Where(file, l.Number) + "the code \"" + f[2] + "\" is not an integer (expected " +
      Expected(format) + ")";
    return false;
  }
  p.Name = f[1];
  p.HasColor = false;
  p.Line = l.Number;
  return true;
}

/// mricron's palette: 256 colours (see the class documentation for the layouts accepted).
bool ReadPalette(const std::string& path, std::vector<double>& rgb, std::string& err)
{
  std::string bytes;
  if (!Slurp(path, bytes, err))
  {
    err = "cannot read the palette: " + err;
    return false;
  }
  rgb.assign(3 * 256, 0.0);
  auto planar = [&](std::size_t offset) {
    for (int i = 0; i < 256; ++i)
    {
      for (int k = 0; k < 3; ++k)
      {
        rgb[3 * i + k] = static_cast<unsigned char>(bytes[offset + 256 * k + i]) / 255.0;
      }
    }
    return true;
  };
  if (bytes.size() == 768)
  {
    return planar(0);
  }
  if (bytes.size() == 800 && bytes.compare(0, 4, "ICOL") == 0)
  {
    return planar(32);
  }
  const bool binary = std::any_of(bytes.begin(), bytes.end(), [](char ch) {
    const unsigned char c = static_cast<unsigned char>(ch);
    return (c < 0x20 && c != '\t' && c != '\r' && c != '\n') || c >= 0x7f;
  });
  if (binary)
  {
    err = path + " is not a mricron palette: a binary palette has 768 bytes (256 red, 256 green, "
                 "256 blue), this file has " + std::to_string(bytes.size());
    return false;
  }
  // Text palettes: `S index R G B` (after a `*` header), `index R G B`, or `R G B`.
  const std::vector<std::string> lines = Lines(bytes);
  int entries = 0;
  for (std::size_t i = 0; i < lines.size(); ++i)
  {
    const std::string t = Trim(lines[i]);
    if (t.empty() || t[0] == '*' || t[0] == '#')
    {
      continue;
    }
    std::vector<std::string> f = Split(t);
    if (f.size() == 5 && !f[0].empty() && std::isalpha(static_cast<unsigned char>(f[0][0])))
    {
      f.erase(f.begin());
    }
    long long v[4];
    bool ok = f.size() == 3 || f.size() == 4;
    for (std::size_t k = 0; ok && k < f.size(); ++k)
    {
      ok = ParseInteger(f[k], v[k]) && v[k] >= 0 && v[k] <= 255;
    }
    if (!ok)
    {
      err = Where(path, int(i) + 1) + "expected a palette entry 'R G B', 'index R G B' or "
                                      "'S index R G B' (0-255), found " + Quote(t);
      return false;
    }
    const long long index = f.size() == 4 ? v[0] : entries;
    const long long* c = f.size() == 4 ? v + 1 : v;
    if (index > 255)
    {
      err = Where(path, int(i) + 1) + "palette index " + std::to_string(index) + " beyond 255";
      return false;
    }
    for (int k = 0; k < 3; ++k)
    {
      rgb[3 * index + k] = c[k] / 255.0;
    }
    ++entries;
  }
  if (entries == 0)
  {
    err = path + " is not a mricron palette (no entries)";
    return false;
  }
  return true;
}

/// The format of a table from its header comments, name and entries; AUTO if undecided.
int Detect(const std::vector<std::string>& lines, const std::vector<DataLine>& data,
  const std::string& file, std::string& why)
{
  using R = vtkAttributedObjectTableReader;
  for (const std::string& raw : lines)
  {
    const std::string t = Trim(raw);
    if (!IsComment(t))
    {
      continue;
    }
    const std::string c = ToLower(t);
    if (c.find("color table file") != std::string::npos)
    {
      why = "its '# Color table file' header";
      return R::SLICER;
    }
    if (c.find("itk-snap") != std::string::npos ||
      c.find("itksnap") != std::string::npos)
    {
      why = "its ITK-SNAP header";
      return R::ITKSNAP;
    }
    if (c.find("freesurfer") != std::string::npos)
    {
      why = "its FreeSurfer header";
      return R::FREESURFER;
    }
  }
  const std::string base = ToLower(BaseName(file));
  if (Extension(file) == ".ctbl")
  {
    why = "its .ctbl extension";
    return R::SLICER;
  }
  if (base.find("freesurfer") != std::string::npos)
  {
    why = "its name";
    return R::FREESURFER;
  }
  if (data.empty())
  {
    return R::AUTO;
  }
  const std::string& first = data.front().Text;
  const std::vector<std::string> f = Split(first);
  if (first.find('"') != std::string::npos && f.size() >= 8)
  {
    why = "its quoted names";
    return R::ITKSNAP;
  }
  if (f.size() == 2 || f.size() == 3)
  {
    why = "its 'index name [code]' entries";
    return R::MRICRON;
  }
  if (f.size() == 7)
  {
    why = "its 7-field entries";
    return R::FREESURFER;
  }
  if (f.size() == 6)
  {
    // Slicer's and FreeSurfer's layouts are the same; their alphas mean the opposite. An
    // all-zero fourth column is FreeSurfer's "opaque" (in Slicer's reading: all invisible).
    bool allZero = true;
    for (const DataLine& l : data)
    {
      const std::vector<std::string> g = Split(l.Text);
      if (g.size() == 6 && g[5] != "0")
      {
        allZero = false;
        break;
      }
    }
    why = allZero ? "its entries, whose alpha is 0 everywhere (FreeSurfer: opaque)"
                  : "its 'label name R G B A' entries with non-zero alphas";
    return allZero ? R::FREESURFER : R::SLICER;
  }
  return R::AUTO;
}
} // namespace

vtkAttributedObjectTableReader::vtkAttributedObjectTableReader()
{
  this->DefaultRange[0] = -VTK_DOUBLE_MAX;
  this->DefaultRange[1] = VTK_DOUBLE_MAX;
}

vtkAttributedObjectTableReader::~vtkAttributedObjectTableReader()
{
  this->SetFileName(nullptr);
  this->SetLookupTableFileName(nullptr);
}

const char* vtkAttributedObjectTableReader::GetFormatAsString(int format)
{
  switch (format)
  {
    case AUTO:
      return "auto";
    case SLICER:
      return "slicer";
    case FREESURFER:
      return "freesurfer";
    case ITKSNAP:
      return "itksnap";
    case MRICRON:
      return "mricron";
    default:
      return nullptr;
  }
}

int vtkAttributedObjectTableReader::GetFormatFromString(const char* name)
{
  if (!name)
  {
    return -1;
  }
  const std::string n = ToLower(name);
  for (int f = AUTO; f <= MRICRON; ++f)
  {
    if (n == GetFormatAsString(f))
    {
      return f;
    }
  }
  if (n == "itk-snap" || n == "ctbl")
  {
    return n == "ctbl" ? SLICER : ITKSNAP;
  }
  return -1;
}

void vtkAttributedObjectTableReader::GenerateColor(vtkIdType label, double rgb[3])
{
  double hue = std::fmod(double(label) * 0.618033988749895, 1.0);
  if (hue < 0)
  {
    hue += 1.0;
  }
  vtkMath::HSVToRGB(hue, 0.55, 0.95, rgb, rgb + 1, rgb + 2);
}

void vtkAttributedObjectTableReader::Fail(const std::string& message)
{
  this->ErrorMessage = message;
  vtkErrorMacro(<< message);
}

int vtkAttributedObjectTableReader::Read(vtkAttributedObjectTable* table)
{
  this->ErrorMessage.clear();
  // Running out of memory (a huge file) is an error of this Read, not of the program; the
  // table is only replaced at the end, so it is then unchanged.
  try
  {
    return this->ReadTable(table);
  }
  catch (const std::bad_alloc&)
  {
    this->Fail("Out of memory while reading the label table " +
      std::string(this->FileName ? this->FileName : "") + ".");
    return 0;
  }
}

int vtkAttributedObjectTableReader::ReadTable(vtkAttributedObjectTable* table)
{
  if (!table)
  {
    this->Fail("Read needs a vtkAttributedObjectTable to fill.");
    return 0;
  }
  if (!this->FileName || !*this->FileName)
  {
    this->Fail("No label table file name (SetFileName).");
    return 0;
  }
  if (!(this->DefaultRange[0] <= this->DefaultRange[1]))
  {
    std::ostringstream m;
    m << "The default range [" << this->DefaultRange[0] << ", " << this->DefaultRange[1]
      << "] is empty (lower bound above upper bound).";
    this->Fail(m.str());
    return 0;
  }
  const std::string file = this->FileName;
  std::string bytes, err;
  if (!Slurp(file, bytes, err))
  {
    this->Fail("Cannot read the label table: " + err + ".");
    return 0;
  }
  if (bytes.find('\0') != std::string::npos)
  {
    this->Fail(file + " is a binary file, not a label table" +
      std::string(Extension(file) == ".lut" ? " (a mricron palette goes to SetLookupTableFileName)" : "") +
      ".");
    return 0;
  }
  const std::vector<std::string> lines = Lines(bytes);
  std::vector<DataLine> data;
  for (std::size_t i = 0; i < lines.size(); ++i)
  {
    const std::string t = Trim(lines[i]);
    if (!t.empty() && !IsComment(t))
    {
      data.push_back(DataLine{ int(i) + 1, t });
    }
  }
  for (const std::string& raw : lines)
  {
    const std::string t = ToLower(Trim(raw));
    if (IsComment(t) && t.find("color procedural file") != std::string::npos)
    {
      this->Fail(file + " is a 3D Slicer procedural (continuous) colour map, not a label table.");
      return 0;
    }
  }

  int format = this->Format;
  if (format == AUTO)
  {
    std::string why;
    format = Detect(lines, data, file, why);
    if (format == AUTO)
    {
      this->Fail("Cannot tell the format of the label table " + file +
        (data.empty() ? std::string(" (it has no entries)")
                      : " from its first entry " + Quote(data.front().Text)) +
        "; set it with SetFormat (slicer, freesurfer, itksnap or mricron).");
      return 0;
    }
    vtkDebugMacro(<< file << " read as " << GetFormatAsString(format) << " because of " << why);
  }
  if (data.empty())
  {
    this->Fail("The label table " + file + " has no entries.");
    return 0;
  }

  std::vector<Parsed> entries;
  entries.reserve(data.size());
  std::map<vtkIdType, int> firstLine;
  for (const DataLine& l : data)
  {
    Parsed p;
    bool ok = false;
    switch (format)
    {
      case SLICER:
      case FREESURFER:
        ok = ParseSlicerLike(format, l, file, p, err);
        break;
      case ITKSNAP:
        ok = ParseITKSNAP(l, file, p, err);
        break;
      default:
        ok = ParseMricron(l, file, p, err);
        break;
    }
    if (!ok)
    {
      this->Fail(err + ".");
      return 0;
    }
    const auto seen = firstLine.find(p.Label);
    if (seen != firstLine.end())
    {
      vtkWarningMacro(<< Where(file, l.Number) << "label " << p.Label << " was already given on line "
                      << seen->second << "; the first entry is used.");
      continue;
    }
    firstLine[p.Label] = l.Number;
    entries.push_back(p);
  }

  std::vector<double> palette;
  if (this->LookupTableFileName && *this->LookupTableFileName)
  {
    if (format != MRICRON)
    {
      vtkWarningMacro(<< "The palette " << this->LookupTableFileName << " is ignored: the "
                      << GetFormatAsString(format) << " table " << file << " has its own colours.");
    }
    else if (!ReadPalette(this->LookupTableFileName, palette, err))
    {
      this->Fail(err + ".");
      return 0;
    }
  }

  // Build the new contents apart, so that a failure leaves the caller's table untouched.
  vtkNew<vtkAttributedObjectTable> result;
  for (Parsed& p : entries)
  {
    if (!p.HasColor)
    {
      if (!palette.empty() && p.Label >= 0 && p.Label <= 255)
      {
        std::copy(palette.begin() + 3 * p.Label, palette.begin() + 3 * p.Label + 3, p.Rgb);
      }
      else
      {
        GenerateColor(p.Label, p.Rgb);
      }
    }
    if (result->SetObject(p.Label, p.Name.c_str(), this->DefaultRange[0], this->DefaultRange[1],
          p.Rgb[0], p.Rgb[1], p.Rgb[2]) < 0)
    {
      this->Fail(Where(file, p.Line) + "the object of label " + std::to_string(p.Label) +
        " could not be set.");
      return 0;
    }
    result->SetOpacity(p.Label, p.Opacity);
    result->SetVisibility(p.Label, p.Visible);
    if (this->Manual)
    {
      result->SetManual(p.Label, true);
    }
  }
  table->DeepCopy(result);
  this->LastFormat = format;
  this->NumberOfObjectsRead = int(entries.size());
  return 1;
}

void vtkAttributedObjectTableReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Format: " << GetFormatAsString(this->Format) << "\n";
  os << indent << "LastFormat: " << GetFormatAsString(this->LastFormat) << "\n";
  os << indent << "LookupTableFileName: "
     << (this->LookupTableFileName ? this->LookupTableFileName : "(none)") << "\n";
  os << indent << "DefaultRange: " << this->DefaultRange[0] << " " << this->DefaultRange[1] << "\n";
  os << indent << "Manual: " << this->Manual << "\n";
  os << indent << "NumberOfObjectsRead: " << this->NumberOfObjectsRead << "\n";
}
