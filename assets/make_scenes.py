#!/usr/bin/env python3
"""Writes the geometry and materials of three test scenes (standard library only,
deterministic output; the committed files are exactly what this prints):

  assets/veach-mis/veach-mis.{obj,mtl}                 Veach's MIS test (thesis fig. 9.2)
  assets/cornell-caustics/cornell-caustics.{obj,mtl}   Cornell box, mirror and glass spheres
  assets/textured-garden/textured-garden.{obj,mtl}     textures, smooth normals, a cut-out fence
      and its PNG maps

Run from anywhere: python3 assets/make_scenes.py
With --flat-variant DIR it also writes DIR/textured-garden-flat.{obj,mtl}: the
garden's geometry without vt, vn or maps (the per-ray cost comparison in
textured-garden/README.md); that variant is not committed.
The camera files (NAME.camera.json) are hand-written and not touched here.
See each folder's README.md for where the numbers come from.
"""

import math
import os
import struct
import sys
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def fmt(x, decimals=4):
    """A number with at most `decimals` decimals, no trailing zeros, no '-0'."""
    s = f"{x:.{decimals}f}".rstrip("0").rstrip(".")
    return "0" if s in ("-0", "") else s


class Obj:
    """An OBJ under construction: objects of triangles with 1-based indices."""

    def __init__(self, header, decimals=4):
        self.lines = [f"# {h}" if h else "#" for h in header]
        self.n = 0
        self.decimals = decimals

    def obj(self, name, material):
        self.lines += ["", f"o {name}", f"usemtl {material}"]

    def add(self, verts, faces):
        """verts: list of (x, y, z); faces: tuples of 0-based indices into verts
        (convex planar polygons, CCW seen from outside)."""
        base = self.n + 1
        self.lines += ["v " + " ".join(fmt(c, self.decimals) for c in v) for v in verts]
        self.lines += ["f " + " ".join(str(base + i) for i in f) for f in faces]
        self.n += len(verts)

    def text(self):
        return "\n".join(self.lines) + "\n"


def sphere(center, radius, stacks, slices):
    """A UV sphere: `stacks` bands from pole to pole, `slices` around the y axis.
    Faces wind counter-clockwise seen from outside, so the geometric normal
    cross(v1 - v0, v2 - v0) points out (emitters are one-sided along it).
    Between the polar caps the faces are quads: each is an isosceles trapezoid
    (two points on each of two rings, symmetric about a meridian plane), so
    planar: however the loader splits it, the surface is the same, in half the
    text of two triangles."""
    cx, cy, cz = center
    verts = [(cx, cy + radius, cz)]  # north pole
    for i in range(1, stacks):
        theta = math.pi * i / stacks
        y, r = math.cos(theta), math.sin(theta)
        for j in range(slices):
            phi = 2.0 * math.pi * j / slices
            verts.append((cx + radius * r * math.cos(phi), cy + radius * y, cz - radius * r * math.sin(phi)))
    verts.append((cx, cy - radius, cz))  # south pole
    south = len(verts) - 1

    def ring(i, j):  # vertex j of ring i (1 .. stacks - 1)
        return 1 + (i - 1) * slices + j % slices

    faces = []
    for j in range(slices):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for i in range(1, stacks - 1):
        for j in range(slices):
            a, b = ring(i, j), ring(i, j + 1)
            c, d = ring(i + 1, j), ring(i + 1, j + 1)
            faces.append((a, c, d, b))
    for j in range(slices):
        faces.append((ring(stacks - 1, j), south, ring(stacks - 1, j + 1)))
    return verts, faces


def quad(p0, p1, p2, p3):
    """Four corners counter-clockwise seen from the front."""
    return [p0, p1, p2, p3], [(0, 1, 2), (0, 2, 3)]


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def add(a, b):
    return tuple(x + y for x, y in zip(a, b))


def scale(a, s):
    return tuple(x * s for x in a)


