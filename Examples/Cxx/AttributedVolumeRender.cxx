// attributedvolume-render: renders a labelled volume (a gray-value image and its label map)
// with vtkAttributedVolumeMapper to a PNG, headless (RenderToImage: no display, no OpenGL).
//
//   attributedvolume-render --gray ch2.nii.gz --labels aal.nii.gz --table aal.nii.txt
//     --range 0:35:255 --default-range 55:255 --view left --output head.png
//
// Run with --help for every option. Errors are reported on one line of stderr and end the
// program with an exit code telling their kind (see kHelp, "Exit codes").
#include "vtkAttributedObjectTable.h"
#include "vtkAttributedObjectTableReader.h"
#include "vtkAttributedVolumeMapper.h"

#include "vtkCamera.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkFloatArray.h"
#include "vtkImageData.h"
#include "vtkImageReader2.h"
#include "vtkIntArray.h"
#include "vtkMath.h"
#include "vtkMatrix3x3.h"
#include "vtkMatrix4x4.h"
#include "vtkMetaImageReader.h"
#include "vtkNIFTIImageHeader.h"
#include "vtkNIFTIImageReader.h"
#include "vtkNew.h"
#include "vtkNrrdReader.h"
#include "vtkObjectFactory.h"
#include "vtkOutputWindow.h"
#include "vtkPNGWriter.h"
#include "vtkPointData.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkTimerLog.h"
#include "vtkUnsignedCharArray.h"
#include "vtkVolume.h"
#include "vtkXMLImageDataReader.h"
#include "vtkXMLImageDataWriter.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <set>
#include <stdexcept>
#include <string>
#include <sys/stat.h>
#include <unistd.h>
#include <vector>

namespace
{
// ---------------------------------------------------------------------------------------------
// Exit codes: one per kind of failure, so scripts can tell them apart.
enum ExitCode
{
  EXIT_OK = 0,
  EXIT_RENDER = 1,        // the mapper could not render (message from the mapper)
  EXIT_USAGE = 2,         // unknown option, missing or bad option value
  EXIT_MISSING_FILE = 3,  // an input file does not exist
  EXIT_BAD_FORMAT = 4,    // an input cannot be read (format, content, malformed table)
  EXIT_GRID_MISMATCH = 5, // gray volume and label map are not on the same grid
  EXIT_UNKNOWN_LABEL = 6, // --range/--hide/--show name a label neither in the table nor the map
  EXIT_WRITE = 7          // an output cannot be written
};

struct CliError : std::runtime_error
{
  CliError(int code, const std::string& what)
    : std::runtime_error(what)
    , Code(code)
  {
  }
  int Code;
};

const char* const kHelp = R"(attributedvolume-render: render a labelled volume with subvoxel object boundaries
(Tiede, Schiemann, Hoehne: High Quality Rendering of Attributed Volume Data), headless.

Usage:
  attributedvolume-render --gray FILE [--labels FILE] [--table FILE] [options] --output FILE.png

Input
  --gray FILE            The gray-value volume: NIfTI (.nii, .nii.gz, .hdr/.img), NRRD (.nrrd,
                         .nhdr), MetaImage (.mha, .mhd) or VTK XML image (.vti). A NIfTI sform or
                         qform becomes the volume's placement in the world (see --nifti-transform);
                         NIfTI scl_slope/scl_inter are applied to the gray values.
  --labels FILE          The label map (same formats, integer labels, same grid as --gray). May be
                         left out when the --gray .vti file holds the label array itself.
  --gray-array NAME      Gray array of a .vti file (default: its active scalars).
  --label-array NAME     Label array of a .vti file (default "Labels"; else its active scalars).
  --nifti-transform auto|sform|qform|none
                         NIfTI matrix used as the volume's user matrix (default auto: the sform
                         if its code is set, else the qform, else none).
  --world ras|lps        Orientation of the world frame for the named views (default ras, the
                         NIfTI frame; use lps for NRRD/MetaImage/DICOM-derived data in LPS).
  --force-grid           Accept a label map whose spacing, origin, direction or NIfTI transform
                         differ from the gray volume's (a warning instead of an error). Equal
                         dimensions are always required.

Objects (label -> name, colour, intensity range)
  --table FILE           Label table: 3D Slicer colour table (.ctbl/.txt), FreeSurfer
                         FreeSurferColorLUT.txt, ITK-SNAP label description, or mricron label
                         list (.txt). Without a table every nonzero label of the label map is an
                         object, named "label N", with a generated colour.
  --table-format auto|slicer|freesurfer|itksnap|mricron
                         Format of --table (default auto: detected from content and name).
  --lut FILE             mricron palette (.lut, 768 bytes) for a mricron --table.
  --default-range LOWER:UPPER
                         Intensity range of every object without its own --range (default: any
                         gray value, i.e. objects are classified by their labels alone).
  --range LABEL:LOWER:UPPER
                         Intensity range of one label (repeatable). Makes the label a threshold
                         object; a label present in the map but not in the table is added.
  --manual               Classify the table's objects by their label indicators (manual
                         segmentation, paper section 2.5) instead of by gray values; objects
                         named by --range stay threshold objects.
  --hide LABEL           Do not draw this label (repeatable).
  --show LABEL           Draw this label even if the table hides it or it is label 0
                         (repeatable). Label 0, the background of most label maps, is not drawn
                         unless named by --show or --range.
  --list-objects         Print the objects (after --range/--hide/--show) and exit.

View
  --size WxH             Image size in pixels (default 512x512).
  --view NAME            anterior|posterior|left|right|superior|inferior (default anterior):
                         the camera looks at the volume's centre from that side, the whole volume
                         in view.
  --azimuth DEG          Turn the camera about the view-up axis (after --view or --camera-*).
  --elevation DEG        Turn the camera up/down about the focal point.
  --zoom FACTOR          Magnify (> 1) or shrink (< 1) the view.
  --camera-position X,Y,Z  --focal-point X,Y,Z  [--view-up X,Y,Z]
                         An explicit camera in world coordinates instead of --view (view-up
                         default 0,0,1).
  --view-angle DEG       Perspective view angle (default 30).
  --parallel-scale S     Parallel projection; S is half the image height in world units.
  --parallel             Parallel projection with the whole volume in view.
  --background R,G,B     Background colour, 0..1 each (default 0,0,0).
  --transparent          Write RGBA with a transparent background instead.

Quality (every setting of vtkAttributedVolumeMapper)
  --mode reclassify|dda|nearest
                         reclassify: subvoxel attribute reclassification (the paper, default);
                         dda: classical voxel DDA with nearest labels (discrete scan conversion);
                         nearest: point sampling of the nearest label.
  --interpolation trilinear|bspline
                         Reconstruction of the gray values (default trilinear).
  --locator none|linear|bisection|illinois
                         Surface location between two samples (default bisection).
  --tolerance EPS        Surface tolerance, fraction of the gray range (> 0, default 1e-3).
  --max-steps N          Bound on the refinement steps per surface (0..200, default 30).
  --gradient analytic|central|bspline
                         Surface normal: gradient of the interpolant, central differences, or
                         the cubic B-spline gradient (default bspline).
  --sample-distance D|auto
                         Distance between ray samples in world units (default auto: the pixel
                         footprint, within [voxel/32, voxel/2]).
  --threads N            Threads (0 = all, default). The image does not depend on it.
  --reference-kernel     Use the generic reference kernel (for checking).
  --no-skipping          Turn empty-space skipping off (for measurements).

