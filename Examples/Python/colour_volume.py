"""The paper's figures 13 and 14: surfaces coloured from an RGB colour volume (§2.5.1, fig. 6), as
the Visible Human's cryosections colour its segmented objects. A sphere in a shell
(vtkAnalyticPhantomSource on 64^3: the shell, label 1, radius 20 voxels, level 100; the core,
label 2, radius 11, level 200; background 0; a Gaussian PSF of 0.7 voxel) and a synthetic colour
volume on the same grid, an unsigned char RGB point array: the background blue (the embedding
medium), the shell yellow, the core red, each marbled by a smooth pattern (+-15% brightness,
period 12 voxels). It has the partial volume of the gray values: each channel is the same
phantom with the colours as levels (same PSF), then the marbling. So at an object's boundary the
colour volume holds a mix of the object's colour and its neighbour's.

Rendered headless (RenderToImage) with SetColorArrayName, colour_volume.png (2 x 2):

            SetColorDepth(0): at the boundary     SetColorDepth(1.5): 1.5 voxels underneath
  top       the shell (neighbour: background)     the same
  bottom    the core, shell hidden (neighbour: the shell)

Checks, on flat renders of the same views (ambient 1, diffuse 0, specular 0: the pixel is the
colour fetched): colour fetches happen; each object's mean colour error against its own colour
at the surface point (its colour times the marbling there, RGB distance in 0-255 units) is less
than a fifth with the subsurface shift than at depth 0; at depth 0 it is about half the
distance between the object's and the neighbour's colours (a half-way mix). What remains at
depth 1.5 is the PSF's tail and the marbling read 1.5 voxels deeper.

  python3 colour_volume.py [--output DIR] [--size PIXELS] [--depth VOXELS]
"""
import argparse
import os

import numpy as np
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkRenderingCore import vtkRenderer
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (factory overrides for vtkRenderer)

from attributedvolume import vtkAnalyticPhantomSource, vtkAttributedObjectTable
import avol_scenes as scenes

BACKGROUND, SHELL, CORE = (0.2, 0.3, 0.6), (0.95, 0.8, 0.3), (0.75, 0.15, 0.12)
SHELL_RADIUS, CORE_RADIUS, PSF = 20.0, 11.0, 0.7
SHADED, FLAT = (0.1, 0.9, 0.2, 10), (1.0, 0.0, 0.0, 1)


def marbling(p):
    """Brightness factor of the colour pattern at world points p (..., 3)."""
    k = 2 * np.pi / 12
    return 1 + 0.15 * np.sin(k * p[..., 0]) * np.sin(k * p[..., 1] + 1) * np.sin(k * p[..., 2])


def phantom(levels, background):
    """The sphere in a shell with the given levels (shell, core) on a background level."""
    source = vtkAnalyticPhantomSource()
    source.SetBackgroundLevel(background)
    source.SetPSFSigma(PSF)
    centre = scenes.preset_centre(source)
    source.AddSphere(1, levels[0], centre[0], centre[1], centre[2], SHELL_RADIUS)
    source.AddSphere(2, levels[1], centre[0], centre[1], centre[2], CORE_RADIUS)
    source.Update()
    return source


def colour_volume(source):
    """The RGB colour volume of the phantom (uint8, one tuple per point)."""
    image = source.GetOutput()
    channels = [vtk_to_numpy(phantom((255 * SHELL[c], 255 * CORE[c]), 255 * BACKGROUND[c])
                             .GetOutput().GetPointData().GetScalars()) for c in range(3)]
    points = np.stack(np.meshgrid(*[np.arange(n) for n in image.GetDimensions()[::-1]],
                                  indexing="ij")[::-1], axis=-1).reshape(-1, 3)
    points = np.asarray(image.GetOrigin()) + points * np.asarray(image.GetSpacing())
    rgb = np.stack(channels, axis=-1) * marbling(points)[:, None]
    return np.clip(np.rint(rgb), 0, 255).astype(np.uint8)