def normalize(a):
    n = math.sqrt(sum(x * x for x in a))
    return tuple(x / n for x in a)


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def luminance(c):
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def write(path, text):
    with open(path, "w", newline="\n") as f:
        f.write(text)
    print(f"wrote {os.path.relpath(path, os.path.dirname(HERE))} ({len(text.encode())} bytes)")


# --- Veach's MIS scene -------------------------------------------------------

# Camera of the Mitsuba/Marschner version of the scene (veach-mis.camera.json).
VEACH_EYE = (0.0, 6.0, 27.5)
# Four spherical lights in a row, radii in the ratio 1:3:9:27 as in Veach's
# scene; radiance scales as 1/r^2 so every light emits the same power
# (pi * area * Ke = 4 pi^2 r^2 Ke). VEACH_POWER_KE is Ke * r^2 in luminance.
VEACH_LIGHT_Y = 0.0
VEACH_LIGHTS = [  # (x, radius, colour before normalising to luminance 1)
    (-3.75, 1.0 / 30.0, (0.55, 0.65, 1.0)),   # blue
    (-1.25, 0.1, (0.55, 1.0, 0.45)),          # green
    (1.25, 0.3, (1.0, 0.85, 0.45)),           # yellow
    (3.75, 0.9, (1.0, 0.5, 0.45)),            # red
]
VEACH_POWER_KE = 0.5
# Plates from the top of the image (far, smooth) to the bottom (near, rough):
# (centre y, centre z, length along the slope, GGX alpha). Each plate is tilted
# so that its normal halves the angle between the camera and the middle of the
# light row: the mirror direction of every plate points at the lights.
VEACH_PLATES = [
    (-2.40, -0.15, 1.00, 0.005),
    (-2.85, 1.10, 1.10, 0.02),
    (-3.30, 2.45, 1.20, 0.05),
    (-3.70, 3.90, 1.30, 0.1),
]
VEACH_PLATE_HALF_WIDTH = 4.5
VEACH_PLATE_REFLECTANCE = (0.7, 0.7, 0.7)
# A dim diffuse floor and back wall, so the plates stand out from a dark room.
VEACH_FLOOR_Y = -4.2
VEACH_BACK_Z = -4.0
VEACH_ROOM_KD = (0.05, 0.05, 0.05)


def veach_light_ke(radius, colour):
    c = scale(colour, 1.0 / luminance(colour))
    return scale(c, VEACH_POWER_KE / (radius * radius))


