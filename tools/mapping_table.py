#!/usr/bin/env python3
"""Prints the material-mapping figures of docs/MAPPING.md from `phong inspect --json` on
every glTF file of ../shared/gltf/real: a summary over all lit materials (how many get a
GL colour above 1 under each fit, and each mapping's error on both measures), then a
table of the distinct metallic-roughness and specular-glossiness materials (metallic
shown as nan for specular-glossiness).

Usage: python3 tools/mapping_table.py target/release/phong
"""
import glob
import json
import math
import os
import subprocess
import sys

phong = sys.argv[1]
root = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "gltf", "real")


def inspect(path, *options):
    out = subprocess.run([phong, "inspect", "--json", path, *options], capture_output=True, text=True)
    return json.loads(out.stdout) if out.returncode == 0 else None


def above_one(gl):
    return any(c > 1.0 for key in ("ambient", "diffuse", "specular") for c in gl[key][:3])


rows = []
for path in sorted(glob.glob(os.path.join(root, "**", "*.gl*"), recursive=True)):
    if not path.endswith((".gltf", ".glb")):
        continue
    displayed, radiance = inspect(path), inspect(path, "--material-fit", "radiance")
    if not displayed or not radiance:
        continue
    for m, old in zip(displayed["materials"], radiance["materials"]):
        e = m.get("mapping_error")
        if not e:
            continue
        s = m["source"]
        if s["model"] == "metallic_roughness":
            colour, metallic, roughness = s["base_color"], s["metallic"], s["roughness"]
        else:  # specular_glossiness: diffuse colour, no metallic, roughness 1 - glossiness
            colour, metallic, roughness = s["diffuse"], float("nan"), 1.0 - s["glossiness"]
        key = (round(colour[0], 3), round(colour[1], 3), round(colour[2], 3), metallic, roughness)
        rows.append((os.path.relpath(path, root), m["name"] or "(unnamed)", key, m["gl"], old["gl"], e, old["mapping_error"]))

mappings = [("displayed fit (default)", lambda e, o: e["displayed"]),
            ("radiance mapping (before; --material-fit radiance)", lambda e, o: o[o["used"]]),
            ("assimp", lambda e, o: e["assimp"])]
n = len(rows)
print("%d lit materials in %d files; with a GL colour (Ka, Kd or Ks) above 1: %d under the displayed fit, %d under the radiance mapping.\n" % (
    n, len({r[0] for r in rows}), sum(above_one(r[3]) for r in rows), sum(above_one(r[4]) for r in rows)))
print("| mapping | displayed RMS (RMS over materials) | displayed max | radiance RMS | radiance max |")
print("|---|---:|---:|---:|---:|")
for name, pick in mappings:
    errors = [pick(r[5], r[6]) for r in rows]
    rms = lambda k: math.sqrt(sum(x[k] ** 2 for x in errors) / max(len(errors), 1))
    print("| %s | %.4f | %.3f | %.4f | %.3g |" % (name, rms("displayed_rms"), max(x["displayed_max"] for x in errors),
                                                rms("rms"), max(x["max"] for x in errors)))
print()
seen = set()
print("| file | material | base colour | metallic | roughness | shininess / Ks, displayed fit | shininess / Ks, radiance | displayed RMS: displayed fit / radiance / assimp |")
print("|---|---|---|---:|---:|---|---|---|")
for file, name, key, gl, old_gl, e, old in rows:
    if key in seen:
        continue
    seen.add(key)
    old_used = old[old["used"]]
    print("| %s | %s | (%.3f, %.3f, %.3f) | %.3f | %.3f | %.1f / %.3f | %.1f / %.4g | %.3f / %.3f / %.3f |" % (
        file, name, key[0], key[1], key[2], key[3], key[4], gl["shininess"], max(gl["specular"][:3]),
        old_gl["shininess"], max(old_gl["specular"][:3]),
        e["displayed"]["displayed_rms"], old_used["displayed_rms"], e["assimp"]["displayed_rms"]))
