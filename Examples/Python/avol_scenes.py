"""What the Python examples share (the counterpart of Testing/Common/avolScenes.h): the Colin27
head of Debian's mricron-data with the AAL atlas, the nested-shells phantom, images as numpy
arrays, PNG output and the checks that decide an example's exit code."""
import os
import sys

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkMath
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkCommonMath import vtkMatrix4x4
from vtkmodules.vtkIOImage import vtkNIFTIImageReader, vtkPNGWriter
from vtkmodules.vtkRenderingCore import vtkVolume

from attributedvolume import (vtkAnalyticPhantomSource, vtkAttributedObjectTable,
                              vtkAttributedVolumeMapper)

TEMPLATES = os.environ.get("AVOL_MRICRON_TEMPLATES", "/usr/share/mricron/templates")
HEAD_FILES = [os.path.join(TEMPLATES, f) for f in ("ch2.nii.gz", "aal.nii.gz", "aal.nii.txt")]


def head_available():
    """True when ch2.nii.gz, aal.nii.gz and aal.nii.txt are installed."""
    return all(os.path.exists(f) for f in HEAD_FILES)


def skip_without_head(code):
    """Exits with `code` and the message "mricron-data not installed" if the head is missing."""
    if not head_available():
        missing = [f for f in HEAD_FILES if not os.path.exists(f)]
        print("mricron-data not installed (missing %s): skipped" % ", ".join(missing))
        sys.exit(code)


def load_head():
    """ch2 (gray values "Intensity", the active scalars) with the AAL labels ("Labels") as one
    vtkImageData, and its index-to-RAS matrix (the NIfTI qform, else the sform) for the
    vtkVolume's user matrix."""
    gray, atlas = vtkNIFTIImageReader(), vtkNIFTIImageReader()
    gray.SetFileName(HEAD_FILES[0])
    atlas.SetFileName(HEAD_FILES[1])
    gray.Update()
    atlas.Update()
    image = vtkImageData()
    image.ShallowCopy(gray.GetOutput())
    image.GetPointData().GetScalars().SetName("Intensity")
    labels = atlas.GetOutput().GetPointData().GetScalars().NewInstance()
    labels.ShallowCopy(atlas.GetOutput().GetPointData().GetScalars())
    labels.SetName("Labels")
    image.GetPointData().AddArray(labels)
    matrix = vtkMatrix4x4()
    form = gray.GetQFormMatrix() or gray.GetSFormMatrix()
    if form:
        matrix.DeepCopy(form)
    return image, matrix


def region_color(i):
    """Distinct colours by the golden angle in hue (as avol::scenes::RegionColor)."""
    rgb = [0.0, 0.0, 0.0]
    vtkMath.HSVToRGB(((i * 0.618033988749895) % 1.0, 0.55, 0.95), rgb)
    return rgb


def fill_head_table(table):
    """Skin (label 0, gray >= 35) and the 116 AAL regions (gray >= 55), names from aal.nii.txt."""
    table.RemoveAllObjects()
    table.SetObject(0, "skin", 35, 255, 0.95, 0.78, 0.66)
    names = {}
    with open(HEAD_FILES[2]) as f:
        for line in f:
            fields = line.split()
            if len(fields) >= 2 and fields[0].isdigit() and 1 <= int(fields[0]) <= 116:
                names[int(fields[0])] = fields[1]
    for i in range(1, 117):
        table.SetObject(i, names.get(i, "region %d" % i), 55, 255, *region_color(i))


def shells_scene():
    """The nested-shells phantom (radii 24, 16, 8 voxels on 64^3; levels 80, 160, 240) and its
    table with touching ranges, as the demo renders it. Returns (source, table)."""
    source = vtkAnalyticPhantomSource()
    source.SetPresetToNestedShells()
    source.Update()
    table = vtkAttributedObjectTable()
    table.SetObject(1, "outer shell", 40, 119.99, 0.55, 0.75, 0.95)
    table.SetObject(2, "middle shell", 120, 199.99, 0.95, 0.75, 0.45)
    table.SetObject(3, "core", 200, 255, 0.9, 0.3, 0.25)
    return source, table


def head_scene():
    """The head as a volume: (mapper, volume, table)."""
    image, matrix = load_head()
    table = vtkAttributedObjectTable()
    fill_head_table(table)
    mapper = vtkAttributedVolumeMapper()
    mapper.SetInputData(image)
    mapper.SetObjectTable(table)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    volume.SetUserMatrix(matrix)
    return mapper, volume, table


def phantom_volume(source, table):
    """A phantom source and table as a volume: (mapper, volume)."""
    mapper = vtkAttributedVolumeMapper()
    mapper.SetInputConnection(source.GetOutputPort())
    mapper.SetObjectTable(table)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    return mapper, volume


