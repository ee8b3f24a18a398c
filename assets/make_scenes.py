#!/usr/bin/env python3
"""Writes the geometry and materials of two test scenes (standard library only,
deterministic output; the committed files are exactly what this prints):

  assets/veach-mis/veach-mis.{obj,mtl}                 Veach's MIS test (thesis fig. 9.2)
  assets/cornell-caustics/cornell-caustics.{obj,mtl}   Cornell box, mirror and glass spheres

Run from anywhere: python3 assets/make_scenes.py
The camera files (NAME.camera.json) are hand-written and not touched here.
See each folder's README.md for where the numbers come from.
"""

import math
import os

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


if __name__ == "__main__":
    make_veach()
    make_cornell_caustics()
