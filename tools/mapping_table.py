#!/usr/bin/env python3
"""Prints the material-mapping table of docs/MAPPING.md: for every metallic-roughness and
specular-glossiness (metallic shown as nan) material of ../shared/gltf/real, the closed form, the fit and assimp's mapping, with
their RMS and max error against the glTF reference BRDF, from `phong inspect --json`.

Usage: python3 tools/mapping_table.py target/release/phong
"""
import glob
import json
import os
import subprocess
import sys

phong = sys.argv[1]
root = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "gltf", "real")
rows = []
for path in sorted(glob.glob(os.path.join(root, "**", "*.gl*"), recursive=True)):
    if not path.endswith((".gltf", ".glb")):
        continue
    out = subprocess.run([phong, "inspect", "--json", path], capture_output=True, text=True)
    if out.returncode != 0:
        continue
    report = json.loads(out.stdout)
    for m in report["materials"]:
        e = m.get("mapping_error")
        if not e:
            continue
        s = m["source"]
        if s["model"] == "metallic_roughness":
            colour, metallic, roughness = s["base_color"], s["metallic"], s["roughness"]
        else:  # specular_glossiness: diffuse colour, no metallic, roughness 1 - glossiness
            colour, metallic, roughness = s["diffuse"], float("nan"), 1.0 - s["glossiness"]
        key = (round(colour[0], 3), round(colour[1], 3), round(colour[2], 3), metallic, roughness)
        rows.append((os.path.relpath(path, root), m["name"] or "(unnamed)", key, m["gl"], e))
seen = set()
print("| file | material | base colour | metallic | roughness | GL shininess / Ks (used) | closed form RMS / max | fitted RMS / max | assimp RMS / max | used |")
print("|---|---|---|---:|---:|---|---|---|---|---|")
for file, name, key, gl, e in rows:
    if key in seen:
        continue
    seen.add(key)
    f = lambda x: "%.3f / %.2f" % (x["rms"], x["max"])
    print("| %s | %s | (%.3f, %.3f, %.3f) | %.3f | %.3f | %.1f / %.3f | %s | %s | %s | %s |" % (
        file, name, key[0], key[1], key[2], key[3], key[4], gl["shininess"], gl["specular"][0],
        f(e["closed_form"]), f(e["fitted"]), f(e["assimp"]), e["used"]))
