"""vtkAttributedObjectTableReader from Python: each format read into a table, the formats
detected, a malformed line reported with file and line (table untouched), and the real mricron
AAL list with its palette feeding the mapper."""
import os
import sys
import tempfile

from attributedvolume import (vtkAttributedObjectTable, vtkAttributedObjectTableReader,
                              vtkAnalyticPhantomSource, vtkAttributedVolumeMapper)
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import vtkCommand
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAILED:", what)


def near(a, b, tol=1e-12):
    return abs(a - b) <= tol


class Catcher:
    """Records ErrorEvent and WarningEvent messages (and keeps them off stderr)."""

    def __init__(self, obj):
        self.errors, self.warnings = [], []

        @calldata_type(VTK_STRING)
        def on_error(caller, event, message):
            self.errors.append(message)

        @calldata_type(VTK_STRING)
        def on_warning(caller, event, message):
            self.warnings.append(message)

        self.callbacks = (on_error, on_warning)  # keep them alive
        obj.AddObserver(vtkCommand.ErrorEvent, on_error)
        obj.AddObserver(vtkCommand.WarningEvent, on_warning)


base = os.environ.get("AVOL_TEST_OUTPUT") or tempfile.gettempdir()
folder = os.path.join(base, "TestAttributedObjectTableReaderPy")
os.makedirs(folder, exist_ok=True)


def write(name, text):
    path = os.path.join(folder, name)
    with open(path, "w", newline="") as f:
        f.write(text)
    return path


R = vtkAttributedObjectTableReader
reader = R()
log = Catcher(reader)
table = vtkAttributedObjectTable()


def read(path, fmt=R.AUTO):
    reader.SetFileName(path)
    reader.SetFormat(fmt)
    return reader.Read(table)


# 3D Slicer.
path = write("shells.ctbl", "# Color table file shells.ctbl\n0 Background 0 0 0 0\n"
                            "1 outer_shell 140 190 240 255\n2 core 230 75 65 128\n")
check(read(path) == 1, "slicer read")
check(reader.GetLastFormat() == R.SLICER, "slicer detected")
check(table.GetNumberOfObjects() == 3, "slicer objects")
check(table.GetName(1) == "outer_shell", "slicer name")
rgb = [0.0, 0.0, 0.0]
table.GetColor(2, rgb)
check(near(rgb[0], 230 / 255) and near(rgb[1], 75 / 255) and near(rgb[2], 65 / 255), "slicer colour")
check(near(table.GetOpacity(2), 128 / 255) and table.GetOpacity(0) == 0, "slicer opacity")
rng = [0.0, 0.0]
table.GetRange(1, rng)
check(rng[0] <= -1e299 and rng[1] >= 1e299, "default range: any gray value (VTK_DOUBLE_MAX)")

# FreeSurfer: A = 0 is opaque.
path = write("FreeSurferColorLUT.txt", "#$Id: FreeSurferColorLUT.txt $\n0   Unknown  0 0 0 0\n"
                                       "17  Left-Hippocampus  220 216 20  0\n18 Left-Amygdala 103 255 255 255\n")
check(read(path) == 1 and reader.GetLastFormat() == R.FREESURFER, "freesurfer read and detected")
check(table.GetOpacity(17) == 1.0 and table.GetOpacity(18) == 0.0, "freesurfer transparency")
check(table.GetName(17) == "Left-Hippocampus", "freesurfer name")

# ITK-SNAP.
path = write("snap.txt", '# ITK-SnAP Label Description File\n'
                         '    0     0    0    0        0  0  0    "Clear Label"\n'
                         '    1   255    0    0     0.25  1  1    "Left ventricle"\n'
                         '    2     0  255    0        1  0  1    "Hidden one"\n')
check(read(path) == 1 and reader.GetLastFormat() == R.ITKSNAP, "itksnap read and detected")
check(table.GetName(1) == "Left ventricle" and near(table.GetOpacity(1), 0.25), "itksnap name, alpha")
check(table.GetVisibility(1) and not table.GetVisibility(2) and not table.GetVisibility(0), "itksnap VIS")