Output
  --output FILE.png      The image.
  --output-data FILE.vti The Color, Position, Normal, Label and Depth images (VTK XML image;
                         with --compare: those of the reclassified image).
  --compare              Write the classical rendering (--compare-with) on the left and the
                         reclassified one on the right: the PNG is twice as wide.
  --compare-with dda|nearest
                         The classical mode of --compare (default dda).
  --progress / --no-progress
                         Progress bar on stderr: by default shown on a terminal for renders
                         expected to take more than a second; --progress always shows it.
  --verbose              Print the objects, timings, statistics and VTK's own messages.
  --quiet                Print nothing on success.
  --help                 This text.

Exit codes
  0 success; 1 rendering failed; 2 bad usage (unknown option, bad value); 3 an input file does
  not exist; 4 an input cannot be read (format, content, malformed table line); 5 gray volume
  and label map on different grids; 6 --range/--hide/--show name a label that is neither in the
  table nor in the label map; 7 an output cannot be written.

Example (mricron-data's Colin27 head with the AAL atlas; skin = label 0 above 35):
  attributedvolume-render --gray /usr/share/mricron/templates/ch2.nii.gz \
    --labels /usr/share/mricron/templates/aal.nii.gz \
    --table /usr/share/mricron/templates/aal.nii.txt \
    --range 0:35:255 --default-range 55:255 --view left --output head.png
)";

// ---------------------------------------------------------------------------------------------
// VTK's messages: kept off the terminal (unless --verbose), the last error kept for ours.
class CliOutputWindow : public vtkOutputWindow
{
public:
  static CliOutputWindow* New();
  vtkTypeMacro(CliOutputWindow, vtkOutputWindow);
  void DisplayText(const char* text) override { this->Show(text); }
  void DisplayErrorText(const char* text) override
  {
    this->LastError = Strip(text);
    this->Show(text);
  }
  void DisplayWarningText(const char* text) override { this->Show(text); }
  void DisplayGenericWarningText(const char* text) override { this->Show(text); }
  void DisplayDebugText(const char* text) override { this->Show(text); }

  bool Verbose = false;
  std::string LastError;

  /// "ERROR: In file, line N\nvtkClass (0x...): message\n" -> "message".
  static std::string Strip(const char* text)
  {
    std::string s = text ? text : "";
    const auto p = s.find("): ");
    if (p != std::string::npos)
    {
      s = s.substr(p + 3);
    }
    while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back())))
    {
      s.pop_back();
    }
    return s;
  }

private:
  void Show(const char* text)
  {
    if (this->Verbose && text)
    {
      std::fprintf(stderr, "%s", text);
    }
  }
};
vtkStandardNewMacro(CliOutputWindow);

CliOutputWindow* Messages()
{
  static vtkSmartPointer<CliOutputWindow> w;
  if (!w)
  {
    w = vtkSmartPointer<CliOutputWindow>::New();
    vtkOutputWindow::SetInstance(w);
  }
  return w;
}

std::string LastVTKError()
{
  std::string e = Messages()->LastError;
  Messages()->LastError.clear();
  return e;
}

// ---------------------------------------------------------------------------------------------
// Option values.
struct Triple
{
  double V[3] = { 0, 0, 0 };
  bool Set = false;
};

struct RangeOption
{
  vtkIdType Label;
  double Lower, Upper;
};

