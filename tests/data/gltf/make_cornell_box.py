#!/usr/bin/env python3
"""Writes cornell-box.gltf (buffer embedded as a base64 data URI) and cornell-box.glb: the
Cornell box of ../shared/references/cornell-box/scene.xml (Bitterli geometry, CC0) as glTF 2.0,
for tests/test_gltf.cpp. Diffuse walls are principled with metallic 0, roughness 1 and
KHR_materials_specular specularFactor 0 (no specular lobe); the light is an emissive quad,
emissiveFactor x KHR_materials_emissive_strength = (17, 12, 4). The camera is the XML's:
at (0, 1, 6.8) looking along -z, fov 19.5 deg on a square film.
  python3 tests/data/gltf/make_cornell_box.py [../shared/references/cornell-box/meshes]"""
import base64, json, math, os, struct, sys

here = os.path.dirname(os.path.abspath(__file__))
meshes_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(here, "../../../../shared/references/cornell-box/meshes")
parts = [("floor", "white"), ("ceiling", "white"), ("backwall", "white"), ("leftwall", "red"),
         ("rightwall", "green"), ("shortbox", "white"), ("tallbox", "white"), ("light", "light")]
materials = {
    "white": [0.725, 0.71, 0.68], "red": [0.63, 0.065, 0.05], "green": [0.14, 0.45, 0.091], "light": [0, 0, 0]}
mat_names = list(materials)

blob = bytearray()
views, accessors, meshes, nodes = [], [], [], []
for name, mat in parts:
    pos, idx = [], []
    for line in open(os.path.join(meshes_dir, name + ".obj")):
        t = line.split()
        if t and t[0] == "v":
            pos.append([float(x) for x in t[1:4]])
        elif t and t[0] == "f":
            f = [int(x.split("/")[0]) - 1 for x in t[1:]]
            for i in range(1, len(f) - 1):
                idx += [f[0], f[i], f[i + 1]]
    for data, fmt, target, acc in ((sum(pos, []), "f", 34962, "VEC3"), (idx, "H", 34963, "SCALAR")):
        while len(blob) % 4:
            blob.append(0)
        off = len(blob)
        blob += struct.pack("<%d%s" % (len(data), fmt), *data)
        views.append({"buffer": 0, "byteOffset": off, "byteLength": len(blob) - off, "target": target})
        a = {"bufferView": len(views) - 1, "componentType": 5126 if fmt == "f" else 5123,
             "count": len(data) // 3 if acc == "VEC3" else len(data), "type": acc}
        if acc == "VEC3":
            a["min"] = [min(p[i] for p in pos) for i in range(3)]
            a["max"] = [max(p[i] for p in pos) for i in range(3)]
        accessors.append(a)
    meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": len(accessors) - 2},
                                                 "indices": len(accessors) - 1, "material": mat_names.index(mat)}]})
    nodes.append({"name": name, "mesh": len(meshes) - 1})
nodes.append({"name": "camera", "camera": 0, "translation": [0, 1, 6.8]})

mats = []
for m in mat_names:
    if m == "light":
        mats.append({"name": m, "pbrMetallicRoughness": {"baseColorFactor": [0, 0, 0, 1], "metallicFactor": 0},
                     "emissiveFactor": [1, 12 / 17, 4 / 17],
                     "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 17}}})
    else:
        mats.append({"name": m, "pbrMetallicRoughness": {"baseColorFactor": materials[m] + [1], "metallicFactor": 0,
                                                         "roughnessFactor": 1},
                     "extensions": {"KHR_materials_specular": {"specularFactor": 0}}})

def document(buffer):
    return {"asset": {"version": "2.0", "generator": "manylight tests/data/gltf/make_cornell_box.py"},
            "extensionsUsed": ["KHR_materials_emissive_strength", "KHR_materials_specular"],
            "scene": 0, "scenes": [{"nodes": list(range(len(nodes)))}], "nodes": nodes, "meshes": meshes,
            "materials": mats, "accessors": accessors, "bufferViews": views, "buffers": [buffer],
            "cameras": [{"type": "perspective", "perspective": {"yfov": math.radians(19.5), "aspectRatio": 1.0,
                                                                 "znear": 0.01, "zfar": 10000}}]}

gltf = document({"byteLength": len(blob),
                 "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(blob)).decode()})
with open(os.path.join(here, "cornell-box.gltf"), "w") as f:
    json.dump(gltf, f, indent=1)
    f.write("\n")
js = json.dumps(document({"byteLength": len(blob)})).encode()
js += b" " * (-len(js) % 4)
bin_ = bytes(blob) + b"\0" * (-len(blob) % 4)
with open(os.path.join(here, "cornell-box.glb"), "wb") as f:
    f.write(struct.pack("<4sII", b"glTF", 2, 12 + 8 + len(js) + 8 + len(bin_)))
    f.write(struct.pack("<I4s", len(js), b"JSON") + js)
    f.write(struct.pack("<I4s", len(bin_), b"BIN\0") + bin_)
