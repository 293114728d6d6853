"""Writes a copy of a Mitsuba XML scene in the subset that render_xml.py (the Cycles reference
script in ../shared/references/cornell-box/) renders: every shape as a world-space OBJ (face
normals), every BSDF a diffuse one of constant reflectance (a texture becomes its mean linear
colour; conductors and dielectrics grey 0.5), area emitters on OBJs with a black BSDF, the
sensor as a lookat with explicit clips and a box filter. Both renderers then render exactly the
same scene: an all-diffuse test of where VPLs go (issue 17). Runs inside Blender (its Python
decodes the textures):
  blender -b --factory-startup -P bench/tools/flatten_for_cycles.py -- SCENE.xml OUT_DIR WIDTH HEIGHT"""
import math
import os
import struct
import sys
import xml.etree.ElementTree as ET

import bpy

argv = sys.argv[sys.argv.index("--") + 1:]
src, out_dir, width, height = argv[0], argv[1], int(argv[2]), int(argv[3])
base = os.path.dirname(os.path.abspath(src))
os.makedirs(os.path.join(out_dir, "meshes"), exist_ok=True)
root = ET.parse(src).getroot()
defaults = {d.get("name"): d.get("value") for d in root.findall("default")}


def value(el):
    v = el.get("value", "")
    for k, d in defaults.items():
        v = v.replace("$" + k, d)
    return v


def prop(el, *names):
    for c in el:
        if c.get("name") in names:
            return c
    return None


def matrix_of(el):
    t = el.find("transform")
    if t is None:
        return [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    m = t.find("matrix")
    assert m is not None and len(t) == 1, "only a single <matrix> transform is supported"
    v = [float(x) for x in m.get("value").replace(",", " ").split()]
    return [v[0:4], v[4:8], v[8:12], v[12:16]]


def xform(m, p):
    return [sum(m[r][c] * p[c] for c in range(3)) + m[r][3] for r in range(3)]


def det3(m):
    return (m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
            m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]))