struct Options
{
  std::string Gray, Labels, Table, TableFormat = "auto", Lut;
  std::string GrayArray, LabelArray = "Labels";
  std::string NiftiTransform = "auto", World = "ras";
  bool ForceGrid = false;
  bool HasDefaultRange = false;
  double DefaultRange[2] = { -VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
  std::vector<RangeOption> Ranges;
  std::vector<vtkIdType> Hide, Show;
  bool Manual = false, ListObjects = false;

  int Width = 512, Height = 512;
  std::string View = "anterior";
  bool HasView = false;
  double Azimuth = 0, Elevation = 0, Zoom = 1, ViewAngle = 30;
  Triple Position, Focal, Up;
  double ParallelScale = 0;
  bool Parallel = false;
  double Background[3] = { 0, 0, 0 };
  bool Transparent = false;

  int Mode = vtkAttributedVolumeMapper::RECLASSIFY;
  bool HasMode = false;
  int Interpolation = vtkAttributedVolumeMapper::TRILINEAR;
  int Locator = vtkAttributedVolumeMapper::LOCATE_BISECTION;
  double Tolerance = 1e-3;
  int MaxSteps = 30;
  int Gradient = vtkAttributedVolumeMapper::GRADIENT_BSPLINE;
  double SampleDistance = 0; // 0: auto
  int Threads = 0;
  bool ReferenceKernel = false, NoSkipping = false;

  std::string Output, OutputData;
  bool Compare = false;
  int CompareWith = vtkAttributedVolumeMapper::VOXEL_DDA;
  int Progress = 0; // -1 never, 0 auto, 1 always
  bool Verbose = false, Quiet = false;
};

std::string Trimmed(const std::string& s)
{
  const auto b = s.find_first_not_of(" \t");
  const auto e = s.find_last_not_of(" \t");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

double ToNumber(const std::string& option, const std::string& text)
{
  const std::string t = Trimmed(text);
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(t.c_str(), &end);
  if (t.empty() || errno != 0 || !end || *end != '\0' || std::isnan(v))
  {
    throw CliError(EXIT_USAGE, option + ": \"" + text + "\" is not a number");
  }
  return v;
}

double ToFinite(const std::string& option, const std::string& text)
{
  const double v = ToNumber(option, text);
  if (!std::isfinite(v))
  {
    throw CliError(EXIT_USAGE, option + ": \"" + text + "\" is not a finite number");
  }
  return v;
}

long long ToInteger(const std::string& option, const std::string& text, long long lo, long long hi)
{
  const std::string t = Trimmed(text);
  errno = 0;
  char* end = nullptr;
  const long long v = std::strtoll(t.c_str(), &end, 10);
  if (t.empty() || errno != 0 || !end || *end != '\0')
  {
    throw CliError(EXIT_USAGE, option + ": \"" + text + "\" is not an integer");
  }
  if (v < lo || v > hi)
  {
    throw CliError(EXIT_USAGE,
      option + ": " + text + " is out of range [" + std::to_string(lo) + ", " + std::to_string(hi) + "]");
  }
  return v;
}

std::vector<std::string> SplitOn(const std::string& s, char sep)
{
  std::vector<std::string> out;
  std::size_t start = 0;
  while (true)
  {
    const auto p = s.find(sep, start);
    out.push_back(s.substr(start, p == std::string::npos ? std::string::npos : p - start));
    if (p == std::string::npos)
    {
      return out;
    }
    start = p + 1;
  }
}

Triple ToTriple(const std::string& option, const std::string& text)
{
  const std::vector<std::string> f = SplitOn(text, ',');
  if (f.size() != 3)
  {
    throw CliError(EXIT_USAGE, option + ": expected X,Y,Z, not \"" + text + "\"");
  }
  Triple t;
  for (int k = 0; k < 3; ++k)
  {
    t.V[k] = ToFinite(option, f[k]);
  }
  t.Set = true;
  return t;
}

/// A range bound; +-inf (or beyond) means "no bound" and becomes +-VTK_DOUBLE_MAX.
double ToBound(const std::string& option, const std::string& text)
{
  const double v = ToNumber(option, text);
  return std::max(-VTK_DOUBLE_MAX, std::min(VTK_DOUBLE_MAX, v));
}

int ToChoice(const std::string& option, const std::string& text,
  const std::vector<std::pair<const char*, int>>& choices)
{
  std::string list;
  for (const auto& c : choices)
  {
    if (text == c.first)
    {
      return c.second;
    }
    list += std::string(list.empty() ? "" : "|") + c.first;
  }
  throw CliError(EXIT_USAGE, option + ": \"" + text + "\" is not one of " + list);
}

std::string Lower(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& tail)
{
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

Options Parse(int argc, char* argv[])
{
  Options o;
  std::vector<std::string> args(argv + 1, argv + argc);
  for (std::size_t i = 0; i < args.size(); ++i)
  {
    std::string opt = args[i], value;
    bool inlineValue = false;
    if (opt.compare(0, 2, "--") == 0 && opt.find('=') != std::string::npos)
    {
      value = opt.substr(opt.find('=') + 1);
      opt = opt.substr(0, opt.find('='));
      inlineValue = true;
    }
    auto next = [&]() -> std::string {
      if (inlineValue)
      {
        return value;
      }
      if (i + 1 >= args.size())
      {
        throw CliError(EXIT_USAGE, opt + " needs a value (see --help)");
      }
      return args[++i];
    };
    auto flag = [&]() {
      if (inlineValue)
      {
        throw CliError(EXIT_USAGE, opt + " takes no value");
      }
    };
    if (opt == "--help" || opt == "-h")
    {
      std::fputs(kHelp, stdout);
      std::exit(EXIT_OK);
    }
    else if (opt == "--gray")
      o.Gray = next();
    else if (opt == "--labels")
      o.Labels = next();
    else if (opt == "--table")
      o.Table = next();
    else if (opt == "--table-format")
    {
      o.TableFormat = next();
      if (vtkAttributedObjectTableReader::GetFormatFromString(o.TableFormat.c_str()) < 0)
      {
        throw CliError(EXIT_USAGE,
          "--table-format: \"" + o.TableFormat + "\" is not one of auto|slicer|freesurfer|itksnap|mricron");
      }
    }
    else if (opt == "--lut")
      o.Lut = next();
    else if (opt == "--gray-array")
      o.GrayArray = next();
    else if (opt == "--label-array")
      o.LabelArray = next();
    else if (opt == "--nifti-transform")
    {
      o.NiftiTransform = next();
      ToChoice(opt, o.NiftiTransform, { { "auto", 0 }, { "sform", 1 }, { "qform", 2 }, { "none", 3 } });
    }
    else if (opt == "--world")
    {
      o.World = next();
      ToChoice(opt, o.World, { { "ras", 0 }, { "lps", 1 } });
    }
    else if (opt == "--force-grid")
      flag(), o.ForceGrid = true;
    else if (opt == "--default-range")
    {
      const std::string v = next();
      const std::vector<std::string> f = SplitOn(v, ':');
      if (f.size() != 2)
      {
        throw CliError(EXIT_USAGE, "--default-range: expected LOWER:UPPER, not \"" + v + "\"");
      }
      o.DefaultRange[0] = ToBound(opt, f[0]);
      o.DefaultRange[1] = ToBound(opt, f[1]);
      if (!(o.DefaultRange[0] <= o.DefaultRange[1]))
      {
        throw CliError(EXIT_USAGE, "--default-range: the lower bound of \"" + v + "\" is above the upper");
      }
      o.HasDefaultRange = true;
    }
    else if (opt == "--range")
    {
      const std::string v = next();
      const std::vector<std::string> f = SplitOn(v, ':');
      if (f.size() != 3)
      {
        throw CliError(EXIT_USAGE, "--range: expected LABEL:LOWER:UPPER, not \"" + v + "\"");
      }
      RangeOption r;
      r.Label = vtkIdType(ToInteger(opt, f[0], VTK_INT_MIN, VTK_INT_MAX));
      r.Lower = ToBound(opt, f[1]);
      r.Upper = ToBound(opt, f[2]);
      if (!(r.Lower <= r.Upper))
      {
        throw CliError(EXIT_USAGE, "--range: the lower bound of \"" + v + "\" is above the upper");
      }
      o.Ranges.push_back(r);
    }
    else if (opt == "--hide")
      o.Hide.push_back(vtkIdType(ToInteger(opt, next(), VTK_INT_MIN, VTK_INT_MAX)));
    else if (opt == "--show")
      o.Show.push_back(vtkIdType(ToInteger(opt, next(), VTK_INT_MIN, VTK_INT_MAX)));
    else if (opt == "--manual")
      flag(), o.Manual = true;
    else if (opt == "--list-objects")
      flag(), o.ListObjects = true;
    else if (opt == "--size")
    {
      const std::string v = next();
      const auto x = v.find_first_of("xX");
      if (x == std::string::npos)
      {
        throw CliError(EXIT_USAGE, "--size: expected WxH (e.g. 512x512), not \"" + v + "\"");
      }
      o.Width = int(ToInteger(opt, v.substr(0, x), 1, 16384));
      o.Height = int(ToInteger(opt, v.substr(x + 1), 1, 16384));
    }
    else if (opt == "--view")
    {
      o.View = next();
      ToChoice(opt, o.View,
        { { "anterior", 0 }, { "posterior", 1 }, { "left", 2 }, { "right", 3 }, { "superior", 4 },
          { "inferior", 5 } });
      o.HasView = true;
    }
    else if (opt == "--azimuth")
      o.Azimuth = ToFinite(opt, next());
    else if (opt == "--elevation")
      o.Elevation = ToFinite(opt, next());
    else if (opt == "--zoom")
    {
      o.Zoom = ToFinite(opt, next());
      if (!(o.Zoom > 0))
      {
        throw CliError(EXIT_USAGE, "--zoom: the factor must be > 0");
      }
    }
    else if (opt == "--camera-position")
      o.Position = ToTriple(opt, next());
    else if (opt == "--focal-point")
      o.Focal = ToTriple(opt, next());
    else if (opt == "--view-up")
      o.Up = ToTriple(opt, next());
    else if (opt == "--view-angle")
    {
      o.ViewAngle = ToFinite(opt, next());
      if (!(o.ViewAngle > 0 && o.ViewAngle < 180))
      {
        throw CliError(EXIT_USAGE, "--view-angle: the angle must be in (0, 180) degrees");
      }
    }
    else if (opt == "--parallel-scale")
    {
      o.ParallelScale = ToFinite(opt, next());
      if (!(o.ParallelScale > 0))
      {
        throw CliError(EXIT_USAGE, "--parallel-scale: the scale must be > 0");
      }
      o.Parallel = true;
    }
    else if (opt == "--parallel")
      flag(), o.Parallel = true;
    else if (opt == "--background")
    {
      const Triple t = ToTriple(opt, next());
      for (int k = 0; k < 3; ++k)
      {
        if (t.V[k] < 0 || t.V[k] > 1)
        {
          throw CliError(EXIT_USAGE, "--background: components must be in [0, 1]");
        }
        o.Background[k] = t.V[k];
      }
    }
    else if (opt == "--transparent")
      flag(), o.Transparent = true;
    else if (opt == "--mode")
    {
      o.Mode = ToChoice(opt, next(),
        { { "reclassify", vtkAttributedVolumeMapper::RECLASSIFY },
          { "dda", vtkAttributedVolumeMapper::VOXEL_DDA },
          { "nearest", vtkAttributedVolumeMapper::POINT_NEAREST } });
      o.HasMode = true;
    }
    else if (opt == "--interpolation")
      o.Interpolation = ToChoice(opt, next(),
        { { "trilinear", vtkAttributedVolumeMapper::TRILINEAR },
          { "bspline", vtkAttributedVolumeMapper::CUBIC_BSPLINE } });
    else if (opt == "--locator")
      o.Locator = ToChoice(opt, next(),
        { { "none", vtkAttributedVolumeMapper::LOCATE_NONE },
          { "linear", vtkAttributedVolumeMapper::LOCATE_LINEAR },
          { "bisection", vtkAttributedVolumeMapper::LOCATE_BISECTION },
          { "illinois", vtkAttributedVolumeMapper::LOCATE_ILLINOIS } });
    else if (opt == "--tolerance")
    {
      o.Tolerance = ToFinite(opt, next());
      if (!(o.Tolerance > 0))
      {
        throw CliError(EXIT_USAGE, "--tolerance: must be > 0");
      }
    }
    else if (opt == "--max-steps")
      o.MaxSteps = int(ToInteger(opt, next(), 0, 200));
    else if (opt == "--gradient")
      o.Gradient = ToChoice(opt, next(),
        { { "analytic", vtkAttributedVolumeMapper::GRADIENT_ANALYTIC },
          { "central", vtkAttributedVolumeMapper::GRADIENT_CENTRAL_DIFFERENCES },
          { "bspline", vtkAttributedVolumeMapper::GRADIENT_BSPLINE } });
    else if (opt == "--sample-distance")
    {
      const std::string v = next();
      if (v != "auto")
      {
        o.SampleDistance = ToFinite(opt, v);
        if (!(o.SampleDistance > 0))
        {
          throw CliError(EXIT_USAGE, "--sample-distance: must be > 0 (or auto)");
        }
      }
    }
    else if (opt == "--threads")
      o.Threads = int(ToInteger(opt, next(), 0, 256));
    else if (opt == "--reference-kernel")
      flag(), o.ReferenceKernel = true;
    else if (opt == "--no-skipping")
      flag(), o.NoSkipping = true;
    else if (opt == "--output")
      o.Output = next();
    else if (opt == "--output-data")
      o.OutputData = next();
    else if (opt == "--compare")
      flag(), o.Compare = true;
    else if (opt == "--compare-with")
      o.CompareWith = ToChoice(opt, next(),
        { { "dda", vtkAttributedVolumeMapper::VOXEL_DDA },
          { "nearest", vtkAttributedVolumeMapper::POINT_NEAREST } });
    else if (opt == "--progress")
      flag(), o.Progress = 1;
    else if (opt == "--no-progress")
      flag(), o.Progress = -1;
    else if (opt == "--verbose" || opt == "-v")
      flag(), o.Verbose = true;
    else if (opt == "--quiet" || opt == "-q")
      flag(), o.Quiet = true;
    else
    {
      throw CliError(EXIT_USAGE, "unknown option \"" + args[i] + "\" (see --help)");
    }
  }

  if (o.Gray.empty())
  {
    throw CliError(EXIT_USAGE, "--gray FILE is required (see --help)");
  }
  if (o.Output.empty() && o.OutputData.empty() && !o.ListObjects)
  {
    throw CliError(EXIT_USAGE, "nothing to write: give --output FILE.png and/or --output-data FILE.vti");
  }
  // The writers are PNG and VTK XML image data: another name would hide what the file holds.
  if (!o.Output.empty() && !EndsWith(Lower(o.Output), ".png"))
  {
    throw CliError(EXIT_USAGE, "--output " + o.Output + ": the image is written as PNG; name it FILE.png");
  }
  if (!o.OutputData.empty() && !EndsWith(Lower(o.OutputData), ".vti"))
  {
    throw CliError(EXIT_USAGE, "--output-data " + o.OutputData + ": the arrays are written as VTK XML image data; name it FILE.vti");
  }
  if (o.Position.Set != o.Focal.Set)
  {
    throw CliError(EXIT_USAGE, "--camera-position and --focal-point go together");
  }
  if (o.Position.Set && o.HasView)
  {
    throw CliError(EXIT_USAGE, "--view and --camera-position exclude each other");
  }
  if (o.Up.Set && !o.Position.Set)
  {
    throw CliError(EXIT_USAGE, "--view-up goes with --camera-position (--view sets its own)");
  }
  if (o.Compare && o.HasMode)
  {
    throw CliError(EXIT_USAGE, "--compare renders --compare-with and reclassify: leave out --mode");
  }
  if (!o.Lut.empty() && o.Table.empty())
  {
    throw CliError(EXIT_USAGE, "--lut is the palette of a mricron --table; give the --table too");
  }
  if (o.Verbose && o.Quiet)
  {
    throw CliError(EXIT_USAGE, "--verbose and --quiet exclude each other");
  }
  return o;
}

// ---------------------------------------------------------------------------------------------
// Reading images.
void RequireFile(const std::string& path, const std::string& what)
{
  struct stat st;
  if (::stat(path.c_str(), &st) != 0)
  {
    throw CliError(EXIT_MISSING_FILE, what + " \"" + path + "\" does not exist");
  }
  if (S_ISDIR(st.st_mode))
  {
    throw CliError(EXIT_MISSING_FILE, what + " \"" + path + "\" is a directory, not a file");
  }
  if (::access(path.c_str(), R_OK) != 0)
  {
    throw CliError(EXIT_MISSING_FILE, what + " \"" + path + "\" cannot be opened (permission denied)");
  }
}

struct Loaded
{
  vtkSmartPointer<vtkImageData> Image;
  vtkSmartPointer<vtkMatrix4x4> Transform; // NIfTI sform/qform (nullptr: none)
  std::string TransformName;               // "sform", "qform" or ""
  double Slope = 1, Intercept = 0;         // NIfTI scl_slope, scl_inter
};

Loaded ReadImage(const std::string& path, const std::string& what, const Options& o)
{
  RequireFile(path, what);
  const std::string l = Lower(path);
  Loaded out;
  vtkSmartPointer<vtkAlgorithm> reader;
  vtkNIFTIImageReader* nifti = nullptr;
  const char* format = nullptr;
  if (EndsWith(l, ".nii") || EndsWith(l, ".nii.gz") || EndsWith(l, ".hdr") || EndsWith(l, ".img") ||
    EndsWith(l, ".img.gz"))
  {
    auto r = vtkSmartPointer<vtkNIFTIImageReader>::New();
    nifti = r;
    reader = r;
    format = "NIfTI";
  }
  else if (EndsWith(l, ".nrrd") || EndsWith(l, ".nhdr"))
  {
    reader = vtkSmartPointer<vtkNrrdReader>::New();
    format = "NRRD";
  }
  else if (EndsWith(l, ".mha") || EndsWith(l, ".mhd"))
  {
    reader = vtkSmartPointer<vtkMetaImageReader>::New();
    format = "MetaImage";
  }
  else if (EndsWith(l, ".vti"))
  {
    auto r = vtkSmartPointer<vtkXMLImageDataReader>::New();
    if (!r->CanReadFile(path.c_str()))
    {
      throw CliError(EXIT_BAD_FORMAT, what + " \"" + path + "\" is not a VTK XML image file");
    }
    r->SetFileName(path.c_str());
    reader = r;
    format = "VTK XML image";
  }
  else
  {
    throw CliError(EXIT_BAD_FORMAT,
      what + " \"" + path +
        "\": unknown format (supported: .nii, .nii.gz, .hdr/.img, .nrrd, .nhdr, .mha, .mhd, .vti)");
  }
  if (auto* r = vtkImageReader2::SafeDownCast(reader))
  {
    if (!r->CanReadFile(path.c_str()))
    {
      throw CliError(EXIT_BAD_FORMAT, what + " \"" + path + "\" is not a readable " + format + " file");
    }
    r->SetFileName(path.c_str());
  }
  LastVTKError();
  reader->Update();
  vtkImageData* image = vtkImageData::SafeDownCast(reader->GetOutputDataObject(0));
  const std::string vtkError = LastVTKError();
  int dims[3] = { 0, 0, 0 };
  if (image)
  {
    image->GetDimensions(dims);
  }
  if (!image || reader->GetErrorCode() != 0 || !vtkError.empty() || dims[0] < 1 || dims[1] < 1 ||
    dims[2] < 1 || image->GetPointData()->GetNumberOfArrays() == 0)
  {
    throw CliError(EXIT_BAD_FORMAT,
      what + " \"" + path + "\" could not be read as " + format +
        (vtkError.empty() ? std::string(" (no image data)") : ": " + vtkError));
  }
  out.Image = vtkSmartPointer<vtkImageData>::New();
  out.Image->ShallowCopy(image);
  if (nifti)
  {
    vtkNIFTIImageHeader* h = nifti->GetNIFTIHeader();
    const bool sform = h && h->GetSFormCode() > 0 && nifti->GetSFormMatrix();
    const bool qform = h && h->GetQFormCode() > 0 && nifti->GetQFormMatrix();
    vtkMatrix4x4* m = nullptr;
    if ((o.NiftiTransform == "auto" || o.NiftiTransform == "sform") && sform)
    {
      m = nifti->GetSFormMatrix();
      out.TransformName = "sform";
    }
    else if ((o.NiftiTransform == "auto" || o.NiftiTransform == "qform") && qform)
    {
      m = nifti->GetQFormMatrix();
      out.TransformName = "qform";
    }
    else if (o.NiftiTransform == "sform" || o.NiftiTransform == "qform")
    {
      throw CliError(EXIT_BAD_FORMAT,
        what + " \"" + path + "\" has no " + o.NiftiTransform + " (--nifti-transform)");
    }
    if (m)
    {
      out.Transform = vtkSmartPointer<vtkMatrix4x4>::New();
      out.Transform->DeepCopy(m);
    }
    out.Slope = nifti->GetRescaleSlope();
    out.Intercept = nifti->GetRescaleIntercept();
  }
  return out;
}

/// The one-component array `name` of an image, else its active scalars, else its only array.
vtkDataArray* PickArray(vtkImageData* image, const std::string& name, bool nameRequired,
  const std::string& what, const std::string& path)
{
  vtkPointData* pd = image->GetPointData();
  vtkDataArray* a = nullptr;
  if (!name.empty())
  {
    a = pd->GetArray(name.c_str());
    if (!a && nameRequired)
    {
      throw CliError(EXIT_BAD_FORMAT, what + " \"" + path + "\" has no point array named \"" + name + "\"");
    }
  }
  if (!a)
  {
    a = pd->GetScalars();
  }
  if (!a && pd->GetNumberOfArrays() == 1)
  {
    a = pd->GetArray(0);
  }
  if (!a)
  {
    throw CliError(EXIT_BAD_FORMAT,
      what + " \"" + path + "\" has several point arrays and none is active: choose one with " +
        (what == "label map" ? "--label-array" : "--gray-array"));
  }
  if (a->GetNumberOfComponents() != 1)
  {
    throw CliError(EXIT_BAD_FORMAT,
      what + " \"" + path + "\" has " + std::to_string(a->GetNumberOfComponents()) +
        " components per voxel; one is needed (a 4-D or colour image?)");
  }
  return a;
}

/// The label array the mapper reads: integers (a float label map of whole numbers is converted).
vtkSmartPointer<vtkDataArray> LabelArray(vtkDataArray* a, const std::string& path)
{
  vtkSmartPointer<vtkDataArray> out;
  if (vtkAttributedVolumeMapper::IsLabelType(a->GetDataType()))
  {
    out.TakeReference(a->NewInstance());
    out->ShallowCopy(a);
  }
  else
  {
    auto ints = vtkSmartPointer<vtkIntArray>::New();
    const vtkIdType n = a->GetNumberOfTuples();
    ints->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      const double v = a->GetComponent(i, 0);
      if (!(v == std::floor(v)) || v < VTK_INT_MIN || v > VTK_INT_MAX)
      {
        throw CliError(EXIT_BAD_FORMAT,
          "label map \"" + path + "\" holds the non-integer value " + std::to_string(v) +
            " (labels must be whole numbers)");
      }
      ints->SetValue(i, int(v));
    }
    out = ints;
  }
  out->SetName("Labels");
  return out;
}

/// The distinct label values of the label map.
template <class T>
void CollectLabels(const T* p, vtkIdType n, vtkIdType stride, std::set<vtkIdType>& out)
{
  // Runs of one value are the common case: test against the last value first.
  bool haveLast = false;
  T last = T();
  for (vtkIdType i = 0; i < n; ++i)
  {
    const T v = p[i * stride];
    if (!haveLast || v != last)
    {
      out.insert(vtkIdType(v));
      last = v;
      haveLast = true;
    }
  }
}

std::set<vtkIdType> PresentLabels(vtkDataArray* a)
{
  std::set<vtkIdType> out;
  const vtkIdType n = a->GetNumberOfTuples();
  if (a->HasStandardMemoryLayout())
  {
    switch (a->GetDataType())
    {
      vtkTemplateMacro(CollectLabels(static_cast<const VTK_TT*>(a->GetVoidPointer(0)), n,
        vtkIdType(a->GetNumberOfComponents()), out));
    }
    return out;
  }
  for (vtkIdType i = 0; i < n; ++i)
  {
    out.insert(vtkIdType(a->GetComponent(i, 0)));
  }
  return out;
}

bool Near(double a, double b, double tol)
{
  return std::fabs(a - b) <= tol;
}

std::string Vec(const double* v, int n = 3)
{
  std::string s;
  char buf[64];
  for (int k = 0; k < n; ++k)
  {
    std::snprintf(buf, sizeof buf, "%s%g", k ? " x " : "", v[k]);
    s += buf;
  }
  return s;
}

/// Gray and labels must share the grid: dimensions always; spacing, origin, direction and
/// NIfTI transform unless --force-grid.
void CheckGrid(const Loaded& gray, const Loaded& labels, const Options& o)
{
  int gd[3], ld[3];
  gray.Image->GetDimensions(gd);
  labels.Image->GetDimensions(ld);
  if (gd[0] != ld[0] || gd[1] != ld[1] || gd[2] != ld[2])
  {
    const double g[3] = { double(gd[0]), double(gd[1]), double(gd[2]) };
    const double l[3] = { double(ld[0]), double(ld[1]), double(ld[2]) };
    throw CliError(EXIT_GRID_MISMATCH,
      "the label map's grid (" + Vec(l) + " voxels) differs from the gray volume's (" + Vec(g) +
        " voxels): they must be on the same grid");
  }
  std::vector<std::string> problems;
  const double* gs = gray.Image->GetSpacing();
  const double* ls = labels.Image->GetSpacing();
  const double voxel = std::min({ std::fabs(gs[0]), std::fabs(gs[1]), std::fabs(gs[2]) });
  for (int k = 0; k < 3; ++k)
  {
    if (!Near(gs[k], ls[k], 1e-4 * std::max(std::fabs(gs[k]), std::fabs(ls[k]))))
    {
      problems.push_back("spacing " + Vec(ls) + " vs " + Vec(gs));
      break;
    }
  }
  const double* go = gray.Image->GetOrigin();
  const double* lo = labels.Image->GetOrigin();
  for (int k = 0; k < 3; ++k)
  {
    if (!Near(go[k], lo[k], 1e-3 * voxel))
    {
      problems.push_back("origin " + Vec(lo) + " vs " + Vec(go));
      break;
    }
  }
  for (int k = 0; k < 9; ++k)
  {
    if (!Near(gray.Image->GetDirectionMatrix()->GetData()[k],
          labels.Image->GetDirectionMatrix()->GetData()[k], 1e-4))
    {
      problems.push_back("direction matrix");
      break;
    }
  }
  if (gray.Transform && labels.Transform)
  {
    for (int r = 0; r < 3; ++r)
    {
      bool differ = false;
      for (int c = 0; c < 4; ++c)
      {
        const double tol = c == 3 ? 1e-3 * voxel : 1e-4;
        differ |= !Near(gray.Transform->GetElement(r, c), labels.Transform->GetElement(r, c), tol);
      }
      if (differ)
      {
        problems.push_back("NIfTI " + gray.TransformName + "/" + labels.TransformName);
        break;
      }
    }
  }
  else if (bool(gray.Transform) != bool(labels.Transform) && !o.Quiet)
  {
    std::fprintf(stderr,
      "attributedvolume-render: warning: only the %s has a NIfTI transform; the label map is "
      "placed with the gray volume's.\n",
      gray.Transform ? "gray volume" : "label map");
  }
  if (problems.empty())
  {
    return;
  }
  std::string list;
  for (const std::string& p : problems)
  {
    list += (list.empty() ? "" : "; ") + p;
  }
  if (!o.ForceGrid)
  {
    throw CliError(EXIT_GRID_MISMATCH,
      "the label map is not on the gray volume's grid (" + list +
        "); resample it, or accept it with --force-grid");
  }
  if (!o.Quiet)
  {
    std::fprintf(stderr,
      "attributedvolume-render: warning: label map and gray volume grids differ (%s); placed on "
      "the gray volume's grid (--force-grid).\n",
      list.c_str());
  }
}

// ---------------------------------------------------------------------------------------------
// The object table.
void BuildTable(vtkAttributedObjectTable* table, const Options& o, const std::set<vtkIdType>& present)
{
  if (!o.Table.empty())
  {
    RequireFile(o.Table, "label table");
    if (!o.Lut.empty())
    {
      RequireFile(o.Lut, "palette");
    }
    vtkNew<vtkAttributedObjectTableReader> reader;
    reader->SetFileName(o.Table.c_str());
    reader->SetFormat(vtkAttributedObjectTableReader::GetFormatFromString(o.TableFormat.c_str()));
    if (!o.Lut.empty())
    {
      reader->SetLookupTableFileName(o.Lut.c_str());
    }
    reader->SetDefaultRange(o.DefaultRange[0], o.DefaultRange[1]);
    reader->SetManual(o.Manual);
    LastVTKError();
    if (!reader->Read(table))
    {
      LastVTKError();
      throw CliError(EXIT_BAD_FORMAT, std::string("cannot read the label table: ") + reader->GetErrorMessage());
    }
    if (o.Verbose)
    {
      std::printf("label table %s: %d objects (%s format)\n", o.Table.c_str(),
        reader->GetNumberOfObjectsRead(),
        vtkAttributedObjectTableReader::GetFormatAsString(reader->GetLastFormat()));
    }
  }
  else
  {
    for (vtkIdType label : present)
    {
      if (label == 0)
      {
        continue;
      }
      double rgb[3];
      vtkAttributedObjectTableReader::GenerateColor(label, rgb);
      table->SetObject(label, ("label " + std::to_string(label)).c_str(), o.DefaultRange[0],
        o.DefaultRange[1], rgb[0], rgb[1], rgb[2]);
      if (o.Manual)
      {
        table->SetManual(label, true);
      }
    }
  }

  auto known = [&](vtkIdType label, const char* option) {
    if (table->HasLabel(label))
    {
      return true;
    }
    if (present.count(label))
    {
      return false;
    }
    std::string list;
    int shown = 0;
    for (vtkIdType l : present)
    {
      if (shown++ == 20)
      {
        list += ", ...";
        break;
      }
      list += (list.empty() ? "" : ", ") + std::to_string(l);
    }
    throw CliError(EXIT_UNKNOWN_LABEL,
      std::string(option) + " " + std::to_string(label) +
        (o.Table.empty() ? ": the label is not in the label map"
                         : ": the label is neither in the table nor in the label map") +
        " (labels of the map: " + list + ")");
  };
  auto add = [&](vtkIdType label, double lower, double upper) {
    double rgb[3];
    vtkAttributedObjectTableReader::GenerateColor(label, rgb);
    table->SetObject(label, ("label " + std::to_string(label)).c_str(), lower, upper, rgb[0], rgb[1], rgb[2]);
  };

  // Label 0 is the background of most label maps: drawn only when asked for.
  std::set<vtkIdType> wanted;
  for (const RangeOption& r : o.Ranges)
  {
    wanted.insert(r.Label);
  }
  wanted.insert(o.Show.begin(), o.Show.end());
  if (table->HasLabel(0) && !wanted.count(0))
  {
    table->SetVisibility(0, false);
  }
  for (const RangeOption& r : o.Ranges)
  {
    if (known(r.Label, "--range"))
    {
      table->SetRange(r.Label, r.Lower, r.Upper);
      table->SetManual(r.Label, false);
    }
    else
    {
      add(r.Label, r.Lower, r.Upper);
    }
  }
  for (vtkIdType label : o.Show)
  {
    if (!known(label, "--show"))
    {
      add(label, o.DefaultRange[0], o.DefaultRange[1]);
      table->SetManual(label, o.Manual);
    }
    table->SetVisibility(label, true);
    if (!(table->GetOpacity(label) > 0))
    {
      table->SetOpacity(label, 1.0);
    }
  }
  for (vtkIdType label : o.Hide)
  {
    if (known(label, "--hide"))
    {
      table->SetVisibility(label, false);
    }
  }
}

std::string RangeText(double lo, double hi)
{
  if (lo <= -VTK_DOUBLE_MAX && hi >= VTK_DOUBLE_MAX)
  {
    return "any";
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, "%g..%g", lo, hi);
  return buf;
}

void PrintObjects(vtkAttributedObjectTable* table, const std::set<vtkIdType>& present)
{
  std::printf("%8s  %-7s  %-8s  %-7s  %-16s  %-11s  %s\n", "label", "in map", "drawn", "opacity",
    "range", "colour", "name");
  int drawn = 0;
  for (int i = 0; i < table->GetNumberOfObjects(); ++i)
  {
    const vtkAttributedObjectTable::Entry* e = table->GetEntry(i);
    const bool d = e->Visible && e->Opacity > 0;
    drawn += d && present.count(e->Label) ? 1 : 0;
    char colour[32];
    std::snprintf(colour, sizeof colour, "#%02x%02x%02x", int(std::lround(255 * e->Color[0])),
      int(std::lround(255 * e->Color[1])), int(std::lround(255 * e->Color[2])));
    std::printf("%8lld  %-7s  %-8s  %-7.3g  %-16s  %-11s  %s\n", static_cast<long long>(e->Label),
      present.count(e->Label) ? "yes" : "no", d ? "yes" : "no", e->Opacity,
      e->Manual ? "manual" : RangeText(e->Lower, e->Upper).c_str(), colour, e->Name.c_str());
  }
  int missing = 0;
  for (vtkIdType l : present)
  {
    missing += table->HasLabel(l) || l == 0 ? 0 : 1;
  }
  std::printf("%d objects, %d drawn and present in the label map; %d nonzero labels of the map are "
              "not in the table (not drawn)\n",
    table->GetNumberOfObjects(), drawn, missing);
}

// ---------------------------------------------------------------------------------------------
// Camera.
void Normalize(double v[3], const char* what)
{
  if (!(vtkMath::Normalize(v) > 0))
  {
    throw CliError(EXIT_USAGE, std::string(what) + " must not be zero");
  }
}

void SetCamera(vtkCamera* cam, vtkVolume* vol, const Options& o)
{
  double b[6];
  vol->GetBounds(b);
  const double centre[3] = { 0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5]) };
  const double radius =
    0.5 * std::sqrt((b[1] - b[0]) * (b[1] - b[0]) + (b[3] - b[2]) * (b[3] - b[2]) + (b[5] - b[4]) * (b[5] - b[4]));
  cam->SetViewAngle(o.ViewAngle);
  if (o.Position.Set)
  {
    double dir[3] = { o.Focal.V[0] - o.Position.V[0], o.Focal.V[1] - o.Position.V[1],
      o.Focal.V[2] - o.Position.V[2] };
    Normalize(dir, "--focal-point minus --camera-position");
    double up[3] = { 0, 0, 1 };
    if (o.Up.Set)
    {
      std::copy(o.Up.V, o.Up.V + 3, up);
    }
    Normalize(up, "--view-up");
    double cross[3];
    vtkMath::Cross(dir, up, cross);
    if (vtkMath::Norm(cross) < 1e-6)
    {
      throw CliError(EXIT_USAGE, "--view-up is parallel to the viewing direction: choose another");
    }
    cam->SetPosition(o.Position.V);
    cam->SetFocalPoint(o.Focal.V);
    cam->SetViewUp(up);
  }
  else
  {
    // Directions in RAS: +x right, +y anterior, +z superior; LPS negates x and y.
    double d[3] = { 0, 1, 0 }, up[3] = { 0, 0, 1 };
    if (o.View == "posterior")
      d[1] = -1;
    else if (o.View == "left")
      d[0] = -1, d[1] = 0;
    else if (o.View == "right")
      d[0] = 1, d[1] = 0;
    else if (o.View == "superior")
      d[1] = 0, d[2] = 1, up[1] = 1, up[2] = 0;
    else if (o.View == "inferior")
      d[1] = 0, d[2] = -1, up[1] = 1, up[2] = 0;
    if (o.World == "lps")
    {
      d[0] = -d[0], d[1] = -d[1], up[0] = -up[0], up[1] = -up[1];
    }
    const double half = vtkMath::RadiansFromDegrees(0.5 * o.ViewAngle);
    const double distance = std::max(radius, 1e-9) * 1.05 / std::sin(half);
    cam->SetFocalPoint(centre);
    cam->SetPosition(centre[0] + distance * d[0], centre[1] + distance * d[1], centre[2] + distance * d[2]);
    cam->SetViewUp(up);
  }
  if (o.Parallel)
  {
    cam->ParallelProjectionOn();
    cam->SetParallelScale(o.ParallelScale > 0 ? o.ParallelScale : std::max(radius, 1e-9) * 1.05);
  }
  cam->Azimuth(o.Azimuth);
  cam->Elevation(o.Elevation);
  cam->OrthogonalizeViewUp();
  cam->Zoom(o.Zoom);
}

