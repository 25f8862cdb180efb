"""An interactive viewer of vtkAttributedVolumeMapper: the Colin27 head with the AAL atlas (or,
with --phantom or without mricron-data, the nested-shells phantom) in a vtkRenderWindow with a
trackball camera. Keys: m toggles classical (voxel DDA) / reclassified rendering, 1-9 toggle
the first nine objects of the legend, a shows all; a left click (without dragging) names the
structure under the mouse (vtkAttributedVolumeMapper.Pick). While the camera moves the mapper
lowers its image sample distance to keep the interactor's desired update rate.

--test (ctest, under xvfb-run) renders, presses m, 1 and a through the key handler, clicks the
window centre (before the first frame, then before and after hiding the first object) and a
corner through the click handler, checks the names shown and the picked points, checks that a
high desired update rate coarsens the image, writes viewer.png (a screenshot) and exits
without starting the event loop.

  python3 viewer.py [--phantom] [--size PIXELS] [--rate FPS] [--test --output DIR]
"""
import argparse
import os
import sys

from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkInteractionStyle import vtkInteractorStyleTrackballCamera
from vtkmodules.vtkRenderingCore import (vtkRenderer, vtkRenderWindow,
                                         vtkRenderWindowInteractor, vtkTextActor,
                                         vtkWindowToImageFilter)
import vtkmodules.vtkRenderingFreeType  # noqa: F401  (text rendering)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (OpenGL render window)

import avol_scenes as scenes

MODES = {0: "reclassification", 1: "classical voxel DDA"}
LINE = 16  # pixels per legend line


class Viewer:
    """The scene, the legend and the handlers of keys and clicks."""

    def __init__(self, phantom, size):
        if phantom:
            source, self.table = scenes.shells_scene()
            self.mapper, self.volume = scenes.phantom_volume(source, self.table)
            view, distance = "anterior", 180
        else:
            self.mapper, self.volume, self.table = scenes.head_scene()
            view, distance = "left", 600
        self.renderer = vtkRenderer()
        self.renderer.SetBackground(0.1, 0.1, 0.15)
        self.renderer.AddVolume(self.volume)
        camera = self.renderer.GetActiveCamera()
        scenes.look_from(camera, scenes.volume_centre(self.volume), view, distance)
        camera.SetViewAngle(30)
        if not phantom:
            camera.Azimuth(-35)
            camera.Elevation(15)
        self.renderer.ResetCameraClippingRange()
        self.window = vtkRenderWindow()
        self.window.SetSize(size, size)
        self.window.SetWindowName("AttributedVolume viewer")
        self.window.AddRenderer(self.renderer)

        self.legend = []
        for i in range(min(9, self.table.GetNumberOfObjects())):
            line = vtkTextActor()
            line.GetTextProperty().SetFontSize(13)
            line.SetDisplayPosition(8, size - (i + 1) * LINE - 4)
            self.renderer.AddActor2D(line)
            self.legend.append(line)
        self.status = vtkTextActor()
        self.status.GetTextProperty().SetFontSize(13)
        self.status.SetDisplayPosition(8, 8)
        self.picked = vtkTextActor()
        self.picked.GetTextProperty().SetFontSize(15)
        self.picked.GetTextProperty().SetColor(1, 1, 0.6)
        self.picked.SetDisplayPosition(8, 8 + LINE + 4)
        self.picked.SetInput("click a structure to name it")
        self.renderer.AddActor2D(self.status)
        self.renderer.AddActor2D(self.picked)
        self.update_text()

    def update_text(self):
        for i, line in enumerate(self.legend):
            label = self.table.GetLabel(i)
            visible = self.table.GetVisibility(label)
            rgb = [0.0, 0.0, 0.0]
            self.table.GetColor(label, rgb)
            line.SetInput("%d  %s%s" % (i + 1, self.table.GetName(label),
                                        "" if visible else "  (hidden)"))
            line.GetTextProperty().SetColor(rgb if visible else (0.5, 0.5, 0.5))
        self.status.SetInput("%s   m: mode  1-9: toggle  a: all  click: name"
                             % MODES[self.mapper.GetRenderMode()])

    def key(self, key):
        """Handles a key; returns False if it is not one of the viewer's."""
        if key == "m":
            if self.mapper.GetRenderMode() == self.mapper.RECLASSIFY:
                self.mapper.SetRenderModeToVoxelDDA()
            else:
                self.mapper.SetRenderModeToReclassify()
        elif key == "a":
            self.table.SetAllVisible(True)
        elif len(key) == 1 and key in "123456789" and int(key) <= len(self.legend):
            label = self.table.GetLabel(int(key) - 1)
            self.table.SetVisibility(label, not self.table.GetVisibility(label))
        else:
            return False
        self.update_text()
        self.window.Render()
        return True

    def click(self, x, y):
        """Names the structure drawn at display pixel (x, y); returns the mapper's label."""
        label = self.mapper.Pick(self.renderer, x, y)
        if label < 0:
            self.picked.SetInput("nothing rendered yet")
        elif self.mapper.GetPickedHit():
            p = self.mapper.GetPickedPosition()
            self.picked.SetInput("%s  (label %d, at %.1f, %.1f, %.1f)" % (
                self.mapper.GetPickedName(), self.mapper.GetPickedLabel(), p[0], p[1], p[2]))
        else:
            self.picked.SetInput("no structure here")
        self.window.Render()
        return label


