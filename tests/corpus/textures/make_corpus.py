#!/usr/bin/env python3
"""Writes the hostile texture corpus: one OBJ + MTL per case, each a textured
quad whose map statement is broken in one way, and the images they name.
Deterministic; run from anywhere: python3 tests/corpus/textures/make_corpus.py"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)


def png(width, height, idat):
    """A PNG with an 8-bit RGB header claiming width x height and the given IDAT payload."""
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0)
    return b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", idat) + chunk(b"IEND", b"")


def checker_png(n=4):
    rows = b""
    for y in range(n):
        rows += b"\x00" + b"".join(bytes((230, 60, 40) if (x + y) % 2 else (40, 80, 220)) for x in range(n))
    return png(n, n, zlib.compress(rows, 9))


def write(name, data):
    path = os.path.join(HERE, name)
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


QUAD = ("v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
        "usemtl m\nf 1/1 2/2 3/3\nf 1/1 3/3 4/4\n")

# case -> the map_Kd line (always line 3 of its MTL file)
CASES = {
    "missing-texture": "map_Kd does-not-exist.png",
    "corrupt-png": "map_Kd corrupt.png",
    "zero-by-zero-png": "map_Kd zero-by-zero.png",
    "huge-header-png": "map_Kd huge-header.png",
    "texture-is-a-folder": "map_Kd folder.png",
    "dotdot-escape-missing": "map_Kd ../../../../nowhere/x.png",
    "dotdot-escape-not-an-image": "map_Kd ../../../../../../../../../../../../etc/passwd",
    "backslash-quoted-name": 'map_Kd -s 2 2 "sub dir\\checker tile.png"',
    "case-mismatch": "map_Kd Checker.PNG",
    "no-file-name": "map_Kd -clamp on",
}

if __name__ == "__main__":
    write("checker.png", checker_png())
    write("sub dir/checker tile.png", checker_png())
    # A real header (4 x 4) whose pixel data is not a zlib stream.
    write("corrupt.png", png(4, 4, b"garbage, not deflate data" * 3)[:-12])
    write("zero-by-zero.png", png(0, 0, zlib.compress(b"")))
    # 65536 x 65536 claimed, 16 bytes of data: the loader must refuse it from the header.
    write("huge-header.png", png(65536, 65536, zlib.compress(b"\x00" * 16)))
    write("folder.png/README", "A folder named like an image: map_Kd folder.png must warn, not read it.\n")
    for case, statement in CASES.items():
        write(case + ".mtl", "newmtl m\nKd 0.25 0.5 0.75\n" + statement + "\n")
        write(case + ".obj", "mtllib " + case + ".mtl\n" + QUAD)