// ---------------------------------------------------------------------------------------------
// Progress on stderr: for renders predicted to take more than a second (or always).
class ProgressBar : public vtkCommand
{
public:
  static ProgressBar* New() { return new ProgressBar; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (event == vtkCommand::StartEvent)
    {
      this->Start = vtkTimerLog::GetUniversalTime();
      this->Shown = false;
      return;
    }
    const double elapsed = vtkTimerLog::GetUniversalTime() - this->Start;
    if (event == vtkCommand::EndEvent)
    {
      if (this->Shown)
      {
        this->Draw(1.0, elapsed);
        std::fputc('\n', stderr);
      }
      return;
    }
    const double f = data ? *static_cast<double*>(data) : 0.0;
    if (this->Mode < 0 || f <= 0)
    {
      return;
    }
    const bool longRender = this->Tty && elapsed / f > 1.0;
    if (this->Mode > 0 || longRender || this->Shown)
    {
      this->Shown = true;
      if (f < 1.0)
      {
        this->Draw(f, elapsed);
        if (!this->Tty)
        {
          std::fputc('\n', stderr);
        }
      }
    }
  }
  int Mode = 0; // -1 never, 0 auto, 1 always
  bool Tty = false;
  std::string Label;

private:
  void Draw(double f, double elapsed)
  {
    const int width = 30, filled = int(std::lround(f * width));
    std::string bar(std::size_t(filled), '#');
    bar.append(std::size_t(width - filled), '.');
    std::fprintf(stderr, "%s%-13s [%s] %3d%%  %.1f s", this->Tty ? "\r" : "", this->Label.c_str(),
      bar.c_str(), int(std::lround(100 * f)), elapsed);
    std::fflush(stderr);
  }
  double Start = 0;
  bool Shown = false;
};