def make_veach():
    o = Obj([
        "Veach's multiple-importance-sampling test scene (Veach's thesis, fig. 9.2),",
        "generated by assets/make_scenes.py; see README.md in this folder.",
        "Four glossy plates (GGX alpha 0.005, 0.02, 0.05, 0.1 from top to bottom)",
        "reflect four spherical lights of radii 1/30, 0.1, 0.3, 0.9 and equal power.",
    ])
    o.lines.append("mtllib veach-mis.mtl")
    mtl = [
        "# Materials of veach-mis.obj, generated by assets/make_scenes.py.",
        "# Plates: GGX conductors through the PBR extension (Pm 1, Kd = reflectance,",
        "# alpha = Pr^2), since 'Ns' at or above 1000 means a perfect mirror.",
        "# Lights: Ke * r^2 has luminance 1 for each, so all four emit equal power.",
    ]
    light_mid = (0.0, VEACH_LIGHT_Y, 0.0)
    for k, (y, z, length, alpha) in enumerate(VEACH_PLATES, start=1):
        c = (0.0, y, z)
        n = normalize(add(normalize(sub(VEACH_EYE, c)), normalize(sub(light_mid, c))))
        t = normalize(cross(n, (1.0, 0.0, 0.0)))  # along the slope, in the y-z plane
        h = scale(t, 0.5 * length)
        w = (VEACH_PLATE_HALF_WIDTH, 0.0, 0.0)
        corners = [sub(sub(c, w), h), add(sub(c, h), w), add(add(c, w), h), add(sub(c, w), h)]
        v, f = quad(*corners)
        # Wind the quad so its geometric normal is n (the reflecting side).
        e = cross(sub(v[1], v[0]), sub(v[2], v[0]))
        if sum(a * b for a, b in zip(e, n)) < 0.0:
            f = [(a, c2, b) for a, b, c2 in f]
        name = f"plate{k}"
        o.obj(name, name)
        o.add(v, f)
        mtl += ["", f"newmtl {name}", "Kd " + " ".join(fmt(x) for x in VEACH_PLATE_REFLECTANCE),
                "Pm 1", f"Pr {fmt(math.sqrt(alpha))}"]
    for k, (x, radius, colour) in enumerate(VEACH_LIGHTS, start=1):
        name = f"light{k}"
        o.obj(name, name)
        o.add(*sphere((x, VEACH_LIGHT_Y, 0.0), radius, 24, 48))
        ke = veach_light_ke(radius, colour)
        mtl += ["", f"newmtl {name}", "Kd 0 0 0", "Ke " + " ".join(fmt(x) for x in ke)]
    # Floor (facing up) and back wall (facing the camera).
    fy, bz = VEACH_FLOOR_Y, VEACH_BACK_Z
    o.obj("floor", "room")
    o.add(*quad((-20.0, fy, 40.0), (20.0, fy, 40.0), (20.0, fy, bz), (-20.0, fy, bz)))
    o.obj("back_wall", "room")
    o.add(*quad((-20.0, fy, bz), (20.0, fy, bz), (20.0, 20.0, bz), (-20.0, 20.0, bz)))
    mtl += ["", "newmtl room", "Kd " + " ".join(fmt(x) for x in VEACH_ROOM_KD)]
    d = os.path.join(HERE, "veach-mis")
    os.makedirs(d, exist_ok=True)
    write(os.path.join(d, "veach-mis.obj"), o.text())
    write(os.path.join(d, "veach-mis.mtl"), "\n".join(mtl) + "\n")


# --- Cornell box with caustics -----------------------------------------------

# smallpt's arrangement in the Cornell box's millimetres: the mirror sphere
# left and back, the glass sphere right and front, both resting on the floor.
# (+x is the camera's left: the red wall is at x = 556.)
CAUSTICS_RADIUS = 100.0
CAUSTICS_MIRROR = (390.0, CAUSTICS_RADIUS, 370.0)
CAUSTICS_GLASS = (165.0, CAUSTICS_RADIUS, 130.0)
CAUSTICS_STACKS, CAUSTICS_SLICES = 96, 192
CORNELL_KEEP = ["floor", "ceiling", "back_wall", "right_wall", "left_wall", "light"]


def cornell_walls():
    """The walls and light of assets/cornell-box/cornell-box.obj (the blocks are dropped)."""
    path = os.path.join(HERE, "cornell-box", "cornell-box.obj")
    objects, current = {}, None
    with open(path) as f:
        for line in f:
            w = line.split()
            if not w or w[0].startswith("#"):
                continue
            if w[0] == "o":
                current = w[1]
                objects[current] = {"material": None, "verts": [], "faces": []}
            elif w[0] == "usemtl":
                objects[current]["material"] = w[1]
            elif w[0] == "v":
                objects[current]["verts"].append(tuple(float(x) for x in w[1:4]))
            elif w[0] == "f":
                ob = objects[current]
                n = len(ob["verts"])
                ob["faces"].append(tuple(n + int(i) if int(i) < 0 else None for i in w[1:]))
    for name in CORNELL_KEEP:
        ob = objects[name]
        assert all(i is not None for f in ob["faces"] for i in f), "cornell-box.obj uses relative indices"
    return [(name, objects[name]) for name in CORNELL_KEEP]


