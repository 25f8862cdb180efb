#!/usr/bin/python3
"""Plots accuracy against time from accuracy-time.csv (attributedvolume-accuracy-benchmark).

    /usr/bin/python3 Testing/Benchmarks/plot.py out/accuracy-time.csv out/accuracy-time.png

One panel per error measure (position RMS, mean normal error), x = frame time as a multiple of
the classical voxel DDA's in the same view; one marker per setting, one colour per scene (the
magnified views of the phantoms with ground truth).
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def number(text):
    try:
        v = float(text)
    except ValueError:
        return None
    return v if v == v else None  # NaN -> None


def main(csv_path, png_path):
    rows = [r for r in csv.DictReader(open(csv_path, newline=""))
            if r["view"] == "magnified" and r["available"] == "1"]
    scenes = []
    for r in rows:
        if r["scene"] not in scenes and number(r["pos_rms_voxel"]) is not None:
            scenes.append(r["scene"])
    fig, axes = plt.subplots(1, 2, figsize=(14, 6))
    measures = [("pos_rms_voxel", "position error RMS (voxel)"),
                ("normal_mean_deg", "mean normal error (degrees)")]
    colours = plt.cm.tab10.colors
    for ax, (key, title) in zip(axes, measures):
        for i, scene in enumerate(scenes):
            xs, ys, names = [], [], []
            for r in rows:
                x, y = number(r["ratio_to_dda"]), number(r[key])
                if r["scene"] == scene and x is not None and y is not None and x > 0 and y > 0:
                    xs.append(x)
                    ys.append(y)
                    names.append(r["setting"])
            ax.scatter(xs, ys, s=18, color=colours[i % len(colours)], label=scene)
            if i == 0:
                for x, y, n in zip(xs, ys, names):
                    ax.annotate(n, (x, y), fontsize=6, alpha=0.8, xytext=(3, 2),
                                textcoords="offset points")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("frame time / classical voxel DDA (same view, same run)")
        ax.set_ylabel(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend(fontsize=7)
    fig.suptitle("What accuracy costs in time (magnified views; labels: first scene)")
    fig.tight_layout()
    fig.savefig(png_path, dpi=110)
    print("wrote", png_path)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