const char* ModeName(int mode)
{
  switch (mode)
  {
    case vtkAttributedVolumeMapper::VOXEL_DDA:
      return "dda";
    case vtkAttributedVolumeMapper::POINT_NEAREST:
      return "nearest";
    default:
      return "reclassify";
  }
}

void RenderOnce(vtkAttributedVolumeMapper* mapper, vtkRenderer* ren, vtkVolume* vol, int mode,
  const Options& o, ProgressBar* progress, vtkImageData* out)
{
  mapper->SetRenderMode(mode);
  progress->Label = ModeName(mode);
  LastVTKError();
  if (!mapper->RenderToImage(ren, vol, o.Width, o.Height, out))
  {
    std::string e = LastVTKError();
    throw CliError(EXIT_RENDER, "rendering failed" + (e.empty() ? std::string() : ": " + e));
  }
  if (o.Verbose)
  {
    std::printf("%-10s %8.1f ms  kernel %s, sample distance %g, rays %llu, samples %llu, "
                "reclassifications %llu, refinement steps %llu, hits %llu\n",
      ModeName(mode), 1000.0 * mapper->GetLastRenderTime(), mapper->GetLastKernelName(),
      mapper->GetLastSampleDistance(), static_cast<unsigned long long>(mapper->GetLastNumberOfRays()),
      static_cast<unsigned long long>(mapper->GetLastNumberOfSamples()),
      static_cast<unsigned long long>(mapper->GetLastNumberOfReclassifications()),
      static_cast<unsigned long long>(mapper->GetLastNumberOfRefinementSteps()),
      static_cast<unsigned long long>(mapper->GetLastNumberOfHits()));
  }
}

