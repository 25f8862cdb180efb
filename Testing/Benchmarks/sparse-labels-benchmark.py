"""What a change of a label map costs when its values are sparse.

A label map whose values span more than 2^24 (here 250 labels 2^30 + 4096 k) is read as the
ranks of its values among its distinct values; one whose values are dense (1 + k) is read in
place. Both maps label the same sphere (R = 0.35 N) of an N^3 grid, every label is in the
table, and the frames are 256^2 headless (RenderToImage). A third, "distinct", is the sparse map
with every voxel outside the sphere a label of its own, -2^30 - p in random order, in no object:
most of a grid's voxels as distinct values to sort, merge and rank. A fourth, "rising", has the
same values in scan order, as connected-component labelling numbers its components: the pieces'
lists are then disjoint, each beyond the one before. Prints, for each map, the median
steady frame, what a frame after the labels' Modified() takes beyond it, and the longest time
in that frame between two of the mapper's ProgressEvents (medians of --repeats, the maps
alternated in one run).

    source build/avol-env.sh
    /usr/bin/python3 Testing/Benchmarks/sparse-labels-benchmark.py [--size 256] [--threads 2]

For an A/B of two builds, run it once with each build's avol-env.sh, alternately.
"""
import argparse
import statistics
import time

import numpy as np
from vtkmodules.util import numpy_support
from vtkmodules.vtkCommonDataModel import vtkImageData
from vtkmodules.vtkRenderingCore import vtkRenderer, vtkVolume
from attributedvolume import vtkAttributedObjectTable, vtkAttributedVolumeMapper

LABELS, FIRST, STRIDE = 250, 1 << 30, 4096


def scene(n, kind, threads):
    sparse = kind != "dense"
    z, y, x = np.mgrid[0:n, 0:n, 0:n]
    r = np.sqrt((x - n / 2) ** 2 + (y - n / 2) ** 2 + (z - n / 2) ** 2).ravel()
    gray = np.clip(200 * (0.35 * n - r + 0.5), 0, 200).astype(np.uint8)
    k = np.arange(n ** 3) % LABELS
    values = FIRST + STRIDE * k if sparse else 1 + k
    outside = 0
    if kind == "distinct":
        outside = -FIRST - np.random.default_rng(1).permutation(n ** 3)  # (the values span 2^31)
    elif kind == "rising":
        outside = -FIRST + np.arange(n ** 3)
    labels = np.where(r <= 0.35 * n + 2, values, outside).astype(np.int32)
    image = vtkImageData()
    image.SetDimensions(n, n, n)
    g = numpy_support.numpy_to_vtk(gray, deep=1)
    g.SetName("Gray")
    image.GetPointData().SetScalars(g)
    label_array = numpy_support.numpy_to_vtk(labels, deep=1)
    label_array.SetName("Labels")
    image.GetPointData().AddArray(label_array)
    table = vtkAttributedObjectTable()
    for j in range(LABELS):
        table.SetObject(FIRST + STRIDE * j if sparse else 1 + j, "label %d" % j, 100, 255, 1, 0.8, 0.6)
    mapper = vtkAttributedVolumeMapper()
    mapper.SetInputDataObject(image)
    mapper.SetObjectTable(table)
    mapper.SetNumberOfThreads(threads)
    volume = vtkVolume()
    volume.SetMapper(mapper)
    renderer = vtkRenderer()
    renderer.AddVolume(volume)
    renderer.ResetCamera()
    out = vtkImageData()
    if mapper.RenderToImage(renderer, volume, 256, 256, out) != 1:
        raise SystemExit("the %s map did not render" % kind)
    return mapper, renderer, volume, out, label_array, image


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--size", type=int, default=256)
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args()
    scenes = {name: scene(args.size, name, args.threads) for name in ("dense", "sparse", "distinct", "rising")}
    steady = {name: [] for name in scenes}
    change = {name: [] for name in scenes}
    silence = {name: [] for name in scenes}
    for _ in range(args.repeats):
        for name, (mapper, renderer, volume, out, labels, _image) in scenes.items():
            t = time.perf_counter()
            mapper.RenderToImage(renderer, volume, 256, 256, out)
            steady[name].append(time.perf_counter() - t)
            labels.Modified()
            stamps = []
            tag = mapper.AddObserver("ProgressEvent", lambda *_: stamps.append(time.perf_counter()))
            t = time.perf_counter()
            mapper.RenderToImage(renderer, volume, 256, 256, out)
            end = time.perf_counter()
            mapper.RemoveObserver(tag)
            change[name].append(end - t)
            times = [t] + stamps + [end]
            silence[name].append(max(b - a for a, b in zip(times, times[1:])))
    print("| %d^3 labels, %d thread(s) | steady frame ms | a change of the labels: + ms | its longest silence ms |"
          % (args.size, args.threads))
    print("|---|---|---|---|")
    for name in scenes:
        s = statistics.median(steady[name])
        print("| %s | %.1f | %.1f | %.0f |" % (name, 1e3 * s, 1e3 * (statistics.median(change[name]) - s),
                                             1e3 * statistics.median(silence[name])))


if __name__ == "__main__":
    main()
