"""The paper's figure 16: a manually segmented helix (vtkAnalyticPhantomSource's ManualHelix
preset: a one-voxel-thin 26-connected path of labelled voxels on 64^3, radius 16, pitch 12,
3 turns, no gray-value boundary) rendered headless in four ways, side by side in helix.png:

  1. straightforward ray casting (point sampling of the nearest label),
  2. discrete scan-conversion (voxel DDA),
  3. reclassification with attribute interpolation (the 0.5 level of the trilinearly
     interpolated label indicator, trilinear normals),
  4. as the paper's lower right, "B-spline interpolation and a slightly lower threshold to
     improve connectivity": the 4^3 B-spline label indicator at 0.2, B-spline normals.

Checks: every panel shows the helix; the reclassified surface points lie closer to the exact
tube of radius 1/2 voxel around the helix curve than the classical ones (90th percentile and
largest distance); the B-spline panel shows the helix in one piece (panel 3 breaks at the
26-connected corner links, where the trilinear indicator is 2/8). It also counts the
4-connected pieces of each silhouette and reports them.

  python3 helix_figure.py [--output DIR] [--size PIXELS] [--zoom FACTOR]
"""
import argparse
import os
from collections import deque

import numpy as np
from vtkmodules.vtkRenderingCore import vtkRenderer
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (factory overrides for vtkRenderer)

from attributedvolume import (vtkAnalyticPhantomSource, vtkAttributedObjectTable,
                              vtkAttributedVolumeMapper)
import avol_scenes as scenes


def pieces(mask):
    """Number of 4-connected components of a boolean image (flood fill)."""
    seen = np.zeros_like(mask)
    h, w = mask.shape
    count = 0
    for start in zip(*np.nonzero(mask)):
        if seen[start]:
            continue
        count += 1
        seen[start] = True
        queue = deque([start])
        while queue:
            y, x = queue.popleft()
            for v, u in ((y + 1, x), (y - 1, x), (y, x + 1), (y, x - 1)):
                if 0 <= v < h and 0 <= u < w and mask[v, u] and not seen[v, u]:
                    seen[v, u] = True
                    queue.append((v, u))
    return count


def distances_to_tube(image, source):
    """|signed distance| (voxels) of each hit pixel's surface point to the exact tube."""
    hit = scenes.array(image, "Label") != 0
    return np.array([abs(source.SignedDistance(tuple(p), 1))
                     for p in scenes.array(image, "Position")[hit]])


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="out", help="folder of helix.png (default out)")
    parser.add_argument("--size", type=int, default=512, help="pixels per panel (default 512)")
    parser.add_argument("--zoom", type=float, default=2.0, help="camera zoom (default 2)")
    args = parser.parse_args()

    source = vtkAnalyticPhantomSource()
    source.SetPresetToManualHelix()
    source.Update()
    table = vtkAttributedObjectTable()
    table.SetManualObject(1, "helix", 0.9, 0.75, 0.4)
    mapper, volume = scenes.phantom_volume(source, table)
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    centre = source.GetOutput().GetCenter()
    camera = renderer.GetActiveCamera()
    camera.SetFocalPoint(centre)
    camera.SetPosition(centre[0], centre[1] - 100, centre[2] + 30)
    camera.SetViewUp(0, 0, 1)
    camera.SetViewAngle(30)
    renderer.ResetCamera()
    camera.Zoom(args.zoom)
    renderer.ResetCameraClippingRange()

    def trilinear():
        mapper.SetRenderModeToReclassify()
        mapper.SetInterpolationToTrilinear()
        mapper.SetGradientMethod(vtkAttributedVolumeMapper.GRADIENT_ANALYTIC)

    def bspline():
        # The paper's lower right: the B-spline and "a slightly lower threshold to improve
        # connectivity" (the 4^3 B-spline label indicator at 0.2).
        mapper.SetRenderModeToReclassify()
        mapper.SetInterpolationToCubicBSpline()
        mapper.SetGradientMethod(vtkAttributedVolumeMapper.GRADIENT_BSPLINE)
        mapper.SetAttributeInterpolationToCubicBSpline()
        mapper.SetAttributeThreshold(0.2)

    panels = (("ray casting", mapper.SetRenderModeToPointNearest),
              ("scan-conversion", mapper.SetRenderModeToVoxelDDA),
              ("reclassification", trilinear),
              ("cubic B-spline", bspline))
    check = scenes.Checks()
    images, far = [], {}
    print("%-17s %-28s %8s %7s %7s %8s %8s" % ("panel", "kernel", "ms", "pixels", "pieces",
                                               "p90 dist", "max dist"))
    for name, setup in panels:
        setup()
        image = scenes.render_image(mapper, renderer, volume, args.size, args.size)
        images.append(image)
        silhouette = scenes.array(image, "Label") != 0
        d = distances_to_tube(image, source)
        far[name] = (np.percentile(d, 90), d.max()) if len(d) else (np.inf, np.inf)
        print("%-17s %-28s %8.1f %7d %7d %8.3f %8.3f" % (
            name, mapper.GetLastKernelName(), 1000 * mapper.GetLastRenderTime(),
            silhouette.sum(), pieces(silhouette), far[name][0], far[name][1]))
        check(silhouette.mean() > 0.02, "%s: the helix covers %.1f%% of the panel"
              % (name, 100 * silhouette.mean()))
    for classical in ("ray casting", "scan-conversion"):
        for k, what in enumerate(("90th percentile", "largest")):
            check(far["reclassification"][k] < far[classical][k],
                  "%s distance to the exact tube: reclassification %.3f < %s %.3f voxel"
                  % (what, far["reclassification"][k], classical, far[classical][k]))
    connected = pieces(scenes.array(images[3], "Label") != 0)
    check(connected == 1, "the B-spline indicator at 0.2 renders the helix in one piece (%d)"
          % connected)
    scenes.write_png(images, os.path.join(args.output, "helix.png"))
    check.finish()


if __name__ == "__main__":
    main()
