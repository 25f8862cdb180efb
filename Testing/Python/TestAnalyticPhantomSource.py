"""vtkAnalyticPhantomSource from Python: arrays, ground truth against hand-computed numbers,
and a bad parameter reported as an error with an empty output."""
import math
import sys

from attributedvolume import vtkAnalyticPhantomSource
from vtkmodules.util.misc import calldata_type
from vtkmodules.util.vtkConstants import VTK_STRING
from vtkmodules.vtkCommonCore import VTK_UNSIGNED_CHAR, VTK_UNSIGNED_SHORT, vtkCommand

failures = []


def check(condition, what):
    if not condition:
        failures.append(what)
        print("FAILED:", what)


def near(a, b, tol=1e-9):
    return abs(a - b) <= tol


class ErrorCatcher:
    """Records ErrorEvent messages (and keeps them off stderr)."""

    def __init__(self, *objects):
        self.messages = []

        @calldata_type(VTK_STRING)
        def on_error(caller, event, message):
            self.messages.append(message)

        self.callback = on_error  # keep it alive
        for obj in objects:
            obj.AddObserver(vtkCommand.ErrorEvent, on_error)


# A sphere of radius 16 voxels, centre at index 32 + (0.31, -0.17, 0.43) on the default 64^3 grid.
source = vtkAnalyticPhantomSource()
source.SetPresetToSphere(16.0)
source.SetLabelScalarType(VTK_UNSIGNED_SHORT)
source.Update()
image = source.GetOutput()
check(image.GetDimensions() == (64, 64, 64), "default dimensions")
gray = image.GetPointData().GetScalars()
labels = image.GetPointData().GetArray("Labels")
check(gray is not None and gray.GetName() == "Intensity", "gray array name")
check(labels is not None and labels.GetDataType() == VTK_UNSIGNED_SHORT, "label type")
lo, hi = gray.GetRange()
check(near(lo, 0.0, 1e-6) and near(hi, 200.0, 1e-6), "gray range %s" % ((lo, hi),))
check(labels.GetRange() == (0.0, 1.0), "label range")
total = sum(gray.GetTuple1(i) for i in range(gray.GetNumberOfTuples()))
check(near(total / 200.0 / (4.0 / 3.0 * math.pi * 16.0 ** 3), 1.0, 0.002), "partial volume")

c = (32.31, 31.83, 32.43)
check(near(source.SignedDistance(c, 1), -16.0), "distance at the centre")
check(near(source.SignedDistance((c[0] + 20.0, c[1], c[2]), 1), 4.0), "distance outside")
check(source.LabelAt(c) == 1, "label at the centre")

# Along x, offset 8 from the centre line: enters where x = cx - sqrt(16^2 - 8^2).
result = [0.0] * 8
origin = (c[0] - 30.0, c[1] + 8.0, c[2])
check(source.IntersectRay(origin, (1.0, 0.0, 0.0), 100.0, result) == 1, "ray hits")
expected_t = 30.0 - math.sqrt(192.0)
check(near(result[0], expected_t), "t = %r, expected %r" % (result[0], expected_t))
check(result[1] == 1.0, "hit label")
check(near(result[2], c[0] - math.sqrt(192.0)) and near(result[3], c[1] + 8.0), "hit point")
check(near(result[5], -math.sqrt(192.0) / 16.0) and near(result[6], 0.5) and near(result[7], 0.0),
      "hit normal %r" % (result[5:],))
check(source.IntersectRay(origin, (0.0, 1.0, 0.0), 100.0, result) == 0, "ray misses")
n = [0.0, 0.0, 0.0]
source.Normal((c[0], c[1] - 30.0, c[2]), 1, n)
check(near(n[1], -1.0), "normal below the sphere")

# Nested shells: radii 24, 16, 8 voxels; label 3 entered at 40 - 8 from 40 voxels away.
source.SetPresetToNestedShells()
far = (c[0] - 40.0, c[1], c[2])
check(source.IntersectRayWithLabel(far, (1.0, 0.0, 0.0), 100.0, 3, result) == 1
      and near(result[0], 32.0), "nested shells: label 3 at t = 32")
source.SetLabelScalarType(VTK_UNSIGNED_CHAR)
source.Update()
check(source.GetOutput().GetPointData().GetArray("Labels").GetRange() == (0.0, 3.0), "shell labels")

# A bad parameter: error message, empty output.
bad = vtkAnalyticPhantomSource()
bad.SetDimensions(16, 16, 16)
bad.AddSphere(1, 200.0, 8.0, 8.0, 8.0, -2.0)
catcher = ErrorCatcher(bad, bad.GetExecutive())
bad.Update()
check(any("sphere radius must be > 0" in m for m in catcher.messages),
      "error message, got %r" % (catcher.messages,))
check(bad.GetOutput().GetNumberOfPoints() == 0, "empty output after an error")

if failures:
    print("%d check(s) failed" % len(failures))
    sys.exit(1)
print("TestAnalyticPhantomSource.py: all checks passed")
