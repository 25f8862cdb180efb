"""Intermixing polygonal geometry with the volume: a vtkCylinderSource probe (an opaque actor)
enters the nested-shells phantom, rendered together with it in a vtkRenderWindow (the mapper
draws its image with a depth per pixel). Writes intermix.png, a screenshot of the window.

Checks depth-correct compositing both ways against two references of the same camera, the
probe alone (the window without the volume) and the volume alone (RenderToImage):
  - where the probe is in front of the outer shell, the window shows the probe's colour and
    keeps the probe's depth;
  - where the probe is inside the phantom (behind the shell's surface), the window shows the
    volume's colour and depth: the probe is hidden;
first at the pixel of each kind with the largest depth margin, then over all the pixels of
each kind away from silhouettes.

  python3 intermix_probe.py [--output DIR] [--size PIXELS]
"""
import argparse
import os

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkFloatArray, vtkUnsignedCharArray
from vtkmodules.vtkFiltersSources import vtkCylinderSource
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkRenderingCore import (vtkActor, vtkPolyDataMapper, vtkRenderer,
                                         vtkRenderWindow, vtkWindowToImageFilter)
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (OpenGL render window and mappers)

import avol_scenes as scenes

PROBE_COLOR = (0.2, 0.5, 0.95)


def read_window(window):
    """The window's RGB (uint8, h x w x 3) and depth (float, h x w), row 0 at the bottom."""
    w, h = window.GetSize()
    rgb, z = vtkUnsignedCharArray(), vtkFloatArray()
    window.GetPixelData(0, 0, w - 1, h - 1, 1, rgb, 0)
    window.GetZbufferData(0, 0, w - 1, h - 1, z)
    return vtk_to_numpy(rgb).reshape(h, w, 3).astype(int), vtk_to_numpy(z).reshape(h, w)