/// The images side by side (left to right), composited over the background unless transparent.
vtkSmartPointer<vtkImageData> Compose(const std::vector<vtkImageData*>& images, const Options& o)
{
  const int w = o.Width, h = o.Height, n = int(images.size());
  const int comps = o.Transparent ? 4 : 3;
  auto out = vtkSmartPointer<vtkImageData>::New();
  out->SetDimensions(w * n, h, 1);
  out->AllocateScalars(VTK_UNSIGNED_CHAR, comps);
  unsigned char* dst = static_cast<unsigned char*>(out->GetScalarPointer());
  for (int k = 0; k < n; ++k)
  {
    auto* color = vtkUnsignedCharArray::SafeDownCast(images[k]->GetPointData()->GetArray("Color"));
    if (!color || color->GetNumberOfTuples() != vtkIdType(w) * h)
    {
      throw CliError(EXIT_RENDER, "the mapper returned no Color image");
    }
    const unsigned char* src = color->GetPointer(0);
    for (int j = 0; j < h; ++j)
    {
      for (int i = 0; i < w; ++i)
      {
        const unsigned char* s = src + 4 * (std::size_t(j) * w + i);
        unsigned char* d = dst + comps * (std::size_t(j) * w * n + std::size_t(k) * w + i);
        if (o.Transparent)
        {
          std::copy(s, s + 4, d);
        }
        else
        {
          const double a = s[3] / 255.0;
          for (int c = 0; c < 3; ++c)
          {
            d[c] = static_cast<unsigned char>(std::lround(a * s[c] + (1 - a) * 255.0 * o.Background[c]));
          }
        }
      }
    }
  }
  return out;
}

