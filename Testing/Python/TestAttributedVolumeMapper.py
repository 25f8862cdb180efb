"""The mapper from Python: a phantom rendered headless, its values checked against the
phantom's exact ray intersections, statistics and errors readable, lights following the
camera."""
import math
import sys

from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkCommonCore import vtkCommand, vtkFloatArray
from vtkmodules.vtkCommonDataModel import vtkPlane
from vtkmodules.vtkCommonTransforms import vtkGeneralTransform, vtkTransform
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (factory overrides for vtkRenderer)

from attributedvolume import (vtkAnalyticPhantomSource, vtkAttributedObjectTable,
                              vtkAttributedVolumeMapper)

failures = []


def check(ok, what):
    if not ok:
        failures.append(what)
        print("FAILED:", what)


src = vtkAnalyticPhantomSource()
src.SetPresetToSphere(12.0)
src.Update()
table = vtkAttributedObjectTable()
table.SetObject(1, "sphere", 100, 255, 1.0, 0.8, 0.6)
mapper = vtkAttributedVolumeMapper()
mapper.SetInputConnection(src.GetOutputPort())
mapper.SetObjectTable(table)
volume = vtkVolume()
volume.SetMapper(mapper)
ren = vtkRenderer()
ren.AddVolume(volume)
c = src.GetOutput().GetCenter()
cam = ren.GetActiveCamera()
cam.ParallelProjectionOn()
cam.SetFocalPoint(c)
cam.SetPosition(c[0] - 100, c[1] + 20, c[2] + 30)
cam.SetViewUp(0, 0, 1)
cam.SetParallelScale(16)
ren.ResetCameraClippingRange()

image = vtkImageData()
check(mapper.RenderToImage(ren, volume, 64, 48, image) == 1, "RenderToImage succeeds")
check(image.GetDimensions() == (64, 48, 1), "image size")
pd = image.GetPointData()
for name in ("Color", "Position", "Normal", "Label", "Depth"):
    check(pd.GetArray(name) is not None, "array " + name)
labels = pd.GetArray("Label")
positions = pd.GetArray("Position")
hits = sum(1 for i in range(labels.GetNumberOfTuples()) if labels.GetValue(i) == 1)
check(hits > 500, "the sphere covers many pixels (%d)" % hits)
check(mapper.GetLastNumberOfRays() == 64 * 48, "one ray per pixel")
check(mapper.GetLastNumberOfHits() == hits, "hit counter")
check(mapper.GetLastKernelName().startswith("Reclassify"), mapper.GetLastKernelName())

# Every hit lies on the exact sphere within a tenth of a voxel.
worst = 0.0
for i in range(labels.GetNumberOfTuples()):
    if labels.GetValue(i):
        d = abs(src.SignedDistance(positions.GetTuple3(i), 1))
        worst = max(worst, d)
check(worst < 0.2, "largest position error %.3f voxel" % worst)

# The centre pixel agrees with the exact ray intersection.
result = [0.0] * 8
p = positions.GetTuple3(24 * 64 + 32)
dop = cam.GetDirectionOfProjection()
origin = [p[k] - 50 * dop[k] for k in range(3)]
check(src.IntersectRay(origin, dop, 200.0, result) == 1, "exact ray hits")
exact = result[2:5]
check(math.dist(exact, p) < 0.1, "centre pixel within 0.1 voxel of the exact hit: %s vs %s %s" % (exact, p, result))

# Bad input: an error event, no image.
errors = []
mapper.AddObserver(vtkCommand.ErrorEvent, lambda o, e: errors.append(e))
for bad in (-1.0, 0.0, float("nan"), float("inf")):
    errors.clear()
    mapper.SetSurfaceTolerance(bad)
    check(len(errors) == 1 and mapper.GetSurfaceTolerance() == 1e-3, "surface tolerance %g is refused" % bad)
    errors.clear()
    mapper.SetSampleDistance(bad)
    check(len(errors) == 1 and mapper.GetSampleDistance() == 1.0, "sample distance %g is refused (%g)"
          % (bad, mapper.GetSampleDistance()))
