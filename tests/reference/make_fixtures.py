#!/usr/bin/env python3
"""Generates the mesh, texture and environment-map fixtures of the Mitsuba cross-check scenes.

Run from anywhere:  .venv/bin/python tests/reference/make_fixtures.py
Writes into tests/scenes/assets/. Deterministic: the same files every run. Needs numpy, Pillow
and mitsuba (only for writing float32 EXR through mi.Bitmap).

Every image is deliberately asymmetric (no mirror or rotational symmetry), so a flipped v, a
mirrored u, a rotated envmap or a wrong wrap mode changes the render visibly.

  letters.png      32x32 sRGB RGB: four coloured quadrants, a white "F" glyph, a dark diagonal
                   stripe and a 1-texel border line; values spread over 0..255 so that sRGB
                   linearisation (raw=false) vs raw=true differs strongly.
  gray_blocks.jpg  32x32 single-channel (Y) baseline JPEG, quality 100: sixteen 8x8 blocks of
                   constant grey aligned to the DCT grid, so every decoder reproduces the exact
                   8-bit values (DC-only blocks, no colour conversion, no chroma upsampling).
  float_tex.exr    32x16 float32 RGB, linear: smooth gradients plus a sharp bright diamond.
  envmap.exr       128x64 float32 RGB lat-long map: sky gradient, darker ground, a red blob,
                   a green vertical band, a blue/white checker patch, a yellow disc below the
                   horizon and a thin magenta meridian line at u = 0.
  card.obj         a [-1,1]^2 quad in z = 0 (one polygon face, fan-triangulated) with v/vt/vn.
  lowpoly_sphere.obj  UV sphere, 12 x 7 segments, with analytic normals and uvs.
  card_ascii.ply   ASCII PLY of the same quad as two triangles: x y z nx ny nz u v.
  blob_binary.ply  binary little-endian PLY, squashed/bumped UV sphere with positions and uvs
                   but NO normals (so Mitsuba recomputes angle-weighted vertex normals) and
                   irregular triangle shapes.
"""

import math
import os
import struct

import numpy as np
from PIL import Image

HERE = os.path.dirname(os.path.abspath(__file__))
ASSETS = os.path.normpath(os.path.join(HERE, "..", "scenes", "assets"))


def write_exr(path, arr):
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    bmp = mi.Bitmap(np.ascontiguousarray(arr.astype(np.float32)), mi.Bitmap.PixelFormat.RGB)
    bmp.write(path)


def letters_png():
    n = 32
    img = np.zeros((n, n, 3), np.uint8)
    img[:16, :16] = (200, 40, 30)  # top-left red
    img[:16, 16:] = (40, 170, 60)  # top-right green
    img[16:, :16] = (30, 60, 210)  # bottom-left blue
    img[16:, 16:] = (230, 210, 40)  # bottom-right yellow
    # white "F" in the top-left quadrant
    img[3:13, 4:6] = 255
    img[3:5, 4:12] = 255
    img[7:9, 4:10] = 255
    # dark diagonal stripe over the bottom-right quadrant (top-left to bottom-right)
    for i in range(16, 32):
        img[i, max(16, i - 1) : min(32, i + 2)] = (20, 20, 20)
    # a mid-grey column and row to show gamma (raw vs sRGB)
    img[20:30, 3:6] = (128, 128, 128)
    img[26:29, 3:14] = (64, 64, 64)
    # 1-texel light border on the top and left edges only (clamp/mirror/repeat differ)
    img[0, :] = (250, 250, 250)
    img[:, 0] = (250, 250, 250)
    Image.fromarray(img, "RGB").save(os.path.join(ASSETS, "letters.png"))


def gray_jpeg():
    levels = [16, 200, 96, 240, 48, 160, 8, 128, 224, 64, 176, 32, 112, 248, 80, 144]
    img = np.zeros((32, 32), np.uint8)
    for by in range(4):
        for bx in range(4):
            img[by * 8 : by * 8 + 8, bx * 8 : bx * 8 + 8] = levels[by * 4 + bx]
    path = os.path.join(ASSETS, "gray_blocks.jpg")
    Image.fromarray(img, "L").save(path, quality=100, subsampling=0)
    back = np.asarray(Image.open(path))
    assert np.array_equal(back, img), "JPEG does not decode exactly"