void WritePNG(vtkImageData* image, const std::string& path)
{
  vtkNew<vtkPNGWriter> w;
  w->SetInputData(image);
  w->SetFileName(path.c_str());
  LastVTKError();
  w->Write();
  const std::string e = LastVTKError();
  if (w->GetErrorCode() != 0 || !e.empty())
  {
    throw CliError(EXIT_WRITE, "cannot write \"" + path + "\"" + (e.empty() ? std::string() : ": " + e));
  }
}

void WriteData(vtkImageData* image, const std::string& path)
{
  vtkNew<vtkXMLImageDataWriter> w;
  w->SetInputData(image);
  w->SetFileName(path.c_str());
  LastVTKError();
  const int ok = w->Write();
  const std::string e = LastVTKError();
  if (!ok || w->GetErrorCode() != 0 || !e.empty())
  {
    throw CliError(EXIT_WRITE, "cannot write \"" + path + "\"" + (e.empty() ? std::string() : ": " + e));
  }
}

void CheckWritable(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  struct stat st;
  if (::stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
  {
    throw CliError(EXIT_WRITE, "cannot write \"" + path + "\": the folder \"" + dir + "\" does not exist");
  }
}

int Run(int argc, char* argv[])
{
  Messages();
  const Options o = Parse(argc, argv);
  Messages()->Verbose = o.Verbose;
  if (!o.Output.empty())
  {
    CheckWritable(o.Output);
  }
  if (!o.OutputData.empty())
  {
    CheckWritable(o.OutputData);
  }

  // Inputs.
  Loaded gray = ReadImage(o.Gray, "gray volume", o);
  vtkDataArray* grayArray = PickArray(gray.Image, o.GrayArray, !o.GrayArray.empty(), "gray volume", o.Gray);
  vtkSmartPointer<vtkDataArray> labels;
  if (o.Labels.empty())
  {
    vtkDataArray* a = gray.Image->GetPointData()->GetArray(o.LabelArray.c_str());
    if (!a || a == grayArray)
    {
      throw CliError(EXIT_USAGE,
        "no --labels given and the gray volume \"" + o.Gray + "\" has no label array \"" +
          o.LabelArray + "\"");
    }
    if (a->GetNumberOfComponents() != 1)
    {
      throw CliError(EXIT_BAD_FORMAT, "the label array \"" + o.LabelArray + "\" has several components");
    }
    labels = LabelArray(a, o.Gray);
  }
  else
  {
    Loaded lab = ReadImage(o.Labels, "label map", o);
    vtkDataArray* a = PickArray(lab.Image, o.LabelArray, false, "label map", o.Labels);
    CheckGrid(gray, lab, o);
    labels = LabelArray(a, o.Labels);
  }

  // One image with both arrays, on the gray volume's grid.
  auto image = vtkSmartPointer<vtkImageData>::New();
  image->CopyStructure(gray.Image);
  vtkSmartPointer<vtkDataArray> g;
  if (gray.Slope != 0 && (gray.Slope != 1 || gray.Intercept != 0))
  {
    // NIfTI scl_slope/scl_inter: ranges are given in the scaled (physical) values.
    auto f = vtkSmartPointer<vtkFloatArray>::New();
    const vtkIdType n = grayArray->GetNumberOfTuples();
    f->SetNumberOfTuples(n);
    for (vtkIdType i = 0; i < n; ++i)
    {
      f->SetValue(i, float(grayArray->GetComponent(i, 0) * gray.Slope + gray.Intercept));
    }
    g = f;
    if (o.Verbose)
    {
      std::printf("gray values rescaled: v * %g + %g (NIfTI scl_slope, scl_inter)\n", gray.Slope, gray.Intercept);
    }
  }
  else
  {
    g.TakeReference(grayArray->NewInstance());
    g->ShallowCopy(grayArray);
  }
  g->SetName("Gray");
  image->GetPointData()->SetScalars(g);
  image->GetPointData()->AddArray(labels);

  const std::set<vtkIdType> present = PresentLabels(labels);
  vtkNew<vtkAttributedObjectTable> table;
  BuildTable(table, o, present);
  if (o.ListObjects || o.Verbose)
  {
    PrintObjects(table, present);
    if (o.ListObjects)
    {
      return EXIT_OK;
    }
  }
  bool anyDrawn = false;
  for (int i = 0; i < table->GetNumberOfObjects(); ++i)
  {
    const vtkAttributedObjectTable::Entry* e = table->GetEntry(i);
    anyDrawn |= e->Visible && e->Opacity > 0 && present.count(e->Label) > 0;
  }
  if (!anyDrawn && !o.Quiet)
  {
    std::fprintf(stderr, "attributedvolume-render: warning: no visible object of the table occurs in "
                         "the label map; the image will be empty.\n");
  }

  // Scene.
  vtkNew<vtkAttributedVolumeMapper> mapper;
  mapper->SetInputData(image);
  mapper->SetLabelArrayName("Labels");
  mapper->SetGrayArrayName("Gray");
  mapper->SetObjectTable(table);
  mapper->SetInterpolation(o.Interpolation);
  mapper->SetSurfaceLocator(o.Locator);
  mapper->SetSurfaceTolerance(o.Tolerance);
  mapper->SetMaximumRefinementSteps(o.MaxSteps);
  mapper->SetGradientMethod(o.Gradient);
  if (o.SampleDistance > 0)
  {
    mapper->AutoAdjustSampleDistancesOff();
    mapper->SetSampleDistance(o.SampleDistance);
  }
  mapper->SetNumberOfThreads(o.Threads);
  mapper->SetUseReferenceKernel(o.ReferenceKernel);
  mapper->SetEmptySpaceSkipping(!o.NoSkipping);
  vtkNew<ProgressBar> progress;
  progress->Mode = o.Quiet ? -1 : o.Progress;
  progress->Tty = ::isatty(STDERR_FILENO) != 0;
  mapper->AddObserver(vtkCommand::StartEvent, progress);
  mapper->AddObserver(vtkCommand::ProgressEvent, progress);
  mapper->AddObserver(vtkCommand::EndEvent, progress);

  vtkNew<vtkVolume> vol;
  vol->SetMapper(mapper);
  if (gray.Transform)
  {
    vol->SetUserMatrix(gray.Transform);
  }
  vtkNew<vtkRenderer> ren;
  ren->AddVolume(vol);
  SetCamera(ren->GetActiveCamera(), vol, o);
  ren->ResetCameraClippingRange();

  std::vector<vtkSmartPointer<vtkImageData>> images;
  if (o.Compare)
  {
    images.push_back(vtkSmartPointer<vtkImageData>::New());
    RenderOnce(mapper, ren, vol, o.CompareWith, o, progress, images.back());
  }
  images.push_back(vtkSmartPointer<vtkImageData>::New());
  RenderOnce(mapper, ren, vol, o.Compare ? int(vtkAttributedVolumeMapper::RECLASSIFY) : o.Mode, o,
    progress, images.back());

  if (!o.Output.empty())
  {
    std::vector<vtkImageData*> raw;
    for (auto& i : images)
    {
      raw.push_back(i);
    }
    WritePNG(Compose(raw, o), o.Output);
    if (!o.Quiet)
    {
      std::printf("wrote %s (%d x %d%s)\n", o.Output.c_str(), o.Width * int(images.size()), o.Height,
        o.Compare ? ", classical | reclassified" : "");
    }
  }
  if (!o.OutputData.empty())
  {
    WriteData(images.back(), o.OutputData);
    if (!o.Quiet)
    {
      std::printf("wrote %s (Color, Position, Normal, Label, Depth)\n", o.OutputData.c_str());
    }
  }
  return EXIT_OK;
}
} // namespace

int main(int argc, char* argv[])
{
  try
  {
    return Run(argc, argv);
  }
  catch (const CliError& e)
  {
    std::fprintf(stderr, "attributedvolume-render: error: %s\n", e.what());
    return e.Code;
  }
  catch (const std::exception& e)
  {
    std::fprintf(stderr, "attributedvolume-render: error: %s\n", e.what());
    return EXIT_RENDER;
  }
}