def read_ply(path):
    """Positions and faces of a binary little-endian PLY (vertex floats, face list uint8/int)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode("ascii").splitlines()
    assert "format binary_little_endian 1.0" in header, path
    elements, current = [], None
    for line in header:
        w = line.split()
        if w[0] == "element":
            current = [w[1], int(w[2]), []]
            elements.append(current)
        elif w[0] == "property":
            current[2].append(w[1:])
    at, V, F = end, [], []
    for name, count, props in elements:
        if name == "vertex":
            assert all(p[0] == "float" for p in props), path
            names = [p[1] for p in props]
            n = len(props)
            for i in range(count):
                vals = struct.unpack_from("<%df" % n, data, at)
                at += 4 * n
                V.append([vals[names.index("x")], vals[names.index("y")], vals[names.index("z")]])
        elif name == "face":
            assert props == [["list", "uint8", "int", "vertex_indices"]] or props == [["list", "uchar", "int", "vertex_indices"]], path
            for i in range(count):
                k = data[at]
                idx = struct.unpack_from("<%di" % k, data, at + 1)
                at += 1 + 4 * k
                for j in range(1, k - 1):
                    F.append((idx[0], idx[j], idx[j + 1]))
        else:
            raise SystemExit("unsupported PLY element " + name)
    return V, F


def srgb_to_linear(c):
    return c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4


def texture_mean(path):
    im = bpy.data.images.load(path)
    im.scale(64, 64)
    px = im.pixels[:]
    s = [0.0, 0.0, 0.0]
    for i in range(0, len(px), 4):
        for c in range(3):
            s[c] += srgb_to_linear(px[i + c])
    n = len(px) // 4
    return [x / n for x in s]


def reflectance_of(b):
    if b.get("type") == "twosided":
        return reflectance_of([c for c in b if c.tag == "bsdf"][0])
    if b.get("type") != "diffuse":
        return [0.5, 0.5, 0.5]
    r = prop(b, "reflectance")
    if r is None:
        return [0.5, 0.5, 0.5]
    if r.tag == "texture":
        return texture_mean(os.path.join(base, value(prop(r, "filename"))))
    return [float(x) for x in value(r).replace(",", " ").split()]


out = ET.Element("scene", {"version": "3.0.0"})
reflect = {b.get("id"): reflectance_of(b) for b in root.findall("bsdf")}
for bid, rgb in reflect.items():
    ET.SubElement(ET.SubElement(out, "bsdf", {"type": "diffuse", "id": bid}), "rgb",
                  {"name": "reflectance", "value": "%.6f, %.6f, %.6f" % tuple(rgb)})

sen = root.find("sensor")
m = matrix_of(sen)
o = [m[0][3], m[1][3], m[2][3]]
fwd = [m[0][2], m[1][2], m[2][2]]
up = [m[0][1], m[1][1], m[2][1]]
s = ET.SubElement(out, "sensor", {"type": "perspective"})
ET.SubElement(s, "float", {"name": "fov", "value": value(prop(sen, "fov"))})
axis = prop(sen, "fov_axis", "fovAxis")
ET.SubElement(s, "string", {"name": "fov_axis", "value": value(axis) if axis is not None else "x"})
for name, default in (("near_clip", "0.01"), ("far_clip", "10000")):
    p = prop(sen, name, name.replace("_c", "C"))
    ET.SubElement(s, "float", {"name": name, "value": value(p) if p is not None else default})
t = ET.SubElement(s, "transform", {"name": "to_world"})
ET.SubElement(t, "lookat", {"origin": "%.9g, %.9g, %.9g" % tuple(o),
                            "target": "%.9g, %.9g, %.9g" % tuple(o[i] + fwd[i] for i in range(3)),
                            "up": "%.9g, %.9g, %.9g" % tuple(up)})
film = ET.SubElement(s, "film", {"type": "hdrfilm"})
ET.SubElement(film, "integer", {"name": "width", "value": str(width)})
ET.SubElement(film, "integer", {"name": "height", "value": str(height)})
ET.SubElement(film, "rfilter", {"type": "box"})

tris = 0
for i, sh in enumerate(root.findall("shape")):
    m = matrix_of(sh)
    if sh.get("type") == "rectangle":
        V, F = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]], [(0, 1, 2), (0, 2, 3)]
    elif sh.get("type") == "ply":
        V, F = read_ply(os.path.join(base, value(prop(sh, "filename"))))
    else:
        raise SystemExit("unsupported shape " + sh.get("type"))
    if det3(m) < 0:  # a mirroring transform turns the winding, and with it the face normals
        F = [(a, c, b) for a, b, c in F]
    name = "mesh%02d.obj" % i
    with open(os.path.join(out_dir, "meshes", name), "w") as f:
        for p in V:
            f.write("v %.7g %.7g %.7g\n" % tuple(xform(m, p)))
        for a, b, c in F:
            f.write("f %d %d %d\n" % (a + 1, b + 1, c + 1))
    tris += len(F)
    shape = ET.SubElement(out, "shape", {"type": "obj"})
    ET.SubElement(shape, "string", {"name": "filename", "value": "meshes/" + name})
    ET.SubElement(shape, "boolean", {"name": "face_normals", "value": "true"})
    em = sh.find("emitter")
    if em is not None:
        ET.SubElement(ET.SubElement(shape, "bsdf", {"type": "diffuse"}), "rgb", {"name": "reflectance", "value": "0, 0, 0"})
        e = ET.SubElement(shape, "emitter", {"type": "area"})
        ET.SubElement(e, "rgb", {"name": "radiance", "value": value(prop(em, "radiance"))})
    else:
        ET.SubElement(shape, "ref", {"id": sh.find("ref").get("id")})
ET.indent(out)
ET.ElementTree(out).write(os.path.join(out_dir, "scene.xml"))
print("FLATTENED %d shapes, %d triangles -> %s" % (len(root.findall("shape")), tris, out_dir))