def colour_errors(image, table):
    """Per label: (pixels, mean and 90th percentile of the RGB distance of the pixel's colour to
    the object's own colour at its surface point)."""
    label = scenes.array(image, "Label")
    colour = scenes.array(image, "Color")[..., :3].astype(float)
    position = scenes.array(image, "Position")
    errors = {}
    for l, own in ((1, SHELL), (2, CORE)):
        hit = label == l
        if table.GetVisibility(l) and hit.any():
            truth = 255 * np.asarray(own) * marbling(position[hit])[:, None]
            e = np.linalg.norm(colour[hit] - truth, axis=1)
            errors[l] = (int(hit.sum()), float(e.mean()), float(np.percentile(e, 90)))
    return errors


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="out", help="folder of colour_volume.png (default out)")
    parser.add_argument("--size", type=int, default=384, help="pixels per panel (default 384)")
    parser.add_argument("--depth", type=float, default=1.5,
                        help="the subsurface colour depth in voxels (default 1.5)")
    args = parser.parse_args()

    source = phantom((100, 200), 0)
    rgb = numpy_to_vtk(colour_volume(source), deep=True)
    rgb.SetName("Colour")
    source.GetOutput().GetPointData().AddArray(rgb)
    table = vtkAttributedObjectTable()
    # Touching ranges: one surface between shell and core. The table's colours are not used.
    table.SetObject(1, "shell", 50, 149.99, 1, 1, 1)
    table.SetObject(2, "core", 150, 255, 1, 1, 1)
    mapper, volume = scenes.phantom_volume(source, table)
    mapper.SetColorArrayName("Colour")
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    centre = scenes.preset_centre(source)
    camera = renderer.GetActiveCamera()
    camera.SetFocalPoint(centre)
    camera.SetPosition(centre[0] - 60, centre[1] - 100, centre[2] + 60)
    camera.SetViewUp(0, 0, 1)
    camera.SetViewAngle(30)
    renderer.ResetCamera()
    camera.Zoom(2.3)
    renderer.ResetCameraClippingRange()
    check = scenes.Checks()

    panels = {}
    errors = {}
    for depth in (0.0, args.depth):
        mapper.SetColorDepth(depth)
        for hidden in (False, True):
            table.SetVisibility(1, not hidden)
            for material, name in ((FLAT, "flat"), (SHADED, "shaded")):
                for l in (1, 2):
                    table.SetMaterial(l, *material)
                image = scenes.render_image(mapper, renderer, volume, args.size, args.size)
                panels[depth, hidden, name] = image
                if name == "flat":
                    fetches = mapper.GetLastNumberOfColorFetches()
                    for l, e in colour_errors(image, table).items():
                        errors[depth, l] = e
                        print("depth %.1f  %-5s %-26s %6d px  colour error mean %6.1f  p90 %6.1f"
                              "  (%d colour fetches)" % (
                                  depth, table.GetName(l),
                                  "(shell hidden)" if hidden else "", e[0], e[1], e[2], fetches))
                    check(fetches > 0, "depth %.1f%s: the colour volume is read (%d fetches)" % (
                        depth, ", shell hidden" if hidden else "", fetches))
    neighbours = {1: BACKGROUND, 2: SHELL}
    for l, own in ((1, SHELL), (2, CORE)):
        name = table.GetName(l)
        at, under = errors.get((0.0, l)), errors.get((args.depth, l))
        if not check(at is not None and under is not None, "the %s is drawn" % name):
            continue
        check(under[1] < 0.2 * at[1],
              "%s: mean colour error %.1f with depth %.1f, less than a fifth of %.1f at the "
              "boundary" % (name, under[1], args.depth, at[1]))
        # At the boundary (the 50% iso-surface) the colour volume holds a half-way mix: its
        # error is half the distance between the object's and the neighbour's colours.
        half = 0.5 * 255 * np.linalg.norm(np.subtract(own, neighbours[l]))
        check(0.8 < at[1] / half < 1.2,
              "%s at depth 0: error %.1f = %.2f x half the distance to the neighbour's colour "
              "(%.1f): the neighbour's colour is mixed in" % (name, at[1], at[1] / half, half))
    scenes.write_png_grid([[panels[0.0, False, "shaded"], panels[args.depth, False, "shaded"]],
                           [panels[0.0, True, "shaded"], panels[args.depth, True, "shaded"]]],
                          os.path.join(args.output, "colour_volume.png"))
    check.finish()


if __name__ == "__main__":
    main()
