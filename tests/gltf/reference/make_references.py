#!/usr/bin/env python3
"""Mitsuba 3 references for the glTF reader, by a path independent of dynadog's.

    .venv/bin/python tests/gltf/reference/make_references.py     # ~2 min on 2 idle cores

The project's own skinned, animated dog (dachshund_trot.glb, written by
`dynadog model sample --seed 2 --breed dachshund --anim trot`) is posed here, in numpy, from
the glTF data alone: the GLB's JSON and binary chunks, the animation's samplers (STEP, LINEAR
with slerp, CUBICSPLINE), the node hierarchy's TRS, and linear blend skinning with the inverse
bind matrices. Each pose is written as an OBJ (positions, normals, uvs) and rendered by
Mitsuba 3.9.1 (scalar_rgb) with a diffuse bitmap material from the GLB's base-colour image
(the file's material is metallic 0 with KHR_materials_specular specularFactor 0: Lambertian),
under a uniform environment of radiance 1, seen from the dog's side.

Every pose is rendered twice, two independent halves (seeds SEED_A + i, SEED_B + i), written as
<name>.a.exr and <name>.b.exr (R, G, B float32), with manifest.json: the times, the camera, the
image size and spp, which tests/integration/gltf_crosscheck.rs reads to render the same views from the GLB.
"""

import json
import os
import struct
import sys
import tempfile
import time

import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
GLB = os.path.join(HERE, "dachshund_trot.glb")
TIMES = [0.0, 0.45, 1.3]  # seconds into the 2.97 s trot; 0.45 and 1.3 fall between keys
WIDTH, HEIGHT, FOV_Y = 128, 96, 40.0
SPP_PER_HALF = 4096
SEED_A, SEED_B = 1_000_003, 7_000_019

COMPONENT = {5120: ("b", 1), 5121: ("B", 1), 5122: ("h", 2), 5123: ("H", 2), 5125: ("I", 4), 5126: ("f", 4)}
WIDTHS = {"SCALAR": 1, "VEC2": 2, "VEC3": 3, "VEC4": 4, "MAT4": 16}


def read_glb(path):
    data = open(path, "rb").read()
    magic, version, length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF" and version == 2 and length == len(data)
    offset, js, binary = 12, None, None
    while offset < length:
        size, kind = struct.unpack_from("<II", data, offset)
        chunk = data[offset + 8 : offset + 8 + size]
        if kind == 0x4E4F534A:
            js = json.loads(chunk)
        elif kind == 0x004E4942:
            binary = chunk
        offset += 8 + size
    return js, binary


def accessor(js, binary, index):
    """An accessor as a float64 array of shape (count, width); normalized integers scaled."""
    acc = js["accessors"][index]
    fmt, size = COMPONENT[acc["componentType"]]
    width = WIDTHS[acc["type"]]
    view = js["bufferViews"][acc["bufferView"]]
    start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
    stride = view.get("byteStride", size * width)
    out = np.empty((acc["count"], width))
    for i in range(acc["count"]):
        out[i] = struct.unpack_from("<" + fmt * width, binary, start + i * stride)
    if acc.get("normalized"):
        out /= {"B": 255.0, "H": 65535.0, "b": 127.0, "h": 32767.0}[fmt]
        out = np.maximum(out, -1.0)
    assert "sparse" not in acc
    return out


def quat_matrix(q):
    x, y, z, w = q / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
            [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
            [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
        ]
    )


def slerp(a, b, s):
    d = float(np.dot(a, b))
    if d < 0:
        b, d = -b, -d
    if d > 0.9995:
        q = (1 - s) * a + s * b
    else:
        th = np.arccos(min(d, 1.0))
        q = (np.sin((1 - s) * th) * a + np.sin(s * th) * b) / np.sin(th)
    return q / np.linalg.norm(q)


