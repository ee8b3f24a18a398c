#!/usr/bin/env python3
"""Renders veach-mis.obj with --light-sampling bsdf, nee and mis at the same
spp and joins the three PNGs side by side, each labelled, into
veach-mis-modes.png (standard library only; the panels are pathview's own PNG
output, so the tonemapping is exactly pathview's).

  python3 assets/veach-mis/make_modes_png.py [--pathview build/release/app/pathview]
      [--spp 64] [--width 384] [--height 256] [--out assets/veach-mis/veach-mis-modes.png]
"""

import argparse
import json
import os
import struct
import subprocess
import tempfile
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
MODES = ["bsdf", "nee", "mis"]


def read_png_rgb(path):
    """Decodes an 8-bit RGB, non-interlaced PNG (what pathview writes) into rows of bytes."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", path
    pos, idat, width = 8, b"", None
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert (depth, colour, interlace) == (8, 2, 0), f"{path}: not 8-bit RGB"
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw, stride = zlib.decompress(idat), 3 * width
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f, line = raw[y * (stride + 1)], bytearray(raw[y * (stride + 1) + 1:(y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - 3] if i >= 3 else 0
            b = prev[i]
            c = prev[i - 3] if i >= 3 else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                line[i] = (line[i] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 255
        rows.append(line)
        prev = line
    return width, height, rows


def write_png_rgb(path, width, rows):
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))
    raw = b"".join(b"\x00" + bytes(r) for r in rows)
    png = (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, len(rows), 8, 2, 0, 0, 0)) +
           chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b""))
    with open(path, "wb") as f:
        f.write(png)


# A 5x7 pixel font for the labels: only the characters they use.
FONT = {
    "B": ["11110", "10001", "10001", "11110", "10001", "10001", "11110"],
    "D": ["11110", "10001", "10001", "10001", "10001", "10001", "11110"],
    "E": ["11111", "10000", "10000", "11110", "10000", "10000", "11111"],
    "F": ["11111", "10000", "10000", "11110", "10000", "10000", "10000"],
    "I": ["01110", "00100", "00100", "00100", "00100", "00100", "01110"],
    "M": ["10001", "11011", "10101", "10101", "10001", "10001", "10001"],
    "N": ["10001", "11001", "10101", "10011", "10001", "10001", "10001"],
    "P": ["11110", "10001", "10001", "11110", "10000", "10000", "10000"],
    "S": ["01111", "10000", "10000", "01110", "00001", "00001", "11110"],
    "0": ["01110", "10001", "10011", "10101", "11001", "10001", "01110"],
    "1": ["00100", "01100", "00100", "00100", "00100", "00100", "01110"],
    "2": ["01110", "10001", "00001", "00010", "00100", "01000", "11111"],
    "3": ["11110", "00001", "00001", "01110", "00001", "00001", "11110"],
    "4": ["00010", "00110", "01010", "10010", "11111", "00010", "00010"],
    "5": ["11111", "10000", "11110", "00001", "00001", "10001", "01110"],
    "6": ["00110", "01000", "10000", "11110", "10001", "10001", "01110"],
    "7": ["11111", "00001", "00010", "00100", "01000", "01000", "01000"],
    "8": ["01110", "10001", "10001", "01110", "10001", "10001", "01110"],
    "9": ["01110", "10001", "10001", "01111", "00001", "00010", "01100"],
    " ": ["00000"] * 7,
}


def draw_text(rows, x0, y0, text, scale=2):
    """White text with a one-pixel black outline, top-left at (x0, y0)."""
    def plot(x, y, v):
        if 0 <= y < len(rows) and 0 <= 3 * x < len(rows[y]):
            rows[y][3 * x:3 * x + 3] = bytes([v, v, v])
    for pass_value in (0, 255):
        for k, ch in enumerate(text):
            for gy, line in enumerate(FONT[ch]):
                for gx, bit in enumerate(line):
                    if bit != "1":
                        continue
                    for sy in range(scale):
                        for sx in range(scale):
                            x = x0 + (6 * k + gx) * scale + sx
                            y = y0 + gy * scale + sy
                            if pass_value == 0:
                                for dx in (-1, 0, 1):
                                    for dy in (-1, 0, 1):
                                        plot(x + dx, y + dy, 0)
                            else:
                                plot(x, y, 255)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--pathview", default="build/release/app/pathview")
    ap.add_argument("--spp", type=int, default=64)
    ap.add_argument("--width", type=int, default=384)
    ap.add_argument("--height", type=int, default=256)
    ap.add_argument("--out", default=os.path.join(HERE, "veach-mis-modes.png"))
    args = ap.parse_args()

    panels = []
    with tempfile.TemporaryDirectory() as tmp:
        for mode in MODES:
            png = os.path.join(tmp, f"{mode}.png")
            res = subprocess.run([args.pathview, "render", os.path.join(HERE, "veach-mis.obj"), "--out", png,
                                  "--spp", str(args.spp), "--width", str(args.width), "--height", str(args.height),
                                  "--light-sampling", mode, "--json"],
                                 check=True, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
            summary = json.loads(res.stdout)
            print(mode, json.dumps(summary))
            panels.append(read_png_rgb(png))
    width = sum(w for w, _, _ in panels) + 2 * (len(panels) - 1)
    rows = []
    for y in range(args.height):
        row = bytearray()
        for k, (_, _, r) in enumerate(panels):
            if k:
                row += bytes([128] * 6)  # a 2-pixel grey divider
            row += r[y]
        rows.append(row)
    for k, mode in enumerate(MODES):
        draw_text(rows, k * (args.width + 2) + 6, 6, f"{mode.upper()} {args.spp} SPP")
    write_png_rgb(args.out, width, rows)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