errors.clear()
table_errors = []
table.AddObserver(vtkCommand.ErrorEvent, lambda o, e: table_errors.append(e))
table.SetRange(1, 300, 10)  # lower > upper: the table refuses it and keeps [100, 255]
check(len(table_errors) == 1, "the table reports a reversed range")
r = [0.0, 0.0]
table.GetRange(1, r)
check(r == [100.0, 255.0], "the range is unchanged: %s" % r)
check(table.GetRange(1) == (100.0, 255.0) and table.GetColor(1) == (1.0, 0.8, 0.6)
      and len(table.GetMaterial(1)) == 4, "the getters also return their values (Python needed a list)")
check(mapper.RenderToImage(ren, volume, 8, 8, image) == 1, "renders again after the fix")

# Blend modes other than composite are refused, not ignored (the image was the composite one).
# A frame that fails reports no statistics of the frame before it.
hits_before = mapper.GetLastNumberOfHits()
errors.clear()
mapper.SetBlendModeToMaximumIntensity()
check(mapper.RenderToImage(ren, volume, 8, 8, image) == 0 and len(errors) == 1, "maximum intensity blending is refused")
check(hits_before > 0 and mapper.GetLastNumberOfHits() == 0 and mapper.GetLastNumberOfRays() == 0
      and mapper.GetLastKernelName() == "", "the failed frame's statistics are empty (%d hits before)" % hits_before)
mapper.SetBlendModeToComposite()
# A clipping range so wide (far / near = 1e18) that the projection's far plane is at infinity
# in double precision: an error, not an empty image.
saved_range = cam.GetClippingRange()
cam.ParallelProjectionOff()
ren.ResetCameraClippingRange()
check(mapper.RenderToImage(ren, volume, 16, 16, image) == 1, "a perspective frame")
perspective_hits = mapper.GetLastNumberOfHits()
errors.clear()
cam.SetClippingRange(1e-9, 1e9)
check(mapper.RenderToImage(ren, volume, 16, 16, image) == 0 and len(errors) == 1, "a far plane at infinity is refused")
cam.SetClippingRange(1e-8, 1e8)  # far / near = 1e16 still renders
check(mapper.RenderToImage(ren, volume, 16, 16, image) == 1 and perspective_hits > 0
      and abs(mapper.GetLastNumberOfHits() - perspective_hits) <= 2,
      "a clipping range of 1e16 renders the hits of the automatic one (%d, %d)"
      % (mapper.GetLastNumberOfHits(), perspective_hits))
cam.ParallelProjectionOn()
cam.SetClippingRange(saved_range)
check(mapper.RenderToImage(ren, volume, 8, 8, image) == 1 and mapper.GetLastNumberOfHits() == hits_before
      and mapper.GetLastKernelName() != "", "composite renders again, with its statistics")
errors.clear()
check(mapper.RenderToImage(ren, volume, 0, 8, image) == 0 and len(errors) == 1 and mapper.GetLastNumberOfHits() == 0
      and mapper.GetLastKernelName() == "", "an empty image size is refused, and reports no statistics either")
errors.clear()

# The colour ellipsoid along the R, G, B axes: Python cannot pass the C++ null axes (None is
# not 9 values), so there is an overload without them.
table.SetObject(7, "by colour", 0, 1, 1, 1, 1)
table.SetColorEllipsoid(7, [200.0, 100.0, 50.0], [10.0, 20.0, 30.0])
check(table.GetColorClassified(7) and len(table_errors) == 1, "colour ellipsoid without axes")
table.ClearColorEllipsoid(7)
table.RemoveObject(7)

# Headlights and camera lights follow the camera in a headless frame too (the renderer moves
# them only in a window frame), and the user's lights are not changed.
from vtkmodules.vtkRenderingCore import vtkLight


def values_of(image, name):
    a = image.GetPointData().GetArray(name)
    return [a.GetValue(i) for i in range(a.GetNumberOfValues())]


def colors(renderer):
    out = vtkImageData()
    check(mapper.RenderToImage(renderer, volume, 32, 24, out) == 1, "RenderToImage with lights")
    return values_of(out, "Color")


def renderer_with(*lights):
    r = vtkRenderer()
    r.SetActiveCamera(cam)
    for light in lights:
        r.AddLight(light)
    return r


