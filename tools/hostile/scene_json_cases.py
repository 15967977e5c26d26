"""Hostile phong scene JSON cases: edits of the bundled animated scene's JSON (made by
`phong convert assets/scenes/animated.gltf anim.json`), one file per case.

usage: python3 tools/hostile/scene_json_cases.py ANIM.json OUT_FOLDER
"""
import copy
import json
import os
import sys

base = json.load(open(sys.argv[1]))
out = sys.argv[2]
os.makedirs(out, exist_ok=True)


def channel(g, k):
    return g["animations"][0]["channels"][k]["sampler"]


def light(g):
    return g["lights"][0]["gl"]


def empty_primitive(g):
    p = g["meshes"][0]["primitives"][0]
    p.update({"positions": [], "normals": [], "indices": [], "tex_coords": [], "colors": None, "tangents": None})


def zero_attenuation(g):
    light(g)["constant_attenuation"] = 0.0
    light(g)["position"] = [0, 1, 0, 1]


def cycle(g):
    for p in g["hierarchy"]["placements"]:
        p["parent"] = 0


def no_keys(g):
    channel(g, 0)["times_s"] = []
    channel(g, 0)["values"] = []


edits = {
    "anim-node-out-of-range": lambda g: g["animations"][0]["channels"][0]["target"].__setitem__("node", 10**9),
    "anim-times-decreasing": lambda g: channel(g, 0).__setitem__("times_s", [4, 3, 2, 1]),
    "anim-values-short": lambda g: channel(g, 0).__setitem__("values", [0, 0, 0, 1]),
    "anim-components-9": lambda g: channel(g, 0).__setitem__("components", 9),
    "anim-no-keys": no_keys,
    "anim-huge-values": lambda g: channel(g, 1).__setitem__("values", [3e38] * len(channel(g, 1)["values"])),
    "light-cutoff-200": lambda g: light(g).__setitem__("spot_cutoff", 200.0),
    "light-attenuation-negative": lambda g: light(g).__setitem__("quadratic_attenuation", -1.0),
    "light-attenuation-all-zero": zero_attenuation,
    "light-exponent-1000": lambda g: light(g).__setitem__("spot_exponent", 1000.0),
    "light-diffuse-huge": lambda g: light(g).__setitem__("diffuse", [3e38, 3e38, 3e38, 1]),
    "exposure-zero": lambda g: g.__setitem__("exposure", 0.0),
    "exposure-negative": lambda g: g.__setitem__("exposure", -5.0),
    "plane-zero": lambda g: g.__setitem__("shadow_plane", [0, 0, 0, 1]),
    "plane-huge": lambda g: g.__setitem__("shadow_plane", [3e38, 3e38, 3e38, 3e38]),
    "bounds-inverted": lambda g: g.__setitem__("bounds", {"min": [1, 1, 1], "max": [-1, -1, -1]}),
    "instance-mesh-out-of-range": lambda g: g["instances"][0].__setitem__("mesh", 99),
    "instance-matrix-huge": lambda g: g["instances"][0].__setitem__(
        "world_from_local", [[3e38, 0, 0, 0], [0, 3e38, 0, 0], [0, 0, 3e38, 0], [3e38, 3e38, 3e38, 1]]),
    "instances-200k": lambda g: g.__setitem__("instances", g["instances"] * 40000),
    "material-shininess-200": lambda g: g["materials"][0]["phong"]["front"].__setitem__("shininess", 200.0),
    "mesh-indices-out-of-range": lambda g: g["meshes"][0]["primitives"][0].__setitem__("indices", [0, 1, 10**8]),
    "mesh-indices-not-triples": lambda g: g["meshes"][0]["primitives"][0].__setitem__("indices", [0, 1]),
    "mesh-empty-positions": empty_primitive,
    "hierarchy-parent-cycle": cycle,
    "hierarchy-parent-out-of-range": lambda g: g["hierarchy"]["placements"][0].__setitem__("parent", 10**6),
    "hierarchy-removed": lambda g: g.__delitem__("hierarchy"),
    "lights-5000": lambda g: g.__setitem__("lights", g["lights"] * 2500),
    "unknown-field": lambda g: g.__setitem__("surprise", 1),
}
for name, edit in edits.items():
    g = copy.deepcopy(base)
    edit(g)
    json.dump(g, open(os.path.join(out, name + ".json"), "w"))
json.dump([1, 2, 3], open(os.path.join(out, "not-an-object.json"), "w"))
print(len(edits) + 1)