def look_from(camera, centre, view, distance):
    """A camera at `distance` from `centre` on an anatomical side of the RAS frame ("anterior",
    "posterior", "left", "right", "superior", "inferior"), as avol::scenes::LookFrom."""
    d, up = {"anterior": ((0, 1, 0), (0, 0, 1)), "posterior": ((0, -1, 0), (0, 0, 1)),
             "left": ((-1, 0, 0), (0, 0, 1)), "right": ((1, 0, 0), (0, 0, 1)),
             "superior": ((0, 0, 1), (0, 1, 0)), "inferior": ((0, 0, -1), (0, 1, 0))}[view]
    camera.SetFocalPoint(centre)
    camera.SetPosition([centre[k] + distance * d[k] for k in range(3)])
    camera.SetViewUp(up)


def volume_centre(volume):
    b = volume.GetBounds()
    return [0.5 * (b[0] + b[1]), 0.5 * (b[2] + b[3]), 0.5 * (b[4] + b[5])]


def render_image(mapper, renderer, volume, width, height):
    """RenderToImage into a new vtkImageData; raises RuntimeError if the mapper fails."""
    image = vtkImageData()
    if mapper.RenderToImage(renderer, volume, width, height, image) != 1:
        raise RuntimeError("RenderToImage failed")
    return image


def array(image, name):
    """A point array of a rendered image as numpy, shaped (height, width[, components]);
    row 0 is the bottom of the picture."""
    w, h, _ = image.GetDimensions()
    a = vtk_to_numpy(image.GetPointData().GetArray(name))
    return a.reshape((h, w) + a.shape[1:])


def write_png(images, path, background=(0.1, 0.1, 0.15)):
    """Writes rendered images (their "Color" array, straight alpha) side by side into one RGB
    PNG, over the background colour."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    rows = []
    for image in images:
        rgba = array(image, "Color").astype(float)
        alpha = rgba[..., 3:] / 255
        rows.append(rgba[..., :3] * alpha + 255 * np.asarray(background) * (1 - alpha))
    row = np.hstack(rows)
    _write_rgb_png(row, path)


class Checks:
    """Collects the properties an example asserts; finish() exits 1 if any failed."""

    def __init__(self):
        self.failures = []

    def __call__(self, ok, what):
        print(("ok:     " if ok else "FAILED: ") + what)
        if not ok:
            self.failures.append(what)
        return ok

    def finish(self):
        if self.failures:
            print("%d check(s) failed" % len(self.failures))
            sys.exit(1)
        print("all checks passed")


def preset_centre(source):
    """Where vtkAnalyticPhantomSource's presets are centred: index Dimensions/2 + (0.31, -0.17,
    0.43), in world coordinates of the source's grid (origin, spacing, direction matrix)."""
    index = [0.5 * d + o for d, o in zip(source.GetDimensions(), (0.31, -0.17, 0.43))]
    direction = np.asarray(source.GetDirectionMatrix()).reshape(3, 3)
    return list(np.asarray(source.GetOrigin()) +
                direction @ (np.asarray(source.GetSpacing()) * index))


def write_png_grid(rows, path, background=(0.1, 0.1, 0.15)):
    """Writes rows of rendered images (lists of equally sized images; a short row is padded
    with the background) into one RGB PNG, the first row at the top."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    columns = max(len(r) for r in rows)
    h, w = None, None
    bands = []
    for row in rows:
        panels = []
        for image in row:
            rgba = array(image, "Color").astype(float)
            alpha = rgba[..., 3:] / 255
            panels.append(rgba[..., :3] * alpha + 255 * np.asarray(background) * (1 - alpha))
            h, w = panels[-1].shape[:2]
        panels += [np.ones((h, w, 3)) * 255 * np.asarray(background)] * (columns - len(panels))
        bands.append(np.hstack(panels))
    picture = np.vstack(bands[::-1])  # row 0 of an image is its bottom: the last band first
    _write_rgb_png(picture, path)


def _write_rgb_png(rgb, path):
    """Writes an H x W x 3 array (0..255, row 0 at the bottom) as a PNG."""
    out = vtkImageData()
    out.SetDimensions(rgb.shape[1], rgb.shape[0], 1)
    out.GetPointData().SetScalars(
        numpy_to_vtk(np.rint(rgb).astype(np.uint8).reshape(-1, 3), deep=True))
    writer = vtkPNGWriter()
    writer.SetInputData(out)
    writer.SetFileName(path)
    writer.Write()
    if writer.GetErrorCode() != 0:
        raise RuntimeError("could not write " + path)
    print("wrote", path)
