#!/usr/bin/env python3
"""Prints the saturation table of docs/MAPPING.md: the default `phong snapshot` of every
glTF file of ../shared/gltf/real (the first .gltf or .glb of each folder), and the share
of its pixels that are saturated white (every channel >= 250) or black (every channel
<= 5), with the exposure phong chose.

Usage: python3 tools/saturation.py target/release/phong [OUT_DIR]
Reads the PNGs with Pillow (pip install pillow); OUT_DIR (default: a temporary folder)
keeps the snapshots to look at.
"""
import glob
import os
import subprocess
import sys
import tempfile

from PIL import Image

phong = sys.argv[1]
out_dir = sys.argv[2] if len(sys.argv) > 2 else tempfile.mkdtemp(prefix="phong-saturation-")
os.makedirs(out_dir, exist_ok=True)
root = os.path.join(os.path.dirname(__file__), "..", "..", "shared", "gltf", "real")

print("| file | white | black | exposure (GL units per cd or lux) | EV | chosen by |")
print("|---|---:|---:|---:|---:|---|")
for folder in sorted(glob.glob(os.path.join(root, "*", ""))):
    files = sorted(glob.glob(os.path.join(folder, "**", "*.gltf"), recursive=True)
                   + glob.glob(os.path.join(folder, "**", "*.glb"), recursive=True))
    if not files:
        continue
    name = os.path.basename(os.path.dirname(folder))
    png = os.path.join(out_dir, name + ".png")
    run = subprocess.run([phong, "snapshot", files[0], "-o", png, "--force"],
                         capture_output=True, text=True)
    if run.returncode != 0:
        print("| %s | failed | | | | %s |" % (name, run.stderr.strip().splitlines()[-1:]))
        continue
    exposure = next((l[len("exposure "):] for l in run.stdout.splitlines() if l.startswith("exposure ")), "")
    pixels = Image.open(png).convert("RGB").getdata()
    white = sum(1 for p in pixels if min(p) >= 250) / len(pixels)
    black = sum(1 for p in pixels if max(p) <= 5) / len(pixels)
    # "VALUE GL units per cd or lux (EV EV; WHY)"
    value, _, rest = exposure.partition(" GL units per cd or lux (")
    ev, _, why = rest.rstrip(")").partition(" EV; ")
    print("| %s | %.1f %% | %.1f %% | %s | %s | %s |" % (name, 100 * white, 100 * black, value, ev, why))
print("\nsnapshots in", out_dir, file=sys.stderr)
