#!/usr/bin/env python3
"""Measures how fast the caustic under the glass sphere converges in each
light-sampling mode (standard library only).

1. A reference at 128 x 128: two independent halves (seeds 1001 and 1002,
   --ref-spp each, light sampling mis), kept in --workdir and reused. Their
   mean is the reference; (A - B)^2 / 4 estimates its own variance per pixel,
   which is subtracted from the measured squared error.
2. For each mode (bsdf, nee, mis) and spp (64, 256, 1024, 4096; seed 0): a
   render, its time (pathview --json "seconds") and the relative RMS error of
   luminance in two regions against the reference,
     rel. RMS = sqrt(mean((I - R)^2) - mean(var R)) / mean(R),
   the caustic region (default x 82..97, y 117..120: the floor's caustic in
   front of the glass sphere) and a control region on the directly lit back
   wall (x 56..71, y 40..47). Pixel coordinates are from the top left; the
   ranges include both ends.

  python3 assets/cornell-caustics/measure_caustic.py [--pathview build/release/app/pathview]
      [--workdir /tmp/caustics] [--ref-spp 32768] [--spps 64,256,1024,4096]
"""

import argparse
import json
import math
import os
import struct
import subprocess

HERE = os.path.dirname(os.path.abspath(__file__))
SCENE = os.path.join(HERE, "cornell-caustics.obj")
SIZE = 128
REGIONS = {"caustic": (82, 117, 97, 120), "back wall": (56, 40, 71, 47)}  # x0, y0, x1, y1 inclusive


def read_pfm_luminance(path):
    """Luminance rows, top to bottom, of an RGB PFM."""
    with open(path, "rb") as f:
        assert f.readline().strip() == b"PF", path
        w, h = map(int, f.readline().split())
        little = float(f.readline()) < 0
        vals = struct.unpack(("<" if little else ">") + "f" * (3 * w * h), f.read(12 * w * h))
    rows = []
    for y in range(h - 1, -1, -1):  # PFM stores the bottom row first
        base = 3 * w * y
        rows.append([0.2126 * vals[base + 3 * x] + 0.7152 * vals[base + 3 * x + 1] + 0.0722 * vals[base + 3 * x + 2]
                     for x in range(w)])
    return rows


def render(pathview, out, spp, mode, seed):
    res = subprocess.run([pathview, "render", SCENE, "--out", out, "--spp", str(spp), "--width", str(SIZE),
                          "--height", str(SIZE), "--light-sampling", mode, "--seed", str(seed), "--json"],
                         check=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
    summary = json.loads(res.stdout)
    assert summary["nonfinite_samples"] == 0 and not summary["warnings"], summary
    return summary


def pixels(region):
    x0, y0, x1, y1 = region
    return [(x, y) for y in range(y0, y1 + 1) for x in range(x0, x1 + 1)]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pathview", default="build/release/app/pathview")
    ap.add_argument("--workdir", default="/tmp/caustics")
    ap.add_argument("--ref-spp", type=int, default=32768)
    ap.add_argument("--spps", default="64,256,1024,4096")
    ap.add_argument("--modes", default="bsdf,nee,mis")
    args = ap.parse_args()
    os.makedirs(args.workdir, exist_ok=True)

    halves = []
    for seed in (1001, 1002):
        pfm = os.path.join(args.workdir, f"ref-{args.ref_spp}-{seed}.pfm")
        if not os.path.exists(pfm):
            s = render(args.pathview, pfm, args.ref_spp, "mis", seed)
            print(f"reference half seed {seed}: {args.ref_spp} spp in {s['seconds']:.0f} s", flush=True)
        halves.append(read_pfm_luminance(pfm))
    a, b = halves
    ref = [[0.5 * (p + q) for p, q in zip(ra, rb)] for ra, rb in zip(a, b)]
    ref_var = [[0.25 * (p - q) ** 2 for p, q in zip(ra, rb)] for ra, rb in zip(a, b)]
    for name, region in REGIONS.items():
        px = pixels(region)
        mean = sum(ref[y][x] for x, y in px) / len(px)
        noise = math.sqrt(sum(ref_var[y][x] for x, y in px) / len(px)) / mean
        print(f"reference {name} {region}: {len(px)} px, mean luminance {mean:.4f}, own rel. RMS {100 * noise:.2f}%")

    print("| mode | spp | seconds | " + " | ".join(f"{n} rel. RMS" for n in REGIONS) + " |")
    print("|---|---:|---:|" + "---:|" * len(REGIONS))
    for mode in args.modes.split(","):
        for spp in map(int, args.spps.split(",")):
            pfm = os.path.join(args.workdir, f"{mode}-{spp}.pfm")
            s = render(args.pathview, pfm, spp, mode, 0)
            img = read_pfm_luminance(pfm)
            cells = []
            for region in REGIONS.values():
                px = pixels(region)
                mean = sum(ref[y][x] for x, y in px) / len(px)
                mse = sum((img[y][x] - ref[y][x]) ** 2 - ref_var[y][x] for x, y in px) / len(px)
                cells.append(f"{100 * math.sqrt(max(mse, 0.0)) / mean:.1f}%")
            print(f"| {mode} | {spp} | {s['seconds']:.1f} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