def float_tex():
    w, h = 32, 16
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    u = (x + 0.5) / w
    v = (y + 0.5) / h
    r = 0.05 + 0.85 * u
    g = 0.05 + 0.8 * (1 - v) * (0.5 + 0.5 * np.sin(6.0 * u))
    b = 0.1 + 0.6 * v * v
    img = np.stack([r, g, b], -1)
    # sharp bright diamond in the upper-left area
    d = np.abs(x - 8.5) + np.abs(y - 4.5)
    img[d < 3.5] = (0.9, 0.9, 0.2)
    write_exr(os.path.join(ASSETS, "float_tex.exr"), img)


def envmap():
    w, h = 128, 64
    y, x = np.mgrid[0:h, 0:w].astype(np.float64)
    u = (x + 0.5) / w
    v = (y + 0.5) / h
    theta = v * math.pi
    phi = u * 2 * math.pi
    d = np.stack([np.sin(phi) * np.sin(theta), np.cos(theta), -np.cos(phi) * np.sin(theta)], -1)
    elev = 0.5 * math.pi - theta
    img = np.zeros((h, w, 3))
    sky = np.clip(np.sin(np.maximum(elev, 0)), 0, 1)[..., None]
    img[:] = (1 - sky) * np.array([0.9, 0.85, 0.8]) + sky * np.array([0.25, 0.45, 1.0])
    ground = elev < 0
    img[ground] = np.array([0.25, 0.18, 0.1]) * (0.6 + 0.4 * np.cos(3 * phi[ground]))[..., None]

    def blob(dir_phi, dir_elev, radius_deg):
        c = np.array(
            [
                math.sin(dir_phi) * math.cos(dir_elev),
                math.sin(dir_elev),
                -math.cos(dir_phi) * math.cos(dir_elev),
            ]
        )
        return np.degrees(np.arccos(np.clip(d @ c, -1, 1))) < radius_deg

    img[blob(math.radians(60), math.radians(35), 14)] = (6.0, 1.2, 0.6)  # red blob
    img[blob(math.radians(250), math.radians(-30), 12)] = (1.5, 1.4, 0.2)  # yellow disc
    band = (np.abs(u - 0.82) < 0.03) & (elev > -0.2) & (elev < 1.1)
    img[band] = (0.2, 2.0, 0.3)  # green vertical band
    patch = (u > 0.30) & (u < 0.42) & (elev > 0.15) & (elev < 0.6)
    chk = ((x.astype(int) // 3 + y.astype(int) // 3) % 2 == 0) & patch
    img[patch] = (0.1, 0.2, 1.6)
    img[chk] = (2.0, 2.0, 2.0)
    img[:, 0] = (1.5, 0.1, 1.5)  # magenta meridian at u = 0 (one texel, wraps)
    write_exr(os.path.join(ASSETS, "envmap.exr"), img.astype(np.float32))


def card_obj():
    text = """# unit card in z = 0, facing +z; uv (0,0) at the bottom-left corner
o card
v -1 -1 0
v 1 -1 0
v 1 1 0
v -1 1 0
vt 0 0
vt 1 0
vt 1 1
vt 0 1
vn 0 0 1
f 1/1/1 2/2/1 3/3/1 4/4/1
"""
    with open(os.path.join(ASSETS, "card.obj"), "w") as f:
        f.write(text)


def card_ply():
    verts = [(-1, -1, 0, 0, 0, 1, 0, 0), (1, -1, 0, 0, 0, 1, 1, 0), (1, 1, 0, 0, 0, 1, 1, 1), (-1, 1, 0, 0, 0, 1, 0, 1)]
    faces = [(0, 1, 2), (0, 2, 3)]
    lines = [
        "ply",
        "format ascii 1.0",
        "comment unit card in z = 0, facing +z",
        f"element vertex {len(verts)}",
        "property float x",
        "property float y",
        "property float z",
        "property float nx",
        "property float ny",
        "property float nz",
        "property float u",
        "property float v",
        f"element face {len(faces)}",
        "property list uchar int vertex_indices",
        "end_header",
    ]
    lines += [" ".join(str(c) for c in v) for v in verts]
    lines += ["3 " + " ".join(str(i) for i in f) for f in faces]
    with open(os.path.join(ASSETS, "card_ascii.ply"), "w") as f:
        f.write("\n".join(lines) + "\n")


def uv_sphere(nu, nv, radius_fn):
    """Lat-long sphere with a duplicated seam column and one pole vertex per segment."""
    verts, uvs, norms, faces = [], [], [], []
    idx = {}
    for j in range(nv + 1):
        for i in range(nu + 1):
            if j in (0, nv) and i == nu:
                continue
            u = (i + (0.5 if j in (0, nv) else 0.0)) / nu
            t = j / nv
            th = t * math.pi
            ph = u * 2 * math.pi
            n = (math.sin(th) * math.cos(ph), math.cos(th), -math.sin(th) * math.sin(ph))
            r = radius_fn(th, ph)
            idx[(i, j)] = len(verts)
            verts.append(tuple(r * c for c in n))
            norms.append(n)
            uvs.append((u, 1 - t))
    for j in range(nv):
        for i in range(nu):
            if j == 0:
                faces.append((idx[(i, 0)], idx[(i, 1)], idx[(i + 1, 1)]))
            elif j == nv - 1:
                faces.append((idx[(i, j)], idx[(i, nv)], idx[(i + 1, j)]))
            else:
                a, b, c, d = idx[(i, j)], idx[(i, j + 1)], idx[(i + 1, j + 1)], idx[(i + 1, j)]
                faces.append((a, b, c))
                faces.append((a, c, d))
    return verts, norms, uvs, faces


def lowpoly_sphere_obj():
    verts, norms, uvs, faces = uv_sphere(12, 7, lambda th, ph: 1.0)
    out = ["# low-poly UV sphere with analytic normals; faces wind counter-clockwise seen from outside"]
    out += ["v %.6f %.6f %.6f" % v for v in verts]
    out += ["vt %.6f %.6f" % t for t in uvs]
    out += ["vn %.6f %.6f %.6f" % n for n in norms]
    out += ["f " + " ".join(f"{i + 1}/{i + 1}/{i + 1}" for i in f) for f in faces]
    with open(os.path.join(ASSETS, "lowpoly_sphere.obj"), "w") as f:
        f.write("\n".join(out) + "\n")


def blob_ply():
    def radius(th, ph):
        return 1.0 + 0.18 * math.sin(3 * ph) * math.sin(th) ** 2 + 0.12 * math.cos(2 * th)

    verts, _, uvs, faces = uv_sphere(9, 6, radius)
    # squash vertically a little so the triangle angles are irregular
    verts = [(x, 0.8 * y, z) for (x, y, z) in verts]
    header = "\n".join(
        [
            "ply",
            "format binary_little_endian 1.0",
            "comment bumpy blob, positions and uvs, no normals",
            f"element vertex {len(verts)}",
            "property float x",
            "property float y",
            "property float z",
            "property float u",
            "property float v",
            f"element face {len(faces)}",
            "property list uchar int vertex_indices",
            "end_header",
        ]
    ) + "\n"
    with open(os.path.join(ASSETS, "blob_binary.ply"), "wb") as f:
        f.write(header.encode("ascii"))
        for v, t in zip(verts, uvs):
            f.write(struct.pack("<5f", *v, *t))
        for fc in faces:
            f.write(struct.pack("<B3i", 3, *fc))


def main():
    os.makedirs(ASSETS, exist_ok=True)
    letters_png()
    gray_jpeg()
    float_tex()
    envmap()
    card_obj()
    card_ply()
    lowpoly_sphere_obj()
    blob_ply()
    for name in sorted(os.listdir(ASSETS)):
        print(f"{name:24s} {os.path.getsize(os.path.join(ASSETS, name)):7d} bytes")


if __name__ == "__main__":
    main()