def sample(times, values, interp, rotation, t):
    n = len(times)
    groups = 3 if interp == "CUBICSPLINE" else 1
    v = values.reshape(n, groups, -1)
    val = v[:, 1] if groups == 3 else v[:, 0]
    if t <= times[0]:
        out = val[0]
    elif t >= times[-1]:
        out = val[-1]
    else:
        k = int(np.searchsorted(times, t, side="right")) - 1
        td = times[k + 1] - times[k]
        s = (t - times[k]) / td
        if interp == "STEP":
            out = val[k]
        elif interp == "LINEAR":
            out = slerp(val[k], val[k + 1], s) if rotation else val[k] + s * (val[k + 1] - val[k])
        else:
            h = [2 * s**3 - 3 * s**2 + 1, s**3 - 2 * s**2 + s, -2 * s**3 + 3 * s**2, s**3 - s**2]
            out = h[0] * val[k] + td * h[1] * v[k, 2] + h[2] * val[k + 1] + td * h[3] * v[k + 1, 0]
    return out / np.linalg.norm(out) if rotation else out


def posed_mesh(js, binary, t):
    nodes = js["nodes"]
    trs = []
    for n in nodes:
        assert "matrix" not in n
        trs.append(
            [
                np.array(n.get("translation", [0, 0, 0]), float),
                np.array(n.get("rotation", [0, 0, 0, 1]), float),
                np.array(n.get("scale", [1, 1, 1]), float),
            ]
        )
    anim = js["animations"][0]
    for ch in anim["channels"]:
        smp = anim["samplers"][ch["sampler"]]
        times = accessor(js, binary, smp["input"])[:, 0]
        values = accessor(js, binary, smp["output"])
        path = ch["target"]["path"]
        slot = {"translation": 0, "rotation": 1, "scale": 2}[path]
        trs[ch["target"]["node"]][slot] = sample(times, values, smp.get("interpolation", "LINEAR"), path == "rotation", t)
    parent = {c: i for i, n in enumerate(nodes) for c in n.get("children", [])}
    local = []
    for tr, q, sc in trs:
        m = np.eye(4)
        m[:3, :3] = quat_matrix(q) * sc[None, :]
        m[:3, 3] = tr
        local.append(m)
    world = [None] * len(nodes)

    def world_of(i):
        if world[i] is None:
            world[i] = (world_of(parent[i]) if i in parent else np.eye(4)) @ local[i]
        return world[i]

    mesh_node = next(i for i, n in enumerate(nodes) if "mesh" in n)
    skin = js["skins"][nodes[mesh_node]["skin"]]
    ibm = accessor(js, binary, skin["inverseBindMatrices"]).reshape(-1, 4, 4).transpose(0, 2, 1)
    joint_m = np.array([world_of(j) @ ibm[k] for k, j in enumerate(skin["joints"])])
    prim = js["meshes"][nodes[mesh_node]["mesh"]]["primitives"][0]
    a = prim["attributes"]
    pos = accessor(js, binary, a["POSITION"])
    nrm = accessor(js, binary, a["NORMAL"])
    uv = accessor(js, binary, a["TEXCOORD_0"])
    joints = accessor(js, binary, a["JOINTS_0"]).astype(int)
    weights = accessor(js, binary, a["WEIGHTS_0"])
    weights /= weights.sum(1, keepdims=True)
    m = np.einsum("vk,vkij->vij", weights, joint_m[joints])
    p = np.einsum("vij,vj->vi", m[:, :3, :3], pos) + m[:, :3, 3]
    n = np.einsum("vji,vj->vi", np.linalg.inv(m[:, :3, :3]), nrm)
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    tri = accessor(js, binary, prim["indices"]).astype(int).reshape(-1, 3)
    return p, n, uv, tri


def write_obj(path, p, n, uv, tri):
    with open(path, "w") as f:
        for v in p:
            f.write("v %.9g %.9g %.9g\n" % tuple(v))
        for v in n:
            f.write("vn %.9g %.9g %.9g\n" % tuple(v))
        # OBJ's v runs up the image; Mitsuba flips it back on load (flip_tex_coords).
        for v in uv:
            f.write("vt %.9g %.9g\n" % (v[0], 1.0 - v[1]))
        for t in tri + 1:
            f.write("f %d/%d/%d %d/%d/%d %d/%d/%d\n" % (t[0], t[0], t[0], t[1], t[1], t[1], t[2], t[2], t[2]))


