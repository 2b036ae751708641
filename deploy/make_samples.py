#!/usr/bin/env python3
"""Writes a small sample collection of OBJ meshes for the quickstart.

Five shape classes (ellipsoid, torus, box, cylinder, cone), three variants
each, made procedurally so the project ships no mesh data.
Usage: make_samples.py OUT_DIR
"""
import math
import os
import sys


def write_obj(path, vertices, faces):
    with open(path, "w") as f:
        f.write("# radish quickstart sample\n")
        for v in vertices:
            f.write("v %.6f %.6f %.6f\n" % v)
        for face in faces:
            f.write("f " + " ".join(str(i + 1) for i in face) + "\n")


def grid_surface(nu, nv, point, wrap_v=True):
    """Vertices and quads of a (u, v) grid; u open, v wrapping."""
    verts = [point(i / (nu - 1), j / nv) for i in range(nu) for j in range(nv)]
    faces = []
    for i in range(nu - 1):
        for j in range(nv if wrap_v else nv - 1):
            a, b = i * nv + j, i * nv + (j + 1) % nv
            c, d = (i + 1) * nv + (j + 1) % nv, (i + 1) * nv + j
            faces.append((a, b, c, d))
    return verts, faces


def ellipsoid(rx, ry, rz):
    def p(u, v):
        th, ph = math.pi * u, 2 * math.pi * v
        return (rx * math.sin(th) * math.cos(ph), ry * math.cos(th),
                rz * math.sin(th) * math.sin(ph))
    return grid_surface(24, 32, p)


def torus(big, small):
    def p(u, v):
        a, b = 2 * math.pi * u, 2 * math.pi * v
        return ((big + small * math.cos(b)) * math.cos(a), small * math.sin(b),
                (big + small * math.cos(b)) * math.sin(a))
    return grid_surface(33, 16, p)


def cone(radius, height, top):
    def p(u, v):
        r = radius + (top - radius) * u
        a = 2 * math.pi * v
        return (r * math.cos(a), height * (u - 0.5), r * math.sin(a))
    verts, faces = grid_surface(8, 32, p)
    # Caps as polygons: the reader fan-triangulates them.
    faces.append(tuple(reversed(range(32))))
    faces.append(tuple(range(7 * 32, 8 * 32)))
    return verts, faces


def box(sx, sy, sz):
    verts = [(x * sx, y * sy, z * sz) for x in (-1, 1) for y in (-1, 1)
             for z in (-1, 1)]
    faces = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6),
             (0, 2, 6, 4), (1, 5, 7, 3)]
    return verts, faces


SAMPLES = {
    "ellipsoid-a": ellipsoid(1, 1, 1), "ellipsoid-b": ellipsoid(1.2, 0.9, 1),
    "ellipsoid-c": ellipsoid(1, 1.3, 0.9),
    "torus-a": torus(1, 0.3), "torus-b": torus(1, 0.4), "torus-c": torus(1.2, 0.3),
    "box-a": box(1, 1, 1), "box-b": box(1.2, 1, 0.9), "box-c": box(1, 1.1, 1.3),
    "cylinder-a": cone(0.5, 2, 0.5), "cylinder-b": cone(0.6, 2, 0.6),
    "cylinder-c": cone(0.45, 2.2, 0.45),
    "cone-a": cone(0.8, 1.6, 0.05), "cone-b": cone(0.9, 1.5, 0.1),
    "cone-c": cone(0.7, 1.8, 0.05),
}


def main():
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    out = sys.argv[1]
    os.makedirs(out, exist_ok=True)
    for name, (verts, faces) in SAMPLES.items():
        write_obj(os.path.join(out, name + ".obj"), verts, faces)
    print("wrote %d sample meshes to %s" % (len(SAMPLES), out))


if __name__ == "__main__":
    main()
