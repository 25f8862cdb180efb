"""The paper's figures 7-9: the Colin27 MR head (mricron-data's ch2.nii.gz) with the AAL atlas
(aal.nii.gz, 116 regions named by aal.nii.txt), skin by a threshold on the label-0 voxels,
rendered headless with vtkAttributedVolumeMapper.RenderToImage. Writes

  head_overview.png  the head (skin) | the brain regions with the skin hidden
  head_figure.png    a magnified view of the cortex: classical voxel DDA | reclassification

and checks that both magnified images are covered and differ, that the classical surface lies
on voxel faces shaded in flat facets, and that the reclassified one lies between them (subvoxel
positions) with normals that change from pixel to pixel.

  python3 head_figure.py [--output DIR] [--size PIXELS] [--zoom FACTOR] [--view SIDE]
                         [--skip-code CODE]
"""
import argparse
import os

import numpy as np
from vtkmodules.vtkCommonMath import vtkMatrix4x4
from vtkmodules.vtkRenderingCore import vtkRenderer
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (factory overrides for vtkRenderer)

import avol_scenes as scenes


def on_voxel_faces(image, volume):
    """Share of the hit pixels whose surface point lies on a face between two voxels (an index
    coordinate within 1e-3 of k + 1/2): where the classical discrete methods put the surface."""
    data = volume.GetMapper().GetInput()
    world_to_index = vtkMatrix4x4()
    world_to_index.DeepCopy(volume.GetMatrix())
    world_to_index.Invert()
    m = np.array([[world_to_index.GetElement(i, j) for j in range(4)] for i in range(4)])
    p = scenes.array(image, "Position")[scenes.array(image, "Depth") < 1]
    xyz = (np.c_[p, np.ones(len(p))] @ m.T)[:, :3]
    ijk = (xyz - data.GetOrigin()) / data.GetSpacing()
    return float((np.abs(ijk - np.floor(ijk) - 0.5) < 1e-3).any(axis=1).mean())


def flat_shaded(image):
    """Share of horizontally adjacent hit pixels with the same normal (within 0.01 degree):
    facets of constant shading."""
    hit = scenes.array(image, "Depth") < 1
    n = scenes.array(image, "Normal").astype(float)
    both = hit[:, 1:] & hit[:, :-1]
    return float(((n[:, 1:] * n[:, :-1]).sum(axis=-1)[both] > np.cos(np.radians(0.01))).mean())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="out", help="folder of the PNGs (default out)")
    parser.add_argument("--size", type=int, default=512, help="pixels per view (default 512)")
    parser.add_argument("--zoom", type=float, default=8.0,
                        help="magnification of the detail views (default 8)")
    parser.add_argument("--view", default="left",
                        choices=["anterior", "posterior", "left", "right", "superior", "inferior"],
                        help="side the head is seen from (default left)")
    parser.add_argument("--skip-code", type=int, default=0,
                        help="exit code when mricron-data is missing (default 0; ctest: 77)")
    args = parser.parse_args()
    scenes.skip_without_head(args.skip_code)

    mapper, volume, table = scenes.head_scene()
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    camera = renderer.GetActiveCamera()
    scenes.look_from(camera, scenes.volume_centre(volume), args.view, 600)
    camera.SetViewAngle(30)
    camera.Azimuth(-35)
    camera.Elevation(15)
    renderer.ResetCameraClippingRange()
    size = args.size
    check = scenes.Checks()

    # Fig. 7: the skin, then the brain regions under it.
    skin = scenes.render_image(mapper, renderer, volume, size, size)
    covered = (scenes.array(skin, "Depth") < 1).mean()
    check(covered > 0.2, "the skin covers %.0f%% of the overview" % (100 * covered))
    table.SetVisibility(0, False)
    brain = scenes.render_image(mapper, renderer, volume, size, size)
    regions = set(np.unique(scenes.array(brain, "Label"))) - {0}
    check(len(regions) >= 20, "%d AAL regions visible with the skin hidden" % len(regions))
    check(all(table.HasLabel(int(r)) for r in regions), "every label drawn is in the table")
    scenes.write_png([skin, brain], os.path.join(args.output, "head_overview.png"))

    # Fig. 8 and 9: a magnified detail of the cortex, classical and reclassified.
    camera.Zoom(args.zoom)
    renderer.ResetCameraClippingRange()
    views = {}
    for name, set_mode in (("classical voxel DDA", mapper.SetRenderModeToVoxelDDA),
                           ("reclassification", mapper.SetRenderModeToReclassify)):
        set_mode()
        views[name] = scenes.render_image(mapper, renderer, volume, size, size)
        image = views[name]
        hits = (scenes.array(image, "Label") > 0).mean()
        print("%-20s %6.1f ms  kernel %s" % (
            name, 1000 * mapper.GetLastRenderTime(), mapper.GetLastKernelName()))
        check(hits > 0.9, "%s: brain regions cover %.0f%% of the detail" % (name, 100 * hits))
    classical, reclassified = views["classical voxel DDA"], views["reclassification"]
    colour = [scenes.array(i, "Color")[..., :3].astype(int) for i in (classical, reclassified)]
    changed = (np.abs(colour[0] - colour[1]).max(axis=-1) > 16).mean()
    check(changed > 0.2, "the classical and reclassified details differ in %.0f%% of the pixels"
          % (100 * changed))
    faces = [on_voxel_faces(i, volume) for i in (classical, reclassified)]
    check(faces[0] > 0.95, "classical: %.0f%% of the surface points on voxel faces"
          % (100 * faces[0]))
    check(faces[1] < 0.2, "reclassified: %.0f%% of the surface points on voxel faces"
          % (100 * faces[1]))
    flat = [flat_shaded(i) for i in (classical, reclassified)]
    check(flat[0] > 0.3, "classical: %.0f%% of neighbouring pixels in one flat facet"
          % (100 * flat[0]))
    check(flat[1] < 0.1, "reclassified: %.0f%% of neighbouring pixels with the same normal"
          % (100 * flat[1]))
    scenes.write_png([classical, reclassified], os.path.join(args.output, "head_figure.png"))
    check.finish()


if __name__ == "__main__":
    main()
