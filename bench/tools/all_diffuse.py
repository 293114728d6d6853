#!/usr/bin/env python3
"""Writes an all-diffuse copy of a Mitsuba XML scene: every named BSDF becomes a two-sided
diffuse one (a diffuse BSDF keeps its reflectance, texture included; conductors and dielectrics
become grey 0.5), and file names become absolute so the copy may live anywhere. Used for the
issue 17 generator benchmarks (a cleaner test of where VPLs go, and a subset render_xml.py and
Cycles agree on).
    python3 bench/tools/all_diffuse.py SCENE.xml OUT.xml"""
import os
import sys
import xml.etree.ElementTree as ET


def diffuse_of(bsdf):
    """The <bsdf type="diffuse"> inside `bsdf` (itself, or wrapped in twosided), else None."""
    if bsdf.get("type") == "diffuse":
        return bsdf
    for child in bsdf.findall("bsdf"):
        found = diffuse_of(child)
        if found is not None:
            return found
    return None


def main():
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    src, out = sys.argv[1], sys.argv[2]
    base = os.path.dirname(os.path.abspath(src))
    tree = ET.parse(src)
    root = tree.getroot()
    for el in root.iter("string"):
        if el.get("name") == "filename" and not os.path.isabs(el.get("value", "")):
            el.set("value", os.path.join(base, el.get("value")))
    for i, bsdf in enumerate(list(root)):
        if bsdf.tag != "bsdf":
            continue
        inner = diffuse_of(bsdf)
        new = ET.Element("bsdf", {"type": "twosided", **({"id": bsdf.get("id")} if bsdf.get("id") else {})})
        d = ET.SubElement(new, "bsdf", {"type": "diffuse"})
        refl = inner.find("*[@name='reflectance']") if inner is not None else None
        if refl is not None:
            d.append(refl)
        else:
            ET.SubElement(d, "rgb", {"name": "reflectance", "value": "0.5, 0.5, 0.5"})
        root.remove(bsdf)
        root.insert(i, new)
    tree.write(out)


if __name__ == "__main__":
    main()