def interior(mask, r=2):
    """The pixels of mask whose (2r+1)^2 neighbourhood is all in mask."""
    out = mask.copy()
    h, w = mask.shape
    for dy in range(-r, r + 1):
        for dx in range(-r, r + 1):
            shifted = np.zeros_like(mask)
            shifted[max(dy, 0):h + min(dy, 0), max(dx, 0):w + min(dx, 0)] = \
                mask[max(-dy, 0):h + min(-dy, 0), max(-dx, 0):w + min(-dx, 0)]
            out &= shifted
    return out


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="out", help="folder of intermix.png (default out)")
    parser.add_argument("--size", type=int, default=512, help="window size (default 512)")
    args = parser.parse_args()

    source, table = scenes.shells_scene()
    mapper, volume = scenes.phantom_volume(source, table)
    c = source.GetOutput().GetCenter()
    # The probe: a cylinder (axis y) through the outer shell (radius 24) where it faces the
    # camera, at 45 degrees to the surface: its near half outside, its far half inside.
    toward_camera = np.array([20.0, -120.0, 40.0]) / np.linalg.norm([20.0, -120.0, 40.0])
    across = np.array([1.0, 0.0, 0.0]) - toward_camera[0] * toward_camera
    axis = across / np.linalg.norm(across) - toward_camera
    axis /= np.linalg.norm(axis)
    cylinder = vtkCylinderSource()
    cylinder.SetRadius(3)
    cylinder.SetHeight(50)
    cylinder.SetResolution(32)
    probe_mapper = vtkPolyDataMapper()
    probe_mapper.SetInputConnection(cylinder.GetOutputPort())
    probe = vtkActor()
    probe.SetMapper(probe_mapper)
    probe.GetProperty().SetColor(PROBE_COLOR)
    probe.SetPosition(np.asarray(c) + 24 * toward_camera)
    probe.RotateWXYZ(np.degrees(np.arccos(axis[1])), *np.cross([0.0, 1.0, 0.0], axis))

    renderer = vtkRenderer()
    renderer.SetBackground(0.1, 0.1, 0.15)
    renderer.AddActor(probe)
    renderer.AddVolume(volume)
    camera = renderer.GetActiveCamera()
    camera.SetFocalPoint(c)
    camera.SetPosition(np.asarray(c) + np.linalg.norm([20.0, -120.0, 40.0]) * toward_camera)
    camera.SetViewUp(0, 0, 1)
    camera.SetViewAngle(30)
    renderer.ResetCameraClippingRange()
    window = vtkRenderWindow()
    window.SetSize(args.size, args.size)
    window.SetMultiSamples(0)
    window.AddRenderer(renderer)
    check = scenes.Checks()

    # References: the probe alone, the volume alone, then the scene.
    volume.VisibilityOff()
    window.Render()
    probe_rgb, probe_z = read_window(window)
    volume.VisibilityOn()
    window.Render()
    w, h = window.GetSize()
    alone = scenes.render_image(mapper, renderer, volume, w, h)
    volume_rgb = scenes.array(alone, "Color")[..., :3].astype(int)
    volume_z = scenes.array(alone, "Depth")
    scene_rgb, scene_z = read_window(window)

    in_front = interior((probe_z < volume_z - 1e-3) & (volume_z < 1))
    hidden = interior((volume_z < probe_z - 1e-3) & (probe_z < 1))
    print("probe in front of the phantom: %d pixels, probe hidden inside it: %d pixels"
          % (in_front.sum(), hidden.sum()))
    if not (check(in_front.sum() > 100, "the probe is in front of the outer shell somewhere")
            and check(hidden.sum() > 100, "the probe is behind the shell's surface somewhere")):
        check.finish()

    def worst_colour(mask, reference):
        return np.abs(scene_rgb[mask] - reference[mask]).max(axis=-1)

    margin = np.where(in_front, volume_z - probe_z, -1)
    p = np.unravel_index(np.argmax(margin), margin.shape)
    print("probe pixel %s: window rgb %s depth %.5f; probe alone %s %.5f; volume depth %.5f"
          % ((p[1], p[0]), scene_rgb[p], scene_z[p], probe_rgb[p], probe_z[p], volume_z[p]))
    check(np.abs(scene_rgb[p] - probe_rgb[p]).max() <= 2, "the probe's colour where it is in front")
    check(scene_rgb[p][2] > scene_rgb[p][0] + 40, "that colour is the probe's blue")
    check(abs(scene_z[p] - probe_z[p]) < 1e-6, "the probe's depth where it is in front")
    margin = np.where(hidden, probe_z - volume_z, -1)
    q = np.unravel_index(np.argmax(margin), margin.shape)
    print("hidden pixel %s: window rgb %s depth %.5f; volume alone %s %.5f; probe depth %.5f"
          % ((q[1], q[0]), scene_rgb[q], scene_z[q], volume_rgb[q], volume_z[q], probe_z[q]))
    check(np.abs(scene_rgb[q] - volume_rgb[q]).max() <= 2,
          "the volume's colour where the probe is behind the surface")
    check(np.abs(scene_rgb[q] - probe_rgb[q]).max() > 40, "which is not the probe's colour")
    check(abs(scene_z[q] - volume_z[q]) < 2e-5, "the volume's depth there")

    wrong = (worst_colour(in_front, probe_rgb) > 2).mean()
    check(wrong < 0.01, "%.2f%% of the probe-in-front pixels differ from the probe alone"
          % (100 * wrong))
    wrong = (worst_colour(hidden, volume_rgb) > 2).mean()
    check(wrong < 0.01, "%.2f%% of the probe-hidden pixels differ from the volume alone"
          % (100 * wrong))

    os.makedirs(args.output, exist_ok=True)
    path = os.path.join(args.output, "intermix.png")
    grab = vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.Update()
    writer = vtkPNGWriter()
    writer.SetInputConnection(grab.GetOutputPort())
    writer.SetFileName(path)
    writer.Write()
    print("wrote", path)
    check.finish()


if __name__ == "__main__":
    main()