def interact(viewer, rate):
    """Runs the event loop: keys to Viewer.key, clicks (a press and release without a drag) to
    Viewer.click, everything else to the trackball camera."""
    interactor = vtkRenderWindowInteractor()
    interactor.SetRenderWindow(viewer.window)
    interactor.SetDesiredUpdateRate(rate)
    style = vtkInteractorStyleTrackballCamera()
    interactor.SetInteractorStyle(style)
    pressed = []

    def on_char(obj, event):
        if not viewer.key(interactor.GetKeySym()):
            style.OnChar()

    def on_press(obj, event):
        pressed[:] = interactor.GetEventPosition()
        style.OnLeftButtonDown()

    def on_release(obj, event):
        style.OnLeftButtonUp()
        x, y = interactor.GetEventPosition()
        if pressed and abs(x - pressed[0]) + abs(y - pressed[1]) <= 2:
            viewer.click(x, y)

    # An observer on the style replaces its own handler of that event.
    style.AddObserver("CharEvent", on_char)
    style.AddObserver("LeftButtonPressEvent", on_press)
    style.AddObserver("LeftButtonReleaseEvent", on_release)
    interactor.Initialize()
    viewer.window.Render()
    interactor.Start()


def self_test(viewer, output):
    """The --test run: key and click handlers on a real window, then a screenshot."""
    check = scenes.Checks()
    mapper, table = viewer.mapper, viewer.table
    w, h = viewer.window.GetSize()
    check(viewer.click(w // 2, h // 2) == -1 and
          viewer.picked.GetInput() == "nothing rendered yet", "a click before the first frame")
    check(mapper.GetLastNumberOfHits() > 0, "the first frame hits %d rays"
          % mapper.GetLastNumberOfHits())
    viewer.key("m")
    check(mapper.GetRenderMode() == mapper.VOXEL_DDA and
          mapper.GetLastKernelName() == "VoxelDDA",
          "m: classical (%s)" % mapper.GetLastKernelName())
    viewer.key("m")
    check(mapper.GetRenderMode() == mapper.RECLASSIFY and
          mapper.GetLastKernelName().startswith("Reclassify"),
          "m again: reclassification (%s)" % mapper.GetLastKernelName())

    # The centre: an object of the table, its name shown, its point under the pixel; after
    # hiding the first object (the skin, label 0, or the outer shell), the one beneath it.
    first = table.GetLabel(0)
    for hide in (False, True):
        if hide:
            viewer.key("1")
            check(not table.GetVisibility(first) and "(hidden)" in viewer.legend[0].GetInput(),
                  "1: %s hidden" % table.GetName(first))
        label = viewer.click(w // 2, h // 2)
        name = mapper.GetPickedName()
        print("picked at the centre: label %d, %r, shown as %r"
              % (label, name, viewer.picked.GetInput()))
        check(mapper.GetPickedHit() and table.HasLabel(label) and table.GetVisibility(label),
              "the centre shows a visible object of the table (label %d)" % label)
        check((label != first) == hide, "it is %sthe first object" % ("not " if hide else ""))
        check(mapper.GetPickedLabel() == label and name == table.GetName(label),
              "GetPickedName is the table's name of the label (%r)" % name)
        check(bool(name) and viewer.picked.GetInput().startswith(name), "the name is shown")
        p = mapper.GetPickedPosition()
        viewer.renderer.SetWorldPoint(p[0], p[1], p[2], 1.0)
        viewer.renderer.WorldToDisplay()
        d = viewer.renderer.GetDisplayPoint()
        check(abs(d[0] - w // 2) <= 1.5 and abs(d[1] - h // 2) <= 1.5,
              "the picked point projects to the clicked pixel (%.1f, %.1f)" % (d[0], d[1]))
        n = mapper.GetPickedNormal()
        check(abs(sum(c * c for c in n) - 1) < 1e-3, "the picked normal is a unit vector")
    label = viewer.click(2, h - 2)
    check(label == 0 and not mapper.GetPickedHit() and
          viewer.picked.GetInput() == "no structure here", "a corner shows no structure")

    # Interactive level of detail: a demanding update rate coarsens the image, a still frame
    # is at full resolution again.
    viewer.window.SetDesiredUpdateRate(1000)
    viewer.window.Render()
    coarse = mapper.GetLastImageSampleDistance()
    viewer.window.SetDesiredUpdateRate(0.0001)
    viewer.window.Render()
    check(coarse > 1 and mapper.GetLastImageSampleDistance() == 1,
          "image sample distance %.2f at 1000 frames/s, %.2f still"
          % (coarse, mapper.GetLastImageSampleDistance()))

    viewer.key("a")
    check(all(table.GetVisibility(table.GetLabel(i)) for i in range(table.GetNumberOfObjects())),
          "a: every object visible")
    path = os.path.join(output, "viewer.png")
    os.makedirs(output, exist_ok=True)
    grab = vtkWindowToImageFilter()
    grab.SetInput(viewer.window)
    grab.Update()
    writer = vtkPNGWriter()
    writer.SetInputConnection(grab.GetOutputPort())
    writer.SetFileName(path)
    writer.Write()
    print("wrote", path)
    check.finish()


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--phantom", action="store_true",
                        help="show the nested-shells phantom (the default without mricron-data)")
    parser.add_argument("--size", type=int, default=700, help="window size (default 700)")
    parser.add_argument("--rate", type=float, default=15,
                        help="desired frames per second while interacting (default 15)")
    parser.add_argument("--test", action="store_true",
                        help="run the self-test instead of the event loop")
    parser.add_argument("--output", default="out", help="folder of viewer.png (--test)")
    args = parser.parse_args()
    phantom = args.phantom or not scenes.head_available()
    if phantom and not args.phantom:
        print("mricron-data not installed: showing the phantom")
    viewer = Viewer(phantom, args.size)
    if args.test:
        if not hasattr(viewer.mapper, "Pick"):
            print("FAILED: this build's vtkAttributedVolumeMapper has no Pick(): picking cannot "
                  "be tested")
            sys.exit(1)
        self_test(viewer, args.output)
    else:
        interact(viewer, args.rate)


if __name__ == "__main__":
    main()
