#!/usr/bin/env python3
"""Writes the tiny glTF fixtures of assets/fixtures/ (one per mapping branch), each a
single self-contained .gltf with its buffer (and image) as data URIs.

Usage: python3 tools/make_fixtures.py   (rewrites assets/fixtures/*.gltf)
"""
import base64
import json
import math
import os
import struct
import zlib

OUT = os.path.join(os.path.dirname(__file__), "..", "assets", "fixtures")


def triangle_buffer(with_uv1=False):
    pos = [0, 0, 0, 1, 0, 0, 0, 1, 0]
    nrm = [0, 0, 1] * 3
    uv0 = [0, 0, 1, 0, 0, 1]
    data = struct.pack("<9f", *pos) + struct.pack("<9f", *nrm) + struct.pack("<6f", *uv0)
    views = [
        {"buffer": 0, "byteOffset": 0, "byteLength": 36},
        {"buffer": 0, "byteOffset": 36, "byteLength": 36},
        {"buffer": 0, "byteOffset": 72, "byteLength": 24},
    ]
    accessors = [
        {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0]},
        {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
        {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
    ]
    attributes = {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}
    if with_uv1:
        data += struct.pack("<6f", 0.5, 0.5, 1, 0.5, 0.5, 1)
        views.append({"buffer": 0, "byteOffset": 96, "byteLength": 24})
        accessors.append({"bufferView": 3, "componentType": 5126, "count": 3, "type": "VEC2"})
        attributes["TEXCOORD_1"] = 3
    uri = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
    return [{"uri": uri, "byteLength": len(data)}], views, accessors, attributes


def png_2x2():
    rows = b"".join(b"\x00" + bytes(px) for px in ([255, 0, 0, 255, 0, 255, 0, 255], [0, 0, 255, 255, 255, 255, 255, 255]))
    def chunk(kind, body):
        return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body) & 0xFFFFFFFF)
    ihdr = struct.pack(">IIBBBBB", 2, 2, 8, 6, 0, 0, 0)
    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(rows)) + chunk(b"IEND", b"")
    return "data:image/png;base64," + base64.b64encode(png).decode()


def scene_with(material=None, extensions_used=(), extensions_required=(), with_uv1=False, images=None, textures=None):
    buffers, views, accessors, attributes = triangle_buffer(with_uv1)
    primitive = {"attributes": attributes}
    doc = {"asset": {"version": "2.0", "generator": "phong tools/make_fixtures.py"},
           "buffers": buffers, "bufferViews": views, "accessors": accessors,
           "meshes": [{"primitives": [primitive]}], "nodes": [{"mesh": 0}], "scenes": [{"nodes": [0]}], "scene": 0}
    if material is not None:
        doc["materials"] = [material]
        primitive["material"] = 0
    if images:
        doc["images"] = images
        doc["textures"] = textures
    if extensions_used:
        doc["extensionsUsed"] = list(extensions_used)
    if extensions_required:
        doc["extensionsRequired"] = list(extensions_required)
    return doc


def lights_scene():
    doc = scene_with({"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 1}}, ["KHR_lights_punctual"])
    s = math.sqrt(0.5)
    doc["extensions"] = {"KHR_lights_punctual": {"lights": [
        {"name": "sun", "type": "directional", "color": [1, 0.5, 0.25], "intensity": 2},
        {"name": "bulb", "type": "point", "color": [1, 1, 1], "intensity": 10, "range": 5},
        {"name": "hard spot", "type": "spot", "intensity": 4, "spot": {"innerConeAngle": 0.5, "outerConeAngle": 0.5}},
        {"name": "soft spot", "type": "spot", "intensity": 4, "spot": {"innerConeAngle": 0.0, "outerConeAngle": 0.8}},
    ]}}
    # The sun points down: rotated -90 degrees about x (local -z -> world -y), scaled by 5.
    doc["nodes"] += [
        {"rotation": [-s, 0, 0, s], "scale": [5, 5, 5], "extensions": {"KHR_lights_punctual": {"light": 0}}},
        {"translation": [1, 2, 3], "extensions": {"KHR_lights_punctual": {"light": 1}}},
        {"translation": [0, 4, 0], "rotation": [-s, 0, 0, s], "extensions": {"KHR_lights_punctual": {"light": 2}}},
        {"translation": [0, 0, 6], "scale": [0.1, 0.1, 0.1], "extensions": {"KHR_lights_punctual": {"light": 3}}},
    ]
    doc["scenes"][0]["nodes"] = [0, 1, 2, 3, 4]
    return doc


FIXTURES = {
    "mr_dielectric": scene_with({"pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.4, 0.2, 1], "metallicFactor": 0, "roughnessFactor": 0.5}}),
    "mr_metal": scene_with({"pbrMetallicRoughness": {"baseColorFactor": [0.9, 0.7, 0.3, 1], "metallicFactor": 1, "roughnessFactor": 0.3}}),
    "mr_smooth": scene_with({"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1], "metallicFactor": 0, "roughnessFactor": 0.05}}),
    "spec_gloss": scene_with({"extensions": {"KHR_materials_pbrSpecularGlossiness": {"diffuseFactor": [0.5, 0.6, 0.7, 1], "specularFactor": [0.2, 0.2, 0.2], "glossinessFactor": 0.5}}}, ["KHR_materials_pbrSpecularGlossiness"]),
    "unlit": scene_with({"pbrMetallicRoughness": {"baseColorFactor": [0.1, 0.2, 0.3, 0.5]}, "extensions": {"KHR_materials_unlit": {}}}, ["KHR_materials_unlit"]),
    "emissive_strength": scene_with({"emissiveFactor": [1, 0.5, 0], "extensions": {"KHR_materials_emissive_strength": {"emissiveStrength": 4}}}, ["KHR_materials_emissive_strength"]),
    "alpha_mask": scene_with({"alphaMode": "MASK", "alphaCutoff": 0.3, "doubleSided": True, "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.25]}}),
    "alpha_blend": scene_with({"alphaMode": "BLEND", "pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 0.5]}}),
    "texture_transform": scene_with(
        {"pbrMetallicRoughness": {"baseColorTexture": {"index": 0, "texCoord": 0, "extensions": {"KHR_texture_transform": {"offset": [0.5, 0], "rotation": 0.25, "scale": [2, 2], "texCoord": 1}}}}},
        ["KHR_texture_transform"], with_uv1=True, images=[{"uri": png_2x2()}], textures=[{"source": 0}]),
    "ignored_extension": scene_with({"extensions": {"KHR_materials_clearcoat": {"clearcoatFactor": 1}}}, ["KHR_materials_clearcoat"]),
    "required_unknown": scene_with(None, ["KHR_draco_mesh_compression"], ["KHR_draco_mesh_compression"]),
    "lights": lights_scene(),
}

os.makedirs(OUT, exist_ok=True)
for name, doc in FIXTURES.items():
    with open(os.path.join(OUT, name + ".gltf"), "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
print("wrote %d fixtures to %s" % (len(FIXTURES), os.path.normpath(OUT)))