automatic = colors(renderer_with())  # the mapper's own headlight at the camera
# A light that is on with intensity 0 is a light (VTK's renderer then creates no headlight):
# ambient light only, as with a light too faint to count; it used to be the full headlight.
dark, faint = vtkLight(), vtkLight()
dark.SetIntensity(0)
faint.SetIntensity(1e-30)
check(colors(renderer_with(dark)) == colors(renderer_with(faint)) != automatic,
      "a light of intensity 0 leaves ambient light only")
headlight = vtkLight()
headlight.SetLightTypeToHeadlight()  # at vtkLight's default (0, 0, 1) until it follows
check(colors(renderer_with(headlight)) == automatic, "a headlight is at the camera")
check(headlight.GetPosition() == (0.0, 0.0, 1.0), "the headlight itself is unchanged")
camera_light = vtkLight()
camera_light.SetLightTypeToCameraLight()
camera_light.SetPosition(1, 1, 1)  # camera coordinates: above, right, toward the viewer
scene_light = vtkLight()
scene_light.SetLightTypeToSceneLight()
scene_light.SetPosition(1, 1, 1)
scene_light.SetTransformMatrix(cam.GetCameraLightTransformMatrix())
lit = colors(renderer_with(camera_light))
check(lit == colors(renderer_with(scene_light)), "a camera light is placed by the camera")
check(lit != automatic, "the camera light is not the headlight")
cam.Azimuth(60)
cam.OrthogonalizeViewUp()
ren.ResetCameraClippingRange()
check(colors(renderer_with(headlight)) == colors(renderer_with()), "the headlight follows the camera")
scene_light.SetTransformMatrix(cam.GetCameraLightTransformMatrix())
check(colors(renderer_with(camera_light)) == colors(renderer_with(scene_light)), "so does the camera light")

# vtkVolumeMapper's scalar selection is honoured (it was ignored: the active scalars drawn).
from vtkmodules.vtkCommonCore import vtkUnsignedCharArray
selected = vtkImageData()
selected.ShallowCopy(src.GetOutput())
zero = vtkUnsignedCharArray()
zero.SetName("Zero")
zero.SetNumberOfTuples(selected.GetNumberOfPoints())
zero.Fill(0)
selected.GetPointData().AddArray(zero)


def mapper_of(image):
    """A mapper of the test's table for an image, and its volume."""
    m = vtkAttributedVolumeMapper()
    m.SetInputData(image)
    m.SetObjectTable(table)
    v = vtkVolume()
    v.SetMapper(m)
    return m, v


picky, picky_volume = mapper_of(selected)
picky_errors = []
picky.AddObserver(vtkCommand.ErrorEvent, lambda o, e: picky_errors.append(e))
out = vtkImageData()
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 1 and picky.GetLastNumberOfHits() > 50,
      "the active scalars: the sphere")
active_hits = picky.GetLastNumberOfHits()
picky.SetScalarModeToUsePointFieldData()
picky.SelectScalarArray("Zero")
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 1 and picky.GetLastNumberOfHits() == 0,
      "the selected all-zero array: nothing (%d hits)" % picky.GetLastNumberOfHits())
picky.SelectScalarArray(selected.GetPointData().GetScalars().GetName())
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 1 and picky.GetLastNumberOfHits() == active_hits,
      "the active scalars selected by name: the sphere again")
picky.SetScalarModeToUseCellData()
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 0 and len(picky_errors) == 1,
      "cell data refused with an error")
# So is cell data asked for by SetInputArrayToProcess (the point array of that name was drawn).
from vtkmodules.vtkCommonDataModel import vtkDataObject
picky.SetScalarModeToDefault()
picky.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_CELLS, "Zero")
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 0 and len(picky_errors) == 2,
      "input array 0 of the cells refused with an error")
picky.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "Zero")
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 1 and picky.GetLastNumberOfHits() == 0,
      "input array 0 of the points: the all-zero array")
# An array that is not there is named in the error (it said "no active scalars").
from vtkmodules.util.misc import calldata_type
from vtkmodules.vtkCommonCore import VTK_STRING
picky_messages = []


@calldata_type(VTK_STRING)
def keep_message(caller, event, message):
    picky_messages.append(message)


picky.AddObserver(vtkCommand.ErrorEvent, keep_message)
picky.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "Missing")
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 0 and len(picky_errors) == 3
      and '"Missing"' in picky_messages[-1], "a missing input array 0 is an error that names it: %s" % picky_messages)
