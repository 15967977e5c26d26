#!/usr/bin/env python3
"""Writes assets/scenes/default.gltf, the bundled scene that `phong snapshot` and
`phong view` open by default: a sphere, a box, a column and a floating cube on the ground,
lit by a directional sun, a point lamp and a spot light (KHR_lights_punctual), so that
every light kind, a spot cone and shadows on the ground are visible.

Usage: python3 tools/make_default_scene.py
"""
import base64
import json
import math
import os
import struct

OUT = os.path.join(os.path.dirname(__file__), "..", "assets", "scenes", "default.gltf")


# The bundled scenes' materials (metallic-roughness), shared with make_animated_scene.py.
MATERIALS = [
    {"name": "red plastic", "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.12, 0.1, 1], "metallicFactor": 0.0, "roughnessFactor": 0.35}},
    {"name": "blue matte", "pbrMetallicRoughness": {"baseColorFactor": [0.15, 0.3, 0.8, 1], "metallicFactor": 0.0, "roughnessFactor": 0.8}},
    {"name": "gold", "pbrMetallicRoughness": {"baseColorFactor": [1.0, 0.78, 0.34, 1], "metallicFactor": 1.0, "roughnessFactor": 0.45}},
    {"name": "white", "pbrMetallicRoughness": {"baseColorFactor": [0.85, 0.85, 0.82, 1], "metallicFactor": 0.0, "roughnessFactor": 0.5}},
]


def write(path, doc):
    """Writes the glTF document `doc` to `path`, one space a level, with a final newline."""
    os.makedirs(os.path.dirname(path), exist_ok=True)
    with open(path, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")


def sphere(radius, rings=24, segments=48):
    pos, nrm, idx = [], [], []
    for r in range(rings + 1):
        theta = math.pi * r / rings
        for s in range(segments + 1):
            phi = 2 * math.pi * s / segments
            n = (math.sin(theta) * math.cos(phi), math.cos(theta), math.sin(theta) * math.sin(phi))
            nrm.append(n)
            pos.append(tuple(radius * c for c in n))
    for r in range(rings):
        for s in range(segments):
            a = r * (segments + 1) + s
            b = a + segments + 1
            idx += [a, a + 1, b, a + 1, b + 1, b]
    return pos, nrm, idx


def box(half):
    pos, nrm, idx = [], [], []
    for axis in range(3):
        for sign in (1, -1):
            n = [0, 0, 0]
            n[axis] = sign
            u = [0, 0, 0]
            u[(axis + 1) % 3] = 1
            v = [0, 0, 0]
            v[(axis + 2) % 3] = 1
            base = len(pos)
            for a, b in ((-1, -1), (1, -1), (1, 1), (-1, 1)):
                pos.append(tuple(half[i] * (n[i] + a * u[i] + b * v[i]) for i in range(3)))
                nrm.append(tuple(n))
            quad = [base, base + 1, base + 2, base, base + 2, base + 3]
            if sign < 0:
                quad = [base, base + 2, base + 1, base, base + 3, base + 2]
            idx += quad
    return pos, nrm, idx


def cylinder(radius, height, segments=48):
    pos, nrm, idx = [], [], []
    for s in range(segments + 1):
        phi = 2 * math.pi * s / segments
        c, d = math.cos(phi), math.sin(phi)
        for y in (-height / 2, height / 2):
            pos.append((radius * c, y, radius * d))
            nrm.append((c, 0, d))
    for s in range(segments):
        a = 2 * s
        idx += [a, a + 1, a + 2, a + 1, a + 3, a + 2]
    for y, ny in ((height / 2, 1), (-height / 2, -1)):
        center = len(pos)
        pos.append((0, y, 0))
        nrm.append((0, ny, 0))
        for s in range(segments + 1):
            phi = 2 * math.pi * s / segments
            pos.append((radius * math.cos(phi), y, radius * math.sin(phi)))
            nrm.append((0, ny, 0))
        for s in range(segments):
            a, b = center + 1 + s, center + 2 + s
            idx += [center, b, a] if ny > 0 else [center, a, b]
    return pos, nrm, idx


def look_rotation(direction):
    """Quaternion (x, y, z, w) turning -Z onto the unit vector `direction`."""
    d = [c / math.sqrt(sum(x * x for x in direction)) for c in direction]
    f = (0.0, 0.0, -1.0)
    dot = sum(a * b for a, b in zip(f, d))
    axis = (f[1] * d[2] - f[2] * d[1], f[2] * d[0] - f[0] * d[2], f[0] * d[1] - f[1] * d[0])
    s = math.sqrt((1 + dot) * 2)
    return [axis[0] / s, axis[1] / s, axis[2] / s, s / 2]


def main():
    data = bytearray()
    views, accessors, meshes = [], [], []

    def add(values, fmt, target, kind, count, minmax=None):
        while len(data) % 4:
            data.append(0)
        offset = len(data)
        for v in values:
            data.extend(struct.pack(fmt, *v) if isinstance(v, tuple) else struct.pack(fmt, v))
        views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data) - offset, "target": target})
        acc = {"bufferView": len(views) - 1, "componentType": 5125 if fmt == "<I" else 5126, "count": count, "type": kind}
        if minmax:
            acc["min"], acc["max"] = minmax
        accessors.append(acc)
        return len(accessors) - 1

    def mesh(name, geometry, material):
        pos, nrm, idx = geometry
        mins = [min(p[i] for p in pos) for i in range(3)]
        maxs = [max(p[i] for p in pos) for i in range(3)]
        p = add(pos, "<3f", 34962, "VEC3", len(pos), (mins, maxs))
        n = add(nrm, "<3f", 34962, "VEC3", len(nrm))
        i = add(idx, "<I", 34963, "SCALAR", len(idx))
        meshes.append({"name": name, "primitives": [{"attributes": {"POSITION": p, "NORMAL": n}, "indices": i, "material": material}]})
        return len(meshes) - 1

    materials = MATERIALS
    m_sphere = mesh("sphere", sphere(0.5), 0)
    m_box = mesh("box", box((0.3, 0.3, 0.3)), 1)
    m_column = mesh("column", cylinder(0.22, 1.2), 2)
    m_cube = mesh("floating cube", box((0.15, 0.15, 0.15)), 3)

    sun_dir = (-0.35, -1.0, -0.45)
    spot_pos = (-1.6, 2.6, 1.3)
    spot_target = (-0.7, 0.0, 0.2)
    spot_dir = tuple(t - p for t, p in zip(spot_target, spot_pos))
    lights = [
        {"name": "sun", "type": "directional", "color": [1.0, 0.97, 0.9], "intensity": 0.55},
        {"name": "lamp", "type": "point", "color": [1.0, 0.75, 0.45], "intensity": 5.0, "range": 9.0},
        {"name": "spot", "type": "spot", "color": [0.55, 0.75, 1.0], "intensity": 14.0, "range": 12.0,
         "spot": {"innerConeAngle": math.radians(14), "outerConeAngle": math.radians(24)}},
    ]
    nodes = [
        {"name": "sphere", "mesh": m_sphere, "translation": [0.0, 0.5, 0.0]},
        {"name": "box", "mesh": m_box, "translation": [1.15, 0.3, -0.35], "rotation": [0, math.sin(0.3), 0, math.cos(0.3)]},
        {"name": "column", "mesh": m_column, "translation": [-0.95, 0.6, -0.55]},
        {"name": "floating cube", "mesh": m_cube, "translation": [0.55, 1.45, 0.75], "rotation": [math.sin(0.2), math.sin(0.35), 0, math.cos(0.4)]},
        {"name": "sun", "rotation": look_rotation(sun_dir), "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"name": "lamp", "translation": [1.7, 1.7, 1.3], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"name": "spot", "translation": list(spot_pos), "rotation": look_rotation(spot_dir), "extensions": {"KHR_lights_punctual": {"light": 2}}},
    ]
    # Normalise the floating cube's quaternion.
    q = nodes[3]["rotation"]
    norm = math.sqrt(sum(c * c for c in q))
    nodes[3]["rotation"] = [c / norm for c in q]
    doc = {
        "asset": {"version": "2.0", "generator": "phong tools/make_default_scene.py"},
        "extensionsUsed": ["KHR_lights_punctual"],
        "extensions": {"KHR_lights_punctual": {"lights": lights}},
        "scene": 0,
        "scenes": [{"name": "phong default scene", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
        "meshes": meshes,
        "materials": materials,
        "accessors": accessors,
        "bufferViews": views,
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(bytes(data)).decode()}],
        # Its light intensities are chosen for 1 GL unit per cd or lux: the exposure is
        # recorded as phong records it, so that --exposure auto keeps it.
        "extras": {"phong": {"exposure": 1.0}},
    }
    write(OUT, doc)


if __name__ == "__main__":
    main()