def make_cornell_caustics():
    o = Obj([
        "The Cornell box (walls and light of assets/cornell-box, millimetres; the two",
        "blocks removed) with a mirror sphere (left, back) and a glass sphere (right,",
        "front), generated by assets/make_scenes.py; see README.md in this folder.",
        f"Spheres: radius {fmt(CAUSTICS_RADIUS)}, {CAUSTICS_STACKS} x {CAUSTICS_SLICES} flat facets.",
    ], decimals=3)
    o.lines.append("mtllib cornell-caustics.mtl")
    for name, ob in cornell_walls():
        o.obj(name, ob["material"])
        o.add(ob["verts"], ob["faces"])  # polygons; the loader triangulates them
    o.obj("mirror_sphere", "mirror")
    o.add(*sphere(CAUSTICS_MIRROR, CAUSTICS_RADIUS, CAUSTICS_STACKS, CAUSTICS_SLICES))
    o.obj("glass_sphere", "glass")
    o.add(*sphere(CAUSTICS_GLASS, CAUSTICS_RADIUS, CAUSTICS_STACKS, CAUSTICS_SLICES))

    with open(os.path.join(HERE, "cornell-box", "cornell-box.mtl")) as f:
        cornell_mtl = f.read().rstrip("\n")
    mtl = [
        "# Materials of cornell-caustics.obj, generated by assets/make_scenes.py:",
        "# those of assets/cornell-box/cornell-box.mtl (copied below), a perfect",
        "# mirror (illum 3 without Ns) and smooth glass of index 1.5 (illum 7 without Ns).",
        "",
        cornell_mtl,
        "",
        "newmtl mirror",
        "Kd 0 0 0",
        "Ks 0.95 0.95 0.95",
        "illum 3",
        "",
        "newmtl glass",
        "Kd 0 0 0",
        "Ni 1.5",
        "illum 7",
    ]
    d = os.path.join(HERE, "cornell-caustics")
    os.makedirs(d, exist_ok=True)
    write(os.path.join(d, "cornell-caustics.obj"), o.text())
    write(os.path.join(d, "cornell-caustics.mtl"), "\n".join(mtl) + "\n")


# --- Textured garden -----------------------------------------------------------

def png_bytes(width, height, rows, channels):
    """An 8-bit PNG (grey for channels 1, RGB for 3); rows: top row first, each a
    bytes object of width * channels values. zlib level 9, no filter: deterministic."""
    colour_type = {1: 0, 3: 2}[channels]

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    raw = b"".join(b"\x00" + r for r in rows)
    header = struct.pack(">IIBBBBB", width, height, 8, colour_type, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", header) + chunk(b"IDAT", zlib.compress(raw, 9)) +
            chunk(b"IEND", b""))


def write_binary(path, data):
    with open(path, "wb") as f:
        f.write(data)
    print(f"wrote {os.path.relpath(path, os.path.dirname(HERE))} ({len(data)} bytes)")


GARDEN_TEXELS = 64
# sRGB bytes of the floor's two tiles and the wall's bricks and mortar.
GARDEN_TILES = ((214, 200, 170), (60, 92, 70))
GARDEN_BRICK, GARDEN_MORTAR = (150, 62, 44), (205, 198, 186)


