#!/usr/bin/env python3
"""Writes assets/scenes/animated.gltf, the bundled animated scene: a turntable carrying a
column and a cube that bobs above it, a sphere that bounces beside it, a box whose scale
steps, and a spot light that circles the scene, so that `phong snapshot --time` and
`--sequence` have a scene of the repository's own to pose, with every interpolation
(LINEAR translations and rotations, CUBICSPLINE, STEP), a child animated under an
animated parent, and a moving light whose shadows move.

Animations: "show" (4 s, everything) and "bounce" (the sphere alone, 1 s).

Usage: python3 tools/make_animated_scene.py
"""
import base64
import math
import os
import struct

from make_default_scene import MATERIALS, box, cylinder, look_rotation, sphere, write

OUT = os.path.join(os.path.dirname(__file__), "..", "assets", "scenes", "animated.gltf")


def y_rotation(deg):
    """Quaternion (x, y, z, w) of `deg` degrees about +y."""
    half = math.radians(deg) / 2
    return (0.0, math.sin(half), 0.0, math.cos(half))


def main():
    data = bytearray()
    views, accessors, meshes = [], [], []

    def add(values, fmt, kind, count, target=None, minmax=None):
        while len(data) % 4:
            data.append(0)
        offset = len(data)
        for v in values:
            data.extend(struct.pack(fmt, *v) if isinstance(v, tuple) else struct.pack(fmt, v))
        view = {"buffer": 0, "byteOffset": offset, "byteLength": len(data) - offset}
        if target:
            view["target"] = target
        views.append(view)
        acc = {"bufferView": len(views) - 1, "componentType": 5125 if fmt == "<I" else 5126, "count": count, "type": kind}
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    def mesh(name, geometry, material):
        pos, nrm, idx = geometry
        mins = [min(p[i] for p in pos) for i in range(3)]
        maxs = [max(p[i] for p in pos) for i in range(3)]
        p = add(pos, "<3f", "VEC3", len(pos), 34962, (mins, maxs))
        n = add(nrm, "<3f", "VEC3", len(nrm), 34962)
        i = add(idx, "<I", "SCALAR", len(idx), 34963)
        meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": material}]})
        return len(meshes) - 1

    def times(values):
        return add(values, "<f", "SCALAR", len(values), minmax=([min(values)], [max(values)]))

    def outputs(values, kind):
        fmt = {"VEC3": "<3f", "VEC4": "<4f"}[kind]
        return add([tuple(v) for v in values], fmt, kind, len(values))

    materials = MATERIALS
    m_disc = mesh("turntable", cylinder(1.3, 0.1), 3)
    m_column = mesh("column", cylinder(0.18, 1.0), 2)
    m_cube = mesh("cube", box((0.2, 0.2, 0.2)), 1)
    m_sphere = mesh("sphere", sphere(0.3), 0)
    m_box = mesh("stepping box", box((0.25, 0.25, 0.25)), 1)

    spot_offset = (2.2, 2.4, 0.0)
    spot_dir = tuple(-c for c in spot_offset)
    lights = [
        {"name": "sun", "type": "directional", "color": [1.0, 0.97, 0.9], "intensity": 0.5},
        {"name": "circling spot", "type": "spot", "color": [1.0, 0.85, 0.6], "intensity": 6.0, "range": 12.0,
         "spot": {"innerConeAngle": math.radians(16), "outerConeAngle": math.radians(28)}},
    ]
    nodes = [
        {"name": "turntable", "mesh": m_disc, "translation": [0.0, 0.05, 0.0], "children": [1, 2]},
        {"name": "column", "mesh": m_column, "translation": [0.85, 0.55, 0.0]},
        {"name": "cube", "mesh": m_cube, "translation": [0.85, 1.35, 0.0]},
        {"name": "sphere", "mesh": m_sphere, "translation": [-1.9, 0.3, 0.6]},
        {"name": "stepping box", "mesh": m_box, "translation": [-1.6, 0.25, -1.4]},
        {"name": "sun", "rotation": look_rotation((-0.35, -1.0, -0.45)), "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "spot rig", "children": [7]},
        {"name": "circling spot", "translation": list(spot_offset), "rotation": look_rotation(spot_dir), "extensions": {"KHR_lights_punctual": {"light": 1}}},
    ]

    # "show", 4 s: a full turn of the turntable and of the spot rig (LINEAR rotations,
    # keys 120 degrees apart, so that the slerp goes the short way each time), the cube
    # bobbing on a CUBICSPLINE, the sphere bouncing (LINEAR) and the box's scale in STEPs.
    turn_t = times([0.0, 4 / 3, 8 / 3, 4.0])
    turn = outputs([y_rotation(a) for a in (0, 120, 240, 360)], "VEC4")
    spot_turn = outputs([y_rotation(-a) for a in (0, 120, 240, 360)], "VEC4")
    bob_t = times([0.0, 1.0, 2.0, 3.0, 4.0])
    # CUBICSPLINE: (in-tangent, value, out-tangent) per key; zero tangents at the ends
    # and the turning points, so the cube eases in and out.
    bob = []
    for y in (1.35, 1.75, 1.35, 1.75, 1.35):
        bob += [(0.0, 0.0, 0.0), (0.85, y, 0.0), (0.0, 0.0, 0.0)]
    bob = outputs(bob, "VEC3")
    bounce_t = times([0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 3.5, 4.0])
    bounce = outputs([(-1.9, y, 0.6) for y in (0.3, 1.1) * 4 + (0.3,)], "VEC3")
    step_t = times([0.0, 1.0, 2.0, 3.0])
    steps = outputs([(s, s, s) for s in (1.0, 1.6, 0.6, 1.0)], "VEC3")
    # KHR_animation_pointer: the spot's colour (warm, cool, rose, warm) and its outer
    # cone (28, 20, 36, 28 degrees) over the turn, and the sphere's glow at each bounce.
    spot_color = outputs([(1.0, 0.85, 0.6), (0.6, 0.8, 1.0), (1.0, 0.6, 0.7), (1.0, 0.85, 0.6)], "VEC3")
    spot_cone = add([math.radians(a) for a in (28, 20, 36, 28)], "<f", "SCALAR", 4)
    glow = outputs([(0.0, 0.0, 0.0) if k % 2 == 0 else (0.35, 0.12, 0.0) for k in range(9)], "VEC3")
    one_bounce_t = times([0.0, 0.5, 1.0])
    one_bounce = outputs([(-1.9, y, 0.6) for y in (0.3, 1.1, 0.3)], "VEC3")

    def sampler(inp, out, interpolation="LINEAR"):
        return {"input": inp, "output": out, "interpolation": interpolation}

    def pointer(sampler_index, json_pointer):
        return {"sampler": sampler_index, "target": {"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": json_pointer}}}}

    animations = [
        {
            "name": "show",
            "samplers": [sampler(turn_t, turn), sampler(bob_t, bob, "CUBICSPLINE"), sampler(bounce_t, bounce), sampler(step_t, steps, "STEP"), sampler(turn_t, spot_turn),
                         sampler(turn_t, spot_color), sampler(turn_t, spot_cone), sampler(bounce_t, glow)],
            "channels": [
                {"sampler": 0, "target": {"node": 0, "path": "rotation"}},
                {"sampler": 1, "target": {"node": 2, "path": "translation"}},
                {"sampler": 2, "target": {"node": 3, "path": "translation"}},
                {"sampler": 3, "target": {"node": 4, "path": "scale"}},
                {"sampler": 4, "target": {"node": 6, "path": "rotation"}},
                pointer(5, "/extensions/KHR_lights_punctual/lights/1/color"),
                pointer(6, "/extensions/KHR_lights_punctual/lights/1/spot/outerConeAngle"),
                pointer(7, "/materials/0/emissiveFactor"),
            ],
        },
        {
            "name": "bounce",
            "samplers": [sampler(one_bounce_t, one_bounce)],
            "channels": [{"sampler": 0, "target": {"node": 3, "path": "translation"}}],
        },
    ]
    doc = {
        "asset": {"version": "2.0", "generator": "phong tools/make_animated_scene.py"},
        "extensionsUsed": ["KHR_lights_punctual", "KHR_animation_pointer"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scene": 0,
        "scenes": [{"name": "phong animated scene", "nodes": [0, 3, 4, 5, 6]}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "animations": animations,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode()}],
        "extras": {"phong": {"exposure": 1.0}},
    }
    write(OUT, doc)


if __name__ == "__main__":
    main()