# A gray array of several components is an error (component 0 was read silently).
triple = vtkUnsignedCharArray()
triple.SetName("Triple")
triple.SetNumberOfComponents(3)
triple.SetNumberOfTuples(selected.GetNumberOfPoints())
triple.Fill(200)
selected.GetPointData().AddArray(triple)
picky.SetInputArrayToProcess(0, 0, 0, vtkDataObject.FIELD_ASSOCIATION_POINTS, "Triple")
check(picky.RenderToImage(ren, picky_volume, 32, 24, out) == 0 and len(picky_errors) == 4,
      "a gray array of 3 components is an error")

# Very anisotropic voxels (1 x 1 x 1e-4) seen from inside: the automatic sample distance stays
# above what a ray may take along the volume (it fell to voxel / 32 and the frame was refused).
from vtkmodules.vtkCommonCore import VTK_UNSIGNED_CHAR
flat = vtkImageData()
flat.SetDimensions(32, 32, 32)
flat.SetSpacing(1, 1, 1e-4)
flat.AllocateScalars(VTK_UNSIGNED_CHAR, 1)
flat_gray = flat.GetPointData().GetScalars()
flat_labels = vtkUnsignedCharArray()
flat_labels.SetName("Labels")
flat_labels.SetNumberOfTuples(32 ** 3)
for t in range(32 ** 3):
    inside = 10 <= t % 32 < 22 and 10 <= t // 32 % 32 < 22
    flat_gray.SetValue(t, 200 if inside else 0)
    flat_labels.SetValue(t, 1 if inside else 0)
flat.GetPointData().AddArray(flat_labels)
flat_mapper, flat_volume = mapper_of(flat)
flat_renderer = vtkRenderer()
flat_renderer.AddVolume(flat_volume)
centre = flat.GetCenter()
flat_camera = flat_renderer.GetActiveCamera()
flat_camera.SetPosition(centre)
flat_camera.SetFocalPoint(centre[0], centre[1] + 10, centre[2])
flat_camera.SetViewUp(0, 0, 1)
flat_camera.SetClippingRange(0.001, 1000)
check(flat_mapper.RenderToImage(flat_renderer, flat_volume, 16, 16, out) == 1, "anisotropic voxels from inside render")
check(flat_mapper.GetLastSampleDistance() >= math.sqrt(2 * 31 ** 2) / 2 ** 23,
      "the sample distance %g stays above the diagonal / 2^23" % flat_mapper.GetLastSampleDistance())

# A clipping plane's transform (vtkImplicitFunction: world points are mapped into the plane's
# coordinates) moves the cut; it used to be ignored. The sphere of the first scene, cut at its
# centre along +x: the hits keep x >= the plane's x in world coordinates.
def hit_xs(image):
    labels = image.GetPointData().GetArray("Label")
    positions = image.GetPointData().GetArray("Position")
    return [positions.GetTuple3(p)[0] for p in range(labels.GetNumberOfTuples()) if labels.GetValue(p)]


cut = vtkPlane()
cut.SetOrigin(c)
cut.SetNormal(1, 0, 0)
mapper.AddClippingPlane(cut)
check(mapper.RenderToImage(ren, volume, 64, 48, out) == 1, "a clipping plane")
plain_cut = min(hit_xs(out))
shift = vtkTransform()
shift.Translate(-5, 0, 0)  # plane coordinates = world - 5: the plane is at world x = c + 5
cut.SetTransform(shift)
check(mapper.RenderToImage(ren, volume, 64, 48, out) == 1, "a clipping plane with a transform")
moved_cut = min(hit_xs(out))
check(abs(plain_cut - c[0]) < 1e-6 and abs(moved_cut - (c[0] + 5)) < 1e-6,
      "the plane's transform moves the cut: %g -> %g (centre %g)" % (plain_cut, moved_cut, c[0]))