def garden_floor_png():
    """8 x 8 checker squares of 8 texels: crisp under bilinear filtering."""
    n = GARDEN_TEXELS
    rows = [bytes(c for x in range(n) for c in GARDEN_TILES[(x // 8 + y // 8) % 2]) for y in range(n)]
    return png_bytes(n, n, rows, 3)


def garden_brick_png():
    """Four courses of bricks 32 x 16 texels with 2-texel mortar, every other course
    shifted by half a brick; the brick colour varies a little per brick."""
    n = GARDEN_TEXELS
    rows = []
    for y in range(n):
        course = y // 16
        row = []
        for x in range(n):
            xs = (x + 16 * (course % 2)) % n
            mortar = y % 16 < 2 or xs % 32 < 2
            shade = 0.85 + 0.15 * (((xs // 32) * 7 + course * 3) % 4) / 3.0
            row += GARDEN_MORTAR if mortar else [min(255, round(c * shade)) for c in GARDEN_BRICK]
        rows.append(bytes(row))
    return png_bytes(n, n, rows, 3)


def garden_fence_alpha_png():
    """The fence's coverage (map_d, grey): four vertical slats 8 texels wide with
    8-texel gaps, two cross rails, and a round hole in each slat."""
    n = GARDEN_TEXELS
    rows = []
    for y in range(n):
        row = []
        for x in range(n):
            slat = x % 16 < 8
            rail = 12 <= y < 18 or 46 <= y < 52
            hole = (x % 16 - 3.5) ** 2 + (y - 31.5) ** 2 < 2.5 ** 2
            row.append(255 if (slat and not hole) or rail else 0)
        rows.append(bytes(row))
    return png_bytes(n, n, rows, 1)


# Metres, y up; the camera (textured-garden.camera.json) looks from +z.
GARDEN_FLOOR_HALF = 2.5
GARDEN_FLOOR_TILE_REPEAT = 2      # the checker texture repeats twice across the floor
GARDEN_WALL_Z, GARDEN_WALL_HEIGHT = -2.5, 3.0
GARDEN_WALL_REPEAT = (5, 3)       # brick texture repeats across and up the wall
GARDEN_SPHERE = ((-0.75, 0.6, 0.45), 0.6, 8, 12)   # centre, radius, stacks, slices: low-poly on purpose
GARDEN_SPHERE_KD = (0.8, 0.45, 0.15)
# Fence: a vertical quad from (x0, z0) to (x1, z1), height h, facing the camera.
GARDEN_FENCE = ((-0.5, -1.2), (1.7, -1.3), 1.1)
GARDEN_FENCE_KD = (0.55, 0.42, 0.3)
# Light: a square facing down, high behind the fence (out of view), so the
# slats' shadow falls forward onto the floor in view. Small, for a sharp
# pattern (penumbra ~ 0.2 m * 0.7 m / 2 m = 7 cm).
GARDEN_LIGHT_CENTRE, GARDEN_LIGHT_HALF = (1.5, 2.6, -1.95), 0.1
GARDEN_LIGHT_KE = (400.0, 370.0, 320.0)


def make_textured_garden(flat_dir=None):
    """flat_dir: write the untextured flat variant there instead."""
    flat = flat_dir is not None
    name = "textured-garden-flat" if flat else "textured-garden"
    lines = [
        "# A garden corner: checker-tiled floor, brick wall, a low-poly sphere with",
        "# smooth vertex normals and a fence whose slats are an alpha cut-out (map_d),",
        "# lit by one small area light; generated by assets/make_scenes.py." if not flat else
        "# The untextured, flat-shaded variant of textured-garden (same geometry);",
        "# see README.md in assets/textured-garden." if not flat else
        "# generated by assets/make_scenes.py --flat-variant; not committed.",
        f"mtllib {name}.mtl",
    ]
    counts = {"v": 0, "vt": 0, "vn": 0}

    def emit(kind, values):
        lines.append(kind + " " + " ".join(fmt(c) for c in values))
        counts[kind] += 1
        return counts[kind]

    def textured_quad(obj, material, corners, uvs):
        """corners counter-clockwise seen from the front, with their uv."""
        lines.extend(["", f"o {obj}", f"usemtl {material}"])
        v = [emit("v", p) for p in corners]
        if flat:
            lines.extend([f"f {v[0]} {v[1]} {v[2]}", f"f {v[0]} {v[2]} {v[3]}"])
            return
        t = [emit("vt", uv) for uv in uvs]
        lines.extend([f"f {v[0]}/{t[0]} {v[1]}/{t[1]} {v[2]}/{t[2]}", f"f {v[0]}/{t[0]} {v[2]}/{t[2]} {v[3]}/{t[3]}"])

    h, r = GARDEN_FLOOR_HALF, GARDEN_FLOOR_TILE_REPEAT
    textured_quad("floor", "floor", [(-h, 0, h), (h, 0, h), (h, 0, -h), (-h, 0, -h)], [(0, 0), (r, 0), (r, r), (0, r)])
    wr = GARDEN_WALL_REPEAT
    textured_quad("wall", "brick", [(-h, 0, GARDEN_WALL_Z), (h, 0, GARDEN_WALL_Z), (h, GARDEN_WALL_HEIGHT, GARDEN_WALL_Z),
                                    (-h, GARDEN_WALL_HEIGHT, GARDEN_WALL_Z)], [(0, 0), (wr[0], 0), wr, (0, wr[1])])
    (x0, z0), (x1, z1), fh = GARDEN_FENCE
    textured_quad("fence", "fence", [(x0, 0, z0), (x1, 0, z1), (x1, fh, z1), (x0, fh, z0)], [(0, 0), (1, 0), (1, 1), (0, 1)])

    # Sphere: triangles with a normal per vertex (smooth shading) unless flat.
    centre, radius, stacks, slices = GARDEN_SPHERE
    verts, faces = sphere(centre, radius, stacks, slices)
    lines.extend(["", "o sphere", "usemtl sphere"])
    base_v = counts["v"]
    for p in verts:
        emit("v", p)
    base_n = counts["vn"]
    if not flat:
        for p in verts:
            emit("vn", normalize(sub(p, centre)))
    for f in faces:
        for tri in ([f] if len(f) == 3 else [(f[0], f[1], f[2]), (f[0], f[2], f[3])]):
            if flat:
                lines.append("f " + " ".join(str(base_v + 1 + i) for i in tri))
            else:
                lines.append("f " + " ".join(f"{base_v + 1 + i}//{base_n + 1 + i}" for i in tri))

    (cx, cy, cz), lh = GARDEN_LIGHT_CENTRE, GARDEN_LIGHT_HALF
    lines.extend(["", "o light", "usemtl light"])
    v = [emit("v", p) for p in [(cx - lh, cy, cz - lh), (cx + lh, cy, cz - lh), (cx + lh, cy, cz + lh), (cx - lh, cy, cz + lh)]]
    lines.extend([f"f {v[0]} {v[1]} {v[2]}", f"f {v[0]} {v[2]} {v[3]}"])  # faces down (-y)

    def mean_linear(rgb_bytes_list, weights):
        def lin(c):
            c /= 255.0
            return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4
        return tuple(sum(w * lin(c[i]) for c, w in zip(rgb_bytes_list, weights)) for i in range(3))

    mtl = ["# Materials of " + name + ".obj, generated by assets/make_scenes.py."]
    if flat:
        # Constant colours near the textures' means (the cost comparison needs no match).
        floor_kd = mean_linear(GARDEN_TILES, (0.5, 0.5))
        brick_kd = mean_linear((GARDEN_BRICK, GARDEN_MORTAR), (0.8, 0.2))
        mtl += ["", "newmtl floor", "Kd " + " ".join(fmt(c) for c in floor_kd),
                "", "newmtl brick", "Kd " + " ".join(fmt(c) for c in brick_kd),
                "", "newmtl fence", "Kd " + " ".join(fmt(c) for c in GARDEN_FENCE_KD)]
    else:
        mtl += ["# Kd under a map_Kd is what the material falls back to if the map cannot be read.",
                "", "newmtl floor", "Kd 0.5 0.5 0.5", "map_Kd garden-floor.png",
                "", "newmtl brick", "Kd 0.5 0.5 0.5", "map_Kd garden-brick.png",
                "", "newmtl fence", "Kd " + " ".join(fmt(c) for c in GARDEN_FENCE_KD), "map_d garden-fence-alpha.png"]
    mtl += ["", "newmtl sphere", "Kd " + " ".join(fmt(c) for c in GARDEN_SPHERE_KD),
            "", "newmtl light", "Kd 0 0 0", "Ke " + " ".join(fmt(c) for c in GARDEN_LIGHT_KE)]

    d = flat_dir if flat else os.path.join(HERE, "textured-garden")
    os.makedirs(d, exist_ok=True)
    write(os.path.join(d, name + ".obj"), "\n".join(lines) + "\n")
    write(os.path.join(d, name + ".mtl"), "\n".join(mtl) + "\n")
    if not flat:
        write_binary(os.path.join(d, "garden-floor.png"), garden_floor_png())
        write_binary(os.path.join(d, "garden-brick.png"), garden_brick_png())
        write_binary(os.path.join(d, "garden-fence-alpha.png"), garden_fence_alpha_png())


# --- Spheres for environment light -------------------------------------------

# Three smooth spheres (vn on every vertex) on a grey floor, no emitter: what
# the sky or a map (--env) lights. Units: metres, y up, camera on +z.
ENV_SPHERES = [  # (name, material, centre x, radius)
    ("glass_sphere", "glass", -1.25, 0.5),
    ("gold_sphere", "gold", 0.0, 0.5),
    ("plastic_sphere", "red_plastic", 1.25, 0.5),
]
ENV_STACKS, ENV_SLICES = 32, 64
ENV_FLOOR_HALF = 6.0


def make_env_spheres():
    lines = [
        "# Glass, gold and plastic spheres on a grey floor, no emitter: lit by the",
        "# environment (the sky by default, or --env FILE.hdr|exr). Generated by",
        "# assets/make_scenes.py. Smooth: every vertex has its normal (vn).",
        f"# Spheres: UV spheres of {ENV_STACKS} x {ENV_SLICES} facets.",
        "mtllib env-spheres.mtl",
    ]
    n = 0
    h = ENV_FLOOR_HALF
    lines += ["", "o floor", "usemtl floor"]
    for x, z in ((-h, h), (h, h), (h, -h), (-h, -h)):
        lines += [f"v {fmt(x)} 0 {fmt(z)}", "vn 0 1 0"]
    lines += ["f 1//1 2//2 3//3", "f 1//1 3//3 4//4"]
    n = 4
    for name, material, x, r in ENV_SPHERES:
        verts, faces = sphere((x, r, 0.0), r, ENV_STACKS, ENV_SLICES)
        lines += ["", f"o {name}", f"usemtl {material}"]
        for v in verts:
            nv = normalize(sub(v, (x, r, 0.0)))
            lines += ["v " + " ".join(fmt(c) for c in v), "vn " + " ".join(fmt(c) for c in nv)]
        for f in faces:
            lines.append("f " + " ".join(f"{n + 1 + i}//{n + 1 + i}" for i in f))
        n += len(verts)
    mtl = [
        "# Materials of env-spheres.obj, generated by assets/make_scenes.py.",
        "",
        "newmtl floor",
        "Kd 0.45 0.45 0.45",
        "",
        "newmtl glass",
        "Kd 0 0 0",
        "Ni 1.5",
        "illum 7",
        "",
        "newmtl gold",
        "Kd 1.0 0.71 0.29",
        "Pm 1",
        "Pr 0.25",
        "",
        "newmtl red_plastic",
        "Kd 0.7 0.08 0.05",
        "Pm 0",
        "Pr 0.15",
    ]
    d = os.path.join(HERE, "env-spheres")
    os.makedirs(d, exist_ok=True)
    write(os.path.join(d, "env-spheres.obj"), "\n".join(lines) + "\n")
    write(os.path.join(d, "env-spheres.mtl"), "\n".join(mtl) + "\n")
    write(os.path.join(d, "env-spheres.camera.json"),
          '{\n  "eye": [0.0, 1.3, 4.6],\n  "target": [0.0, 0.45, 0.0],\n  "up": [0.0, 1.0, 0.0],\n  "fov": 36.0\n}\n')


if __name__ == "__main__":
    make_veach()
    make_cornell_caustics()
    make_textured_garden()
    make_env_spheres()
    if len(sys.argv) == 3 and sys.argv[1] == "--flat-variant":
        make_textured_garden(flat_dir=sys.argv[2])
