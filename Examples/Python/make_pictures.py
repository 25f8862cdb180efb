"""The pictures of the README (Examples/images): runs every example of this folder at a moderate
size into a folder, each with its own checks, then shrinks the PNGs for the repository: each is
quantized to a palette of at most COLOURS colours (vtkImageQuantizeRGBToIndex's palette, each
pixel mapped to its nearest entry) and written as an indexed PNG (zlib of the standard
library), read back with vtkPNGReader and compared. Prints each picture's size and error and
the total; exits 1 if an example fails, a picture is missing or the total exceeds the budget.

viewer.py --test and intermix_probe.py open a window: without a display they run under
xvfb-run -a (if it is installed). head_figure.py needs mricron-data; without it its two
pictures are reported missing.

  python3 make_pictures.py FOLDER [--size PIXELS] [--colours N] [--budget MB]
"""
import argparse
import os
import shutil
import struct
import subprocess
import sys
import time
import zlib

sys.dont_write_bytecode = True  # no __pycache__ in the source tree

import numpy as np  # noqa: E402
from vtkmodules.util.numpy_support import vtk_to_numpy  # noqa: E402
from vtkmodules.vtkIOImage import vtkPNGReader  # noqa: E402
from vtkmodules.vtkImagingColor import vtkImageQuantizeRGBToIndex  # noqa: E402

HERE = os.path.dirname(os.path.abspath(__file__))
# (script, its arguments besides --output and --size, opens a window, the PNGs it writes)
EXAMPLES = [
    ("head_figure.py", [], False, ["head_overview.png", "head_figure.png"]),
    ("helix_figure.py", [], False, ["helix.png"]),
    ("viewer.py", ["--test"], True, ["viewer.png"]),
    ("intermix_probe.py", [], True, ["intermix.png"]),
    ("endoscopic_flight.py", [], False, ["endoscopic_flight.png"]),
    ("multimodality.py", [], False, ["multimodality.png"]),
    ("colour_volume.py", [], False, ["colour_volume.png"]),
]


def read_png(path):
    """A PNG as an (height, width, 3) uint8 array, row 0 at the top."""
    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    a = vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)
    if a.shape[2] == 1:
        a = np.repeat(a, 3, axis=2)
    return a[::-1, :, :3].copy(), reader.GetOutput()


def write_indexed_png(path, index, palette):
    """An 8-bit palette PNG: index (height, width) uint8, row 0 at the top; palette (n, 3)."""
    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data +
                struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff))
    h, w = index.shape
    raw = b"".join(b"\x00" + row.tobytes() for row in index)  # filter type 0 on every row
    with open(path, "wb") as f:
        f.write(b"\x89PNG\r\n\x1a\n")
        f.write(chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 3, 0, 0, 0)))
        f.write(chunk(b"PLTE", palette.astype(np.uint8).tobytes()))
        f.write(chunk(b"IDAT", zlib.compress(raw, 9)))
        f.write(chunk(b"IEND", b""))


def quantize(path, colours):
    """Rewrites a PNG with a palette of at most `colours` colours; returns (bytes before, bytes
    after, mean and largest RGB error of the rewritten picture against the original)."""
    before = os.path.getsize(path)
    original, image = read_png(path)
    if image.GetNumberOfScalarComponents() != 3:
        from vtkmodules.vtkImagingCore import vtkImageExtractComponents
        extract = vtkImageExtractComponents()
        extract.SetInputData(image)
        extract.SetComponents(0, 1, 2)
        extract.Update()
        image = extract.GetOutput()
    quantizer = vtkImageQuantizeRGBToIndex()
    quantizer.SetInputData(image)
    quantizer.SetNumberOfColors(colours)
    quantizer.Update()
    # The palette of the quantizer; its own index image maps some pixels to a far colour (the
    # cut's box, not the nearest colour), so each distinct colour takes its nearest entry.
    table = quantizer.GetLookupTable()
    n = table.GetNumberOfTableValues()
    palette = np.rint(255 * np.array([table.GetTableValue(i)[:3] for i in range(n)]))
    colours_used, inverse = np.unique(original.reshape(-1, 3), axis=0, return_inverse=True)
    nearest = np.concatenate([
        ((chunk[:, None, :].astype(float) - palette[None]) ** 2).sum(axis=-1).argmin(axis=1)
        for chunk in np.array_split(colours_used, max(1, len(colours_used) // 4096))])
    index = nearest[inverse.ravel()].reshape(original.shape[:2])
    write_indexed_png(path, index.astype(np.uint8), palette)
    back, _ = read_png(path)
    if back.shape != original.shape:
        raise RuntimeError("%s: read back as %s, was %s" % (path, back.shape, original.shape))
    error = np.linalg.norm(back.astype(float) - original, axis=-1)
    return before, os.path.getsize(path), float(error.mean()), float(error.max())


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("folder", help="where the pictures go (e.g. ../images)")
    parser.add_argument("--size", type=int, default=384,
                        help="pixels per panel (window size of viewer and intermix_probe; "
                             "default 384)")
    parser.add_argument("--colours", type=int, default=256,
                        help="palette size of the shrunk PNGs, 2-256 (0: keep RGB; default 256)")
    parser.add_argument("--budget", type=float, default=1.5,
                        help="largest total size of the pictures in MB (default 1.5)")
    args = parser.parse_args()
    folder = os.path.abspath(args.folder)
    os.makedirs(folder, exist_ok=True)
    window = []
    if not os.environ.get("DISPLAY") and shutil.which("xvfb-run"):
        window = ["xvfb-run", "-a"]
    env = dict(os.environ, PYTHONDONTWRITEBYTECODE="1")

    failures, pictures = [], []
    for script, extra, opens_window, outputs in EXAMPLES:
        command = ((window if opens_window else []) + [sys.executable, os.path.join(HERE, script)]
                   + extra + ["--output", folder, "--size", str(args.size)])
        start = time.time()
        run = subprocess.run(command, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                             universal_newlines=True)
        last = run.stdout.strip().splitlines()[-1:] or [""]
        print("%-22s exit %d  %5.1f s  %s" % (script, run.returncode, time.time() - start, last[0]))
        if run.returncode != 0:
            failures.append(script)
            print(run.stdout)
        for name in outputs:
            path = os.path.join(folder, name)
            if os.path.exists(path) and os.path.getmtime(path) >= start - 1:
                pictures.append(path)
            else:
                failures.append(name + " (not written)")

    total = 0
    for path in pictures:
        if args.colours:
            before, after, mean, largest = quantize(path, max(2, min(256, args.colours)))
            print("%-24s %8d -> %8d bytes, %d colours: RGB error mean %.2f, largest %.1f" % (
                os.path.basename(path), before, after, args.colours, mean, largest))
        else:
            after = os.path.getsize(path)
            print("%-24s %8d bytes" % (os.path.basename(path), after))
        total += after
    print("total %.2f MB in %d pictures (budget %.2f MB)" % (total / 1e6, len(pictures),
                                                            args.budget))
    if total > args.budget * 1e6:
        failures.append("total size over the budget")
    if failures:
        print("FAILED: " + ", ".join(failures))
        sys.exit(1)


if __name__ == "__main__":
    main()