# A rotation with an anisotropic scale as well: every hit is on the kept side of the function
# VTK evaluates (vtkPlane.FunctionValue applies the transform), and the cut face lies on it.
turn = vtkTransform()  # about the centre, which stays on the plane
turn.Translate(c)
turn.RotateWXYZ(35, 0.3, 1, 0.2)
turn.Scale(1.5, 0.7, 1.2)
turn.Translate(-c[0], -c[1], -c[2])
cut.SetTransform(turn)
check(mapper.RenderToImage(ren, volume, 64, 48, out) == 1, "a clipping plane with a rotation and a scale")
labels_out, positions_out = out.GetPointData().GetArray("Label"), out.GetPointData().GetArray("Position")
values = [cut.FunctionValue(positions_out.GetTuple3(p)) for p in range(labels_out.GetNumberOfTuples())
          if labels_out.GetValue(p)]
on_face = sum(1 for v in values if abs(v) < 1e-9)
check(len(values) > 300 and min(values) > -1e-9 and on_face > 100,
      "hits on the kept side of the transformed plane: %d hits, least value %g, %d on the cut face"
      % (len(values), min(values) if values else 0, on_face))
general = vtkGeneralTransform()
general.Translate(-5, 0, 0)
cut.SetTransform(general)
errors.clear()
check(mapper.RenderToImage(ren, volume, 8, 8, out) == 0 and len(errors) == 1, "a non-linear plane transform is refused")
mapper.RemoveAllClippingPlanes()

# Values written in place and announced by the image's Modified() (SetScalarComponentFromDouble
# does not touch the array's MTime) are drawn as a new mapper draws them. The mapper kept the
# empty-space skipping of the old values: what appeared where nothing had been was not drawn.
edited = vtkImageData()
edited.DeepCopy(src.GetOutput())
edited_table = vtkAttributedObjectTable()
edited_table.DeepCopy(table)
edited_table.SetObject(0, "background above 150", 150, 255, 0.5, 0.5, 1.0)  # none at first
edited_mapper, edited_volume = mapper_of(edited)
edited_mapper.SetObjectTable(edited_table)
before, after, fresh = vtkImageData(), vtkImageData(), vtkImageData()
check(edited_mapper.RenderToImage(ren, edited_volume, 32, 24, before) == 1, "the copy renders")
builds = edited_mapper.GetNumberOfDataBuilds()
check(edited_mapper.RenderToImage(ren, edited_volume, 32, 24, before) == 1
      and edited_mapper.GetNumberOfDataBuilds() == builds, "an unchanged image is not rebuilt")
