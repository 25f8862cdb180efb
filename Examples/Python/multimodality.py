"""The paper's figure 15: multi-modality (§2.5.1), each object classified in its own volume. Two
synthetic modalities on one 64^3 grid, both from vtkAnalyticPhantomSource (partial volume,
background 20, spheres of radius 9 voxels at level 200, a Gaussian PSF of 0.7 voxel): "CT" is
bright in the bone A and in a decoy D, "MR" in the soft tissue B and in a decoy E. The label
map (the same for both) is coarse, as an atlas or a rough segmentation would be: label 1
("bone") for x < 32 holds A and E, label 2 ("soft tissue") for x >= 32 holds B and D, so each
decoy is separable from its object only by the right modality. Rendered headless
(RenderToImage) twice, side by side in multimodality.png:

  1. single modality: both objects classified from CT (gray >= 110);
  2. multi-modality: bone from CT, soft tissue from MR (SetClassificationArrayName(1, "MR"),
     table.SetClassificationVolume(2, 1)).

Checks, with the Label and Position arrays against the exact spheres: in the multi-modality
picture both objects are drawn and their surface points lie on A and B (within 0.3 voxel), none
on a decoy, and the multi-volume kernel ran; in the single-modality one the soft tissue drawn is
the decoy D and nothing lies on B.

  python3 multimodality.py [--output DIR] [--size PIXELS]
"""
import argparse
import os

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401  (factory overrides for vtkRenderer)

from attributedvolume import (vtkAnalyticPhantomSource, vtkAttributedObjectTable,
                              vtkAttributedVolumeMapper)
import avol_scenes as scenes

R = 9.0
A, E = (18.3, 22.2, 32.1), (18.6, 43.4, 31.7)  # label region 1 (x < 32): bone, MR decoy
B, D = (45.4, 22.6, 31.8), (45.1, 43.1, 32.4)  # label region 2 (x >= 32): soft tissue, CT decoy
SPHERES = {"A (bone)": A, "B (soft tissue)": B, "D (CT decoy)": D, "E (MR decoy)": E}


def modality(spheres):
    """One modality: the two label regions (level 20) and bright spheres (label, centre)."""
    source = vtkAnalyticPhantomSource()
    source.SetPSFSigma(0.7)  # a scanner's blur: no staircase of the box-filtered spheres
    source.AddHalfSpace(1, 20, (32, 0, 0), (1, 0, 0))   # x <= 32: label 1
    source.AddHalfSpace(2, 20, (32, 0, 0), (-1, 0, 0))  # x >= 32: label 2
    for label, c in spheres:
        source.AddSphere(label, 200, c[0], c[1], c[2], R)
    source.Update()
    return source.GetOutput()


def two_modalities():
    """One image: "CT" (active scalars), "MR" and "Labels" point arrays on the same grid."""
    ct, mr = modality([(1, A), (2, D)]), modality([(2, B), (1, E)])
    image = vtkImageData()
    image.CopyStructure(ct)
    for source, name in ((ct, "CT"), (mr, "MR"), (ct, "Labels")):
        old = source.GetPointData().GetArray("Labels" if name == "Labels" else "Intensity")
        a = old.NewInstance()
        a.ShallowCopy(old)
        a.SetName(name)
        image.GetPointData().AddArray(a)
    image.GetPointData().SetActiveScalars("CT")
    same = (vtk_to_numpy(ct.GetPointData().GetArray("Labels")) ==
            vtk_to_numpy(mr.GetPointData().GetArray("Labels"))).all()
    return image, same


def where(image):
    """Per drawn label: (hits, {sphere: hits within 0.3 voxel of it})."""
    label = scenes.array(image, "Label")
    position = scenes.array(image, "Position")
    result = {}
    for l in (1, 2):
        p = position[label == l]
        result[l] = (len(p), {name: int((np.abs(np.linalg.norm(p - c, axis=1) - R) < 0.3).sum())
                              for name, c in SPHERES.items()})
    return result


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--output", default="out", help="folder of multimodality.png (default out)")
    parser.add_argument("--size", type=int, default=512, help="pixels per panel (default 512)")
    args = parser.parse_args()

    image, same_labels = two_modalities()
    table = vtkAttributedObjectTable()
    table.SetObject(1, "bone", 110, 255, 0.95, 0.93, 0.8)
    table.SetObject(2, "soft tissue", 110, 255, 0.9, 0.45, 0.45)
    mapper = vtkAttributedVolumeMapper()
    mapper.SetInputData(image)
    mapper.SetObjectTable(table)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    centre = image.GetCenter()
    camera = renderer.GetActiveCamera()
    camera.SetFocalPoint(centre)
    camera.SetPosition(centre[0], centre[1] - 70, centre[2] + 110)
    camera.SetViewUp(0, 1, 0)
    camera.SetViewAngle(30)
    renderer.ResetCamera()
    camera.Zoom(1.9)
    renderer.ResetCameraClippingRange()
    check = scenes.Checks()
    check(same_labels, "CT and MR phantoms have the same label map")

    views = {}
    for name, volume_of_tissue in (("single modality (CT)", 0), ("multi-modality", 1)):
        if volume_of_tissue:
            mapper.SetClassificationArrayName(1, "MR")
        table.SetClassificationVolume(2, volume_of_tissue)
        views[name] = scenes.render_image(mapper, renderer, volume, args.size, args.size)
        found = where(views[name])
        print("%-22s %-34s %7.1f ms" % (name, mapper.GetLastKernelName(),
                                        1000 * mapper.GetLastRenderTime()))
        for l in (1, 2):
            print("  %-12s %6d hits; on %s" % (
                table.GetName(l), found[l][0],
                ", ".join("%s %d" % (s, n) for s, n in found[l][1].items())))
        views[name] = (views[name], found, mapper.GetLastKernelName())

    single, multi = views["single modality (CT)"][1], views["multi-modality"][1]
    bone, tissue = multi[1], multi[2]
    check(bone[0] > 0.02 * args.size ** 2 and bone[1]["A (bone)"] >= 0.99 * bone[0],
          "multi-modality: the bone is drawn (%d pixels), %.1f%% of it on sphere A" % (
              bone[0], 100 * bone[1]["A (bone)"] / max(bone[0], 1)))
    check(tissue[0] > 0.02 * args.size ** 2 and tissue[1]["B (soft tissue)"] >= 0.99 * tissue[0],
          "multi-modality: the soft tissue is drawn (%d pixels), %.1f%% of it on sphere B" % (
              tissue[0], 100 * tissue[1]["B (soft tissue)"] / max(tissue[0], 1)))
    decoys = sum(multi[l][1][s] for l in (1, 2) for s in ("D (CT decoy)", "E (MR decoy)"))
    check(decoys == 0, "multi-modality: %d surface points on a decoy" % decoys)
    check("MultiVolume" in views["multi-modality"][2],
          "multi-modality: the multi-volume kernel ran (%s)" % views["multi-modality"][2])
    check(single[1][1]["A (bone)"] >= 0.99 * single[1][0] > 0,
          "single modality: the bone from CT is right too (%d pixels on A)"
          % single[1][1]["A (bone)"])
    check(single[2][1]["B (soft tissue)"] == 0 and
          single[2][1]["D (CT decoy)"] >= 0.99 * single[2][0] > 0,
          "single modality: the soft tissue drawn is the decoy D (%d of %d pixels), none on B"
          % (single[2][1]["D (CT decoy)"], single[2][0]))
    scenes.write_png([views["single modality (CT)"][0], views["multi-modality"][0]],
                     os.path.join(args.output, "multimodality.png"))
    check.finish()


if __name__ == "__main__":
    main()
