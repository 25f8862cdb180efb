"""The paper's figure 12: an endoscopic flight through a thin vessel. vtkAnalyticPhantomSource's
Helix preset (radius 16, pitch 12, 3 turns around the grid's z axis, tube radius 3 voxels,
level 200 on 0) is the contrast-filled lumen; the tissue around it (label 0, gray <= 100) is the
vessel wall, the lumen is unclassified. The labels mark regions and the threshold finds the
surface inside them (paper §2.2), so the lumen's label is narrowed to the inner 2 voxels (the
gray values keep the 3-voxel tube): the wall's region then holds its whole iso-surface. A
perspective camera flies along the centre line, looking along it, lit by a positional light at
its tip, and renders headless (RenderToImage) FRAMES views. endoscopic_flight.png is a
filmstrip: an overview (the vessel at 35% opacity from outside, the camera positions as small
spheres in it), then the frames.

Checks, in every frame: the camera is inside the volume and in the lumen (on the exact tube's
centre line); the frame is not empty; every pixel hits the wall (the tube is closed) at a
finite depth in front of the camera; the surface points lie on the exact tube (99th percentile
of their distance) and the normals face the centre line (the wall is seen from inside); the
last two at up to 20000 hit pixels evenly spread over the frame.

  python3 endoscopic_flight.py [--output DIR] [--size PIXELS] [--frames N] [--columns N]
"""
import argparse
import math
import os

import numpy as np
from vtkmodules.vtkRenderingCore import vtkLight, vtkRenderer
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (factory overrides for vtkRenderer)

from attributedvolume import vtkAnalyticPhantomSource, vtkAttributedObjectTable
import avol_scenes as scenes

# The Helix preset (vtkAnalyticPhantomSource.h), in voxels: the centre curve is
# centre + (R cos s, R sin s, P s / 2 pi - P T / 2), s in [0, 2 pi T].
RADIUS, PITCH, TURNS, TUBE, LUMEN_LABEL_RADIUS = 16.0, 12.0, 3.0, 3.0, 2.0
TRUTH_SAMPLES = 20000


def centre_line(centre, s):
    """Point and unit tangent of the helix's centre curve at parameter s."""
    b = PITCH / (2 * math.pi)
    p = np.array([centre[0] + RADIUS * math.cos(s), centre[1] + RADIUS * math.sin(s),
                  centre[2] + b * s - 0.5 * PITCH * TURNS])
    t = np.array([-RADIUS * math.sin(s), RADIUS * math.cos(s), b])
    return p, t / np.linalg.norm(t)


def vessel():
    """The phantom (gray values of the preset, the lumen's label narrowed), the exact tube (the
    unmodified preset, for SignedDistance and Normal) and the centre of the helix."""
    truth = vtkAnalyticPhantomSource()
    truth.SetPresetToHelix(TUBE)
    source = vtkAnalyticPhantomSource()
    source.SetPresetToHelix(TUBE)
    centre = scenes.preset_centre(source)
    # Painter's order with the preset's level: the gray values stay those of the 3-voxel tube,
    # the labels become 0 outside 2 voxels from the curve and 1 (the lumen) within.
    source.AddHelixTube(0, 200, centre, RADIUS, PITCH, TURNS, TUBE)
    source.AddHelixTube(1, 200, centre, RADIUS, PITCH, TURNS, LUMEN_LABEL_RADIUS)
    source.Update()
    return source, truth, centre


def overview(truth, positions, size):
    """The vessel from outside at 35% opacity with the camera positions as spheres inside."""
    source = vtkAnalyticPhantomSource()
    source.SetPresetToHelix(TUBE)
    for p in positions:
        source.AddSphere(2, 250, p[0], p[1], p[2], 1.8)
    table = vtkAttributedObjectTable()
    table.SetObject(1, "vessel", 100, 225, 0.85, 0.45, 0.4)
    table.SetOpacity(1, 0.35)
    table.SetObject(2, "camera", 225.01, 255, 0.3, 0.8, 1.0)
    mapper, volume = scenes.phantom_volume(source, table)
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    camera = renderer.GetActiveCamera()
    centre = scenes.preset_centre(truth)
    camera.SetFocalPoint(centre)
    camera.SetPosition(centre[0] + 60, centre[1] - 110, centre[2] + 55)
    camera.SetViewUp(0, 0, 1)
    camera.SetViewAngle(30)
    renderer.ResetCamera()
    camera.Zoom(1.7)
    renderer.ResetCameraClippingRange()
    return scenes.render_image(mapper, renderer, volume, size, size)