# mricron, with default range and manual flag.
path = write("regions.txt", "1 Precentral_L 2001\r\n2 Precentral_R 2002\r\n")
reader.SetDefaultRange(55, 255)
reader.ManualOn()
check(read(path) == 1 and reader.GetLastFormat() == R.MRICRON, "mricron read and detected")
table.GetRange(2, rng)
check(rng == [55, 255] and table.GetManual(2), "default range and manual flag")
reader.ManualOff()
reader.SetDefaultRange(-1e308, 1e308)

# Malformed: error with file and line; the table stays as it was.
table.RemoveAllObjects()
table.SetObject(42, "kept", 0, 1, 1, 1, 1)
path = write("broken.ctbl", "# Color table file\n1 a 10 20 30 255\n2 b 10 20 thirty 255\n")
check(read(path) == 0, "malformed read fails")
check(len(log.errors) == 1 and "broken.ctbl:3:" in log.errors[-1], "error names file and line")
check("broken.ctbl:3:" in reader.GetErrorMessage(), "GetErrorMessage")
check(table.GetNumberOfObjects() == 1 and table.GetName(42) == "kept", "table untouched")

# A directory as the table or the palette: an error, not an uncaught C++ exception (abort).
dir_reader = R()
dir_log = Catcher(dir_reader)
dir_reader.SetFileName(folder)
check(dir_reader.Read(table) == 0, "a directory is not read")
check(len(dir_log.errors) == 1 and "is a directory" in dir_log.errors[-1], "directory error")
dir_reader.SetFileName(write("dir-palette.txt", "1 Precentral_L 2001\n"))
dir_reader.SetLookupTableFileName(folder)
check(dir_reader.Read(table) == 0, "a directory palette is not read")
check(len(dir_log.errors) == 2 and "is a directory" in dir_log.errors[-1], "directory palette error")
check(table.GetNumberOfObjects() == 1 and table.GetName(42) == "kept", "table untouched by directories")

check(R.GetFormatFromString("ITKSNAP") == R.ITKSNAP and R.GetFormatAsString(R.MRICRON) == "mricron",
      "format names")

# The real AAL list and palette, used by the mapper on a small image of AAL labels.
templates = os.environ.get("AVOL_MRICRON_TEMPLATES", "/usr/share/mricron/templates")
aal_txt, aal_lut = os.path.join(templates, "aal.nii.txt"), os.path.join(templates, "aal.nii.lut")
if os.path.exists(aal_txt) and os.path.exists(aal_lut):
    reader.SetLookupTableFileName(aal_lut)
    check(read(aal_txt) == 1, "aal read")
    check(table.GetNumberOfObjects() == 116, "aal has 116 regions")
    check(table.GetName(1) == "Precentral_L" and table.GetName(116) == "Vermis_10", "aal names")
    table.GetColor(3, rgb)
    check(near(rgb[0], 203 / 255) and near(rgb[1], 149 / 255) and near(rgb[2], 149 / 255),
          "aal palette is planar")
    reader.SetLookupTableFileName(None)
    check(len(log.errors) == 1 and not log.warnings, "no more messages")

    # Labels 1 and 2 of the phantom shells, classified by the AAL table (labels only).
    source = vtkAnalyticPhantomSource()
    source.SetPresetToNestedShells()
    source.SetDimensions(32, 32, 32)
    source.Update()
    mapper = vtkAttributedVolumeMapper()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SetObjectTable(table)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    ren = vtkRenderer()
    ren.AddVolume(volume)
    ren.ResetCamera()
    image = vtkImageData()
    check(mapper.RenderToImage(ren, volume, 48, 48, image) == 1, "render with the AAL table")
    hit = image.GetPointData().GetArray("Label")
    labels = {int(hit.GetValue(i)) for i in range(hit.GetNumberOfTuples())}
    check(1 in labels, "the outer shell (AAL Precentral_L) is drawn")
else:
    print("mricron-data not installed: AAL part skipped")

if failures:
    print(len(failures), "check(s) failed")
    sys.exit(1)
print("all checks passed")