hits_before_edit = edited_mapper.GetLastNumberOfHits()
dims = edited.GetDimensions()
for z in range(dims[2]):
    for y in range(dims[1]):
        for x in range(dims[0] // 2):
            edited.SetScalarComponentFromDouble(x, y, z, 0, 200.0)  # a bright background half
edited.Modified()
check(edited_mapper.RenderToImage(ren, edited_volume, 32, 24, after) == 1, "the edited image renders")
new_mapper, new_volume = mapper_of(edited)
new_mapper.SetObjectTable(edited_table)
check(new_mapper.RenderToImage(ren, new_volume, 32, 24, fresh) == 1, "a new mapper renders it")
check(values_of(after, "Color") == values_of(fresh, "Color") != values_of(before, "Color")
      and edited_mapper.GetLastNumberOfHits() != hits_before_edit,
      "the in-place edit is drawn (%d hits, %d before, a new mapper %d)"
      % (edited_mapper.GetLastNumberOfHits(), hits_before_edit, new_mapper.GetLastNumberOfHits()))

# So are labels written in place (SetValue leaves the array's MTime, and VTK's cached range of
# it, as they were): a label beyond the old range was read outside the label lookup (not drawn,
# or a crash for a large one).
edited_labels = edited.GetPointData().GetArray("Labels")
edited_table.SetObject(9, "relabelled sphere", 100, 255, 0.2, 0.9, 0.2)
edited_table.SetVisibility(0, False)  # the bright background half hid the sphere
for t in range(edited_labels.GetNumberOfTuples()):
    if edited_labels.GetValue(t) == 1:
        edited_labels.SetValue(t, 9)
edited.Modified()
check(edited_mapper.RenderToImage(ren, edited_volume, 32, 24, after) == 1, "the relabelled image renders")
new_mapper, new_volume = mapper_of(edited)  # new after the change: not one that saw the old labels
new_mapper.SetObjectTable(edited_table)
check(new_mapper.RenderToImage(ren, new_volume, 32, 24, fresh) == 1, "so does a new mapper")
relabelled = values_of(after, "Label")
check(9 in relabelled and values_of(after, "Color") == values_of(fresh, "Color"),
      "labels written in place are drawn (labels %s)" % sorted(set(relabelled)))

# A colour-ellipsoid object whose boundary is its labels', not its colour's (a uniform colour
# inside the ellipsoid), on a gray ramp: (a) after a hidden gray object whose range holds every
# value, the overlap's rule 3 puts it where the two labels' indicators meet, x = 19.5; (b) after
# label 0, the indicator's 0.5 level, x = 21.5. At every sample distance, with the indicator's
# normal (-1, 0, 0). It used to be the sample before, or the first sample inside, and a flat
# colour field gave it no normal at all.
def colour_scene(labels_of):
    im = vtkImageData()
    im.SetDimensions(40, 12, 12)
    gray = vtkFloatArray()
    gray.SetName("Gray")
    lab = vtkUnsignedCharArray()
    lab.SetName("Labels")
    rgb = vtkUnsignedCharArray()
    rgb.SetName("RGB")
    rgb.SetNumberOfComponents(3)
    n = 40 * 12 * 12
    for a in (gray, lab, rgb):
        a.SetNumberOfTuples(n)
    for t in range(n):
        gray.SetValue(t, 4.0 * (t % 40))
        lab.SetValue(t, labels_of(t % 40))
        rgb.SetTuple3(t, 200, 100, 100)
    for a in (gray, lab, rgb):
        im.GetPointData().AddArray(a)
    im.GetPointData().SetActiveScalars("Gray")
    return im


colour_table = vtkAttributedObjectTable()
colour_table.SetObject(1, "colour", 0, 1, 1, 0, 0)
colour_table.SetColorEllipsoid(1, [200.0, 100.0, 100.0], [30.0, 30.0, 30.0])
colour_table.SetObject(2, "gray", -1e9, 1e9, 0, 1, 0)
colour_table.SetVisibility(2, False)
colour_renderer = vtkRenderer()
colour_camera = colour_renderer.GetActiveCamera()
colour_camera.ParallelProjectionOn()
colour_camera.SetFocalPoint(30, 5.6, 5.45)
colour_camera.SetPosition(-3, 5.5, 5.5)
colour_camera.SetViewUp(0, 0, 1)
colour_camera.SetParallelScale(3)
colour_camera.SetClippingRange(0.5, 60)
for name, labels_of, truth in (("after a hidden gray object", lambda x: 1 if x >= 20 else 2, 19.5),
                               ("after label 0", lambda x: 1 if x >= 22 else 0, 21.5)):
    colour_mapper = vtkAttributedVolumeMapper()
    colour_mapper.SetInputData(colour_scene(labels_of))
    colour_mapper.SetLabelArrayName("Labels")
    colour_mapper.SetColorArrayName("RGB")
    colour_mapper.SetObjectTable(colour_table)
    colour_mapper.AutoAdjustSampleDistancesOff()
    colour_volume = vtkVolume()
    colour_volume.SetMapper(colour_mapper)
    for dt in (0.5, 0.37, 0.25, 0.1):
        colour_mapper.SetSampleDistance(dt)
        out = vtkImageData()
        check(colour_mapper.RenderToImage(colour_renderer, colour_volume, 8, 8, out) == 1, "the colour scene renders")
        xs = hit_xs(out)
        normals = out.GetPointData().GetArray("Normal")
        worst = max(abs(normals.GetTuple3(p)[0] + 1) for p in range(normals.GetNumberOfTuples()))
        check(len(xs) == 64 and max(abs(x - truth) for x in xs) < 2e-3 and worst < 1e-4
              and colour_mapper.GetLastNumberOfZeroGradients() == 0,
              "colour object %s at dt %g: x in [%.4f, %.4f] (truth %g), normal x off by %.2g, %d flat"
              % (name, dt, min(xs), max(xs), truth, worst, colour_mapper.GetLastNumberOfZeroGradients()))

# Render with no renderer: an error, not a crash (vtkVolume always passes one).
errors.clear()
mapper.Render(None, volume)
check(len(errors) == 1, "Render without a renderer is refused")

if failures:
    print("%d failure(s)" % len(failures))
    sys.exit(1)
print("all checks passed")