def exact_normal(source, x):
    """The exact outward normal of the tube (label 1 of `source`) nearest to x."""
    n = [0.0, 0.0, 0.0]
    source.Normal(tuple(x), 1, n)
    return n


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="out",
                        help="folder of endoscopic_flight.png (default out)")
    parser.add_argument("--size", type=int, default=256, help="pixels per frame (default 256)")
    parser.add_argument("--frames", type=int, default=7, help="frames of the flight (default 7)")
    parser.add_argument("--columns", type=int, default=4,
                        help="panels per row of the filmstrip (default 4)")
    parser.add_argument("--view-angle", type=float, default=80,
                        help="the endoscope's view angle in degrees (default 80)")
    args = parser.parse_args()

    source, truth, centre = vessel()
    table = vtkAttributedObjectTable()
    table.SetObject(0, "vessel wall", 0, 100, 0.85, 0.45, 0.4)
    table.SetMaterial(0, 0.15, 0.8, 0.4, 20)
    mapper, volume = scenes.phantom_volume(source, table)
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    # The endoscope's light at its tip, fading with distance.
    light = vtkLight()
    light.SetLightTypeToSceneLight()
    light.SetPositional(True)
    light.SetConeAngle(90)
    light.SetAttenuationValues(0.4, 0.12, 0.0)
    renderer.AddLight(light)
    camera = renderer.GetActiveCamera()
    camera.SetViewAngle(args.view_angle)
    bounds = volume.GetBounds()

    # From one turn's eighth after the start to as much before the end (away from the caps).
    end = 2 * math.pi * TURNS
    path = np.linspace(0.25 * math.pi, end - 0.25 * math.pi, args.frames)
    frames, positions, stats = [], [], []
    print("%5s %6s %8s %7s %9s %9s %9s %7s" % ("frame", "s", "ms", "hits", "depth min",
                                                "p99 dist", "max dist", "inward"))
    for f, s in enumerate(path):
        eye, tangent = centre_line(centre, s)
        camera.SetPosition(*eye)
        camera.SetFocalPoint(*(eye + 5 * tangent))
        camera.SetViewUp(0, 0, 1)
        camera.SetClippingRange(0.05, 150)
        light.SetPosition(*eye)
        light.SetFocalPoint(*(eye + 5 * tangent))
        positions.append(eye)
        image = scenes.render_image(mapper, renderer, volume, args.size, args.size)
        frames.append(image)
        depth = scenes.array(image, "Depth")
        hit = depth < 1
        p = scenes.array(image, "Position")[hit]
        # The exact tube is asked in Python, at most TRUTH_SAMPLES evenly spread hit pixels.
        some = slice(None, None, max(1, -(-len(p) // TRUTH_SAMPLES)))
        q = p[some]
        # Inward: the normal points from the wall toward the centre line (the exact normal of
        # the tube, outward from the lumen, reversed) within 60 degrees.
        exact = np.array([exact_normal(truth, x) for x in q]).reshape(-1, 3)
        inward = (scenes.array(image, "Normal")[hit][some].astype(float) * -exact).sum(axis=1) > 0.5
        on_tube = np.abs([truth.SignedDistance(tuple(x), 1) for x in q])
        st = {"inside": all(bounds[2 * a] < eye[a] < bounds[2 * a + 1] for a in range(3)),
              "wall": -truth.SignedDistance(tuple(eye), 1),
              "hits": hit.sum(), "covered": hit.mean(),
              "spread": scenes.array(image, "Color")[..., :3].astype(float).std(),
              "depth": (depth[hit].min(), depth[hit].max()) if hit.any() else (1, 1),
              "finite": bool(np.isfinite(depth[hit]).all() and np.isfinite(p).all()),
              "distance": np.linalg.norm(p - eye, axis=1) if hit.any() else np.zeros(1),
              "p99": np.percentile(on_tube, 99) if hit.any() else np.inf,
              "max": on_tube.max() if hit.any() else np.inf,
              "inward": inward.mean() if hit.any() else 0.0}
        stats.append(st)
        print("%5d %6.2f %8.1f %6.1f%% %9.4f %9.3f %9.3f %6.1f%%" % (
            f, s, 1000 * mapper.GetLastRenderTime(), 100 * st["covered"], st["depth"][0],
            st["p99"], st["max"], 100 * st["inward"]))

    check = scenes.Checks()
    count = len(stats)

    def every(ok, what, worst):
        bad = [f for f, st in enumerate(stats) if not ok(st)]
        check(count > 0 and not bad, "%s in %d of %d frames (%s)%s" % (
            what, count - len(bad), count, worst, " failing: %s" % bad if bad else ""))

    every(lambda st: st["inside"] and st["wall"] > 0.99 * TUBE,
          "the camera inside the volume, on the centre line",
          "%.3f..%.3f voxel from the wall" % (min(st["wall"] for st in stats),
                                              max(st["wall"] for st in stats)))
    every(lambda st: st["hits"] > 0 and st["spread"] > 4, "not empty",
          "at least %d pixels hit, colour spread >= %.1f" % (
              min(st["hits"] for st in stats), min(st["spread"] for st in stats)))
    every(lambda st: st["covered"] > 0.99, "the wall covers more than 99% of the frame",
          "at least %.2f%%" % (100 * min(st["covered"] for st in stats)))
    every(lambda st: st["finite"] and st["depth"][0] > 0 and st["distance"].min() > 0.05,
          "hit depths finite and positive",
          "window depth %.4f..%.4f, %.2f..%.2f voxels from the camera" % (
              min(st["depth"][0] for st in stats), max(st["depth"][1] for st in stats),
              min(st["distance"].min() for st in stats),
              max(st["distance"].max() for st in stats)))
    every(lambda st: st["p99"] < 0.25, "99% of the surface points within 0.25 voxel of the tube",
          "99th percentile <= %.3f, largest %.3f voxel" % (
              max(st["p99"] for st in stats), max(st["max"] for st in stats)))
    every(lambda st: st["inward"] > 0.99, "99% of the normals face the centre line",
          "at least %.2f%%" % (100 * min(st["inward"] for st in stats)))
    picture = [overview(truth, positions, args.size)] + frames
    columns = max(1, args.columns)
    scenes.write_png_grid([picture[i:i + columns] for i in range(0, len(picture), columns)],
                          os.path.join(args.output, "endoscopic_flight.png"))
    check.finish()


if __name__ == "__main__":
    main()