def main():
    import mitsuba as mi

    mi.set_variant("scalar_rgb")
    js, binary = read_glb(GLB)
    tmp = tempfile.mkdtemp()
    img = js["images"][0]
    view = js["bufferViews"][img["bufferView"]]
    png = os.path.join(tmp, "base_colour.png")
    with open(png, "wb") as f:
        s = view.get("byteOffset", 0)
        f.write(binary[s : s + view["byteLength"]])
    wrap = {33071: "clamp", 10497: "repeat", 33648: "mirror"}[js["samplers"][0].get("wrapS", 10497)]

    # One camera for every time: from the dog's left (+X), framing its rest-time box.
    p0, _, _, _ = posed_mesh(js, binary, TIMES[0])
    lo, hi = p0.min(0), p0.max(0)
    c = (lo + hi) / 2
    half_x = np.tan(np.radians(FOV_Y / 2)) * WIDTH / HEIGHT
    dist = max((hi[2] - lo[2]) / 2 / 0.8 / half_x, (hi[1] - lo[1]) / 2 / 0.8 / np.tan(np.radians(FOV_Y / 2)))
    origin = c + np.array([dist + (hi[0] - lo[0]) / 2, 0.1 * dist, 0.0])
    manifest = {
        "glb": os.path.basename(GLB),
        "mitsuba": mi.__version__,
        "variant": "scalar_rgb",
        "width": WIDTH,
        "height": HEIGHT,
        "fov_y": FOV_Y,
        "origin": origin.tolist(),
        "target": c.tolist(),
        "environment": 1.0,
        "spp_per_half": SPP_PER_HALF,
        "seeds": [SEED_A, SEED_B],
        "poses": [],
        "date": time.strftime("%Y-%m-%d"),
    }
    for i, t in enumerate(TIMES):
        p, n, uv, tri = posed_mesh(js, binary, t)
        obj = os.path.join(tmp, f"pose{i}.obj")
        write_obj(obj, p, n, uv, tri)
        scene = mi.load_dict(
            {
                "type": "scene",
                "integrator": {"type": "path"},
                "sensor": {
                    "type": "perspective",
                    "fov": FOV_Y,
                    "fov_axis": "y",
                    "to_world": mi.ScalarTransform4f().look_at(origin=origin.tolist(), target=c.tolist(), up=[0, 1, 0]),
                    "film": {"type": "hdrfilm", "width": WIDTH, "height": HEIGHT},
                    "sampler": {"type": "independent", "sample_count": SPP_PER_HALF},
                },
                "env": {"type": "constant", "radiance": {"type": "rgb", "value": [1.0, 1.0, 1.0]}},
                "dog": {
                    "type": "obj",
                    "filename": obj,
                    "bsdf": {
                        "type": "diffuse",
                        "reflectance": {"type": "bitmap", "filename": png, "filter_type": "bilinear", "wrap_mode": wrap},
                    },
                },
            }
        )
        name = f"dachshund_trot_t{i}"
        secs = []
        for half, seed in (("a", SEED_A + i), ("b", SEED_B + i)):
            t0 = time.time()
            image = mi.render(scene, seed=seed, spp=SPP_PER_HALF)
            secs.append(round(time.time() - t0, 1))
            rgb = np.ascontiguousarray(np.asarray(image, dtype=np.float32)[..., :3])
            mi.Bitmap(rgb, mi.Bitmap.PixelFormat.RGB).write(os.path.join(HERE, f"{name}.{half}.exr"))
            print(f"{name}.{half}: t = {t} s, {secs[-1]} s", flush=True)
        manifest["poses"].append({"name": name, "time": t, "seconds": secs})
    with open(os.path.join(HERE, "manifest.json"), "w") as f:
        json.dump(manifest, f, indent=2)
        f.write("\n")


if __name__ == "__main__":
    sys.exit(main())
