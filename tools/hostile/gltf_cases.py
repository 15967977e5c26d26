"""Hostile glTF cases of robustness issue II's classes, made to be unseen by the tests:
usage: python3 tools/hostile/gltf_cases.py OUT_FOLDER (one .gltf per case)."""
import base64, json, struct, os, copy, sys
out = sys.argv[1]
os.makedirs(out, exist_ok=True)

def tri_bin():
    pos = struct.pack('<9f', 0,0,0, 1,0,0, 0,1,0)
    nrm = struct.pack('<9f', 0,0,1, 0,0,1, 0,0,1)
    uv = struct.pack('<6f', 0,0, 1,0, 0,1)
    idx = struct.pack('<3H', 0,1,2) + b'\0\0'
    return pos + nrm + uv + idx

def base():
    data = tri_bin()
    return {
        "asset": {"version": "2.0"},
        "buffers": [{"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 36},
            {"buffer": 0, "byteOffset": 72, "byteLength": 24},
            {"buffer": 0, "byteOffset": 96, "byteLength": 6},
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0,0,0], "max": [1,1,0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
            {"bufferView": 2, "componentType": 5126, "count": 3, "type": "VEC2"},
            {"bufferView": 3, "componentType": 5123, "count": 3, "type": "SCALAR"},
        ],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1, "TEXCOORD_0": 2}, "indices": 3, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0.5, 0.2, 1]}}],
        "nodes": [{"mesh": 0}],
        "scenes": [{"nodes": [0]}],
        "scene": 0,
    }

cases = {}
def case(name):
    def wrap(f):
        g = base(); r = f(g); cases[name] = r if r is not None else g
        return f
    return wrap

@case("sparse-indices-out-of-range")
def _(g):
    g["accessors"][0]["sparse"] = {"count": 1, "indices": {"bufferView": 3, "componentType": 5123}, "values": {"bufferView": 0}}
    g["bufferViews"][3]["byteLength"] = 6
    # index values 0,1,2 fine; make count 3 but accessor count 3 -> edit the count larger
    g["accessors"][0]["sparse"]["count"] = 3000000
@case("sparse-count-over-accessor")
def _(g):
    g["accessors"][0]["sparse"] = {"count": 4, "indices": {"bufferView": 3, "componentType": 5123}, "values": {"bufferView": 0}}
@case("stride-255")
def _(g): g["bufferViews"][0]["byteStride"] = 252
@case("stride-4-too-small")
def _(g): g["bufferViews"][0]["byteStride"] = 4
@case("index-accessor-float")
def _(g): g["accessors"][3]["componentType"] = 5126
@case("index-value-out-of-range")
def _(g):
    data = tri_bin()[:96] + struct.pack('<3H', 0, 1, 60000) + b'\0\0'
    g["buffers"][0]["uri"] = "data:application/octet-stream;base64," + base64.b64encode(data).decode()
@case("primitive-mode-9")
def _(g): g["meshes"][0]["primitives"][0]["mode"] = 9
@case("sampler-index-out-of-range")
def _(g):
    g["images"] = [{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC"}]
    g["textures"] = [{"source": 0, "sampler": 7}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
@case("texture-source-out-of-range")
def _(g):
    g["textures"] = [{"source": 5}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
@case("texcoord-set-99")
def _(g):
    g["images"] = [{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC"}]
    g["textures"] = [{"source": 0}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0, "texCoord": 99}
@case("texture-transform-huge")
def _(g):
    g["extensionsUsed"] = ["KHR_texture_transform"]
    g["images"] = [{"uri": "data:image/png;base64,iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAIAAACQd1PeAAAADElEQVR4nGP4z8AAAAMBAQDJ/pLvAAAAAElFTkSuQmCC"}]
    g["textures"] = [{"source": 0}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0, "extensions": {"KHR_texture_transform": {"scale": [1e38, -1e38], "offset": [3e38, 3e38], "rotation": 1e30}}}
@case("spot-outer-below-inner")
def _(g):
    g["extensionsUsed"] = ["KHR_lights_punctual"]
    g["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "spot", "intensity": 5, "spot": {"innerConeAngle": 1.2, "outerConeAngle": 0.1}}]}}
    g["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0, 2, 2]})
    g["scenes"][0]["nodes"].append(1)
@case("light-index-out-of-range")
def _(g):
    g["extensionsUsed"] = ["KHR_lights_punctual"]
    g["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point"}]}}
    g["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 40}}})
    g["scenes"][0]["nodes"].append(1)
@case("light-type-unknown")
def _(g):
    g["extensionsUsed"] = ["KHR_lights_punctual"]
    g["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "area", "intensity": -1}]}}
    g["nodes"].append({"extensions": {"KHR_lights_punctual": {"light": 0}}})
    g["scenes"][0]["nodes"].append(1)
def anim(g, times, values, path="translation", interp="LINEAR", vtype="VEC3"):
    blob = struct.pack('<%df' % len(times), *times) + struct.pack('<%df' % len(values), *values)
    data = tri_bin() + blob
    g["buffers"][0] = {"byteLength": len(data), "uri": "data:application/octet-stream;base64," + base64.b64encode(data).decode()}
    off = len(tri_bin())
    g["bufferViews"] += [{"buffer": 0, "byteOffset": off, "byteLength": 4 * len(times)}, {"buffer": 0, "byteOffset": off + 4 * len(times), "byteLength": 4 * len(values)}]
    n = len(g["bufferViews"])
    g["accessors"] += [{"bufferView": n - 2, "componentType": 5126, "count": len(times), "type": "SCALAR", "min": [min(times)], "max": [max(times)]},
                       {"bufferView": n - 1, "componentType": 5126, "count": len(values) // {"VEC3": 3, "VEC4": 4, "SCALAR": 1}[vtype], "type": vtype}]
    a = len(g["accessors"])
    g["animations"] = [{"samplers": [{"input": a - 2, "output": a - 1, "interpolation": interp}], "channels": [{"sampler": 0, "target": {"node": 0, "path": path}}]}]
@case("anim-times-decreasing")
def _(g): anim(g, [1, 0.5, 0], [0,0,0, 1,1,1, 2,2,2])
@case("anim-times-huge")
def _(g): anim(g, [0, 3e38], [0,0,0, 1,1,1])
@case("anim-output-short")
def _(g): anim(g, [0, 1, 2, 3], [0,0,0, 1,1,1])
@case("anim-cubic-short")
def _(g): anim(g, [0, 1], [0,0,0, 1,1,1, 2,2,2], interp="CUBICSPLINE")
@case("anim-rotation-zero-quat")
def _(g): anim(g, [0, 1], [0,0,0,0, 0,0,0,0], path="rotation", vtype="VEC4")
@case("anim-scale-huge")
def _(g): anim(g, [0, 1], [3e38,3e38,3e38, -3e38,0,3e38], path="scale")
@case("anim-channel-node-missing")
def _(g):
    anim(g, [0, 1], [0,0,0, 1,1,1]); g["animations"][0]["channels"][0]["target"]["node"] = 999
@case("anim-sampler-missing")
def _(g):
    anim(g, [0, 1], [0,0,0, 1,1,1]); g["animations"][0]["channels"][0]["sampler"] = 5
@case("anim-pointer-garbage")
def _(g):
    anim(g, [0, 1], [0,0,0, 1,1,1])
    g["extensionsUsed"] = ["KHR_animation_pointer"]
    g["animations"][0]["channels"][0]["target"] = {"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": "/materials/99999999999999999999/pbrMetallicRoughness/baseColorFactor"}}}
@case("anim-pointer-wrong-type")
def _(g):
    anim(g, [0, 1], [0,0,0, 1,1,1])
    g["extensionsUsed"] = ["KHR_animation_pointer"]
    g["animations"][0]["channels"][0]["target"] = {"path": "pointer", "extensions": {"KHR_animation_pointer": {"pointer": "/materials/0/pbrMetallicRoughness/baseColorFactor"}}}
@case("skin-ibm-short")
def _(g):
    g["nodes"].append({"translation": [0, 1, 0]})
    g["skins"] = [{"joints": [1, 1, 1, 1], "inverseBindMatrices": 0}]
    g["nodes"][0]["skin"] = 0
@case("skin-joint-missing")
def _(g):
    g["skins"] = [{"joints": [77]}]
    g["nodes"][0]["skin"] = 0
@case("skin-many-joints")
def _(g):
    g["nodes"].append({})
    g["skins"] = [{"joints": [1] * 2000000}]
    g["nodes"][0]["skin"] = 0
@case("morph-target-count-mismatch")
def _(g):
    g["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": 0}, {"POSITION": 1}]
    g["meshes"][0]["weights"] = [0.5]
    g["nodes"][0]["weights"] = [1e38, -1e38, 5]
@case("morph-target-short-accessor")
def _(g):
    g["meshes"][0]["primitives"][0]["targets"] = [{"POSITION": 2}]
@case("node-matrix-singular")
def _(g): g["nodes"][0]["matrix"] = [0]*16
@case("node-matrix-and-trs")
def _(g): g["nodes"][0]["matrix"] = [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]; g["nodes"][0]["scale"] = [0, 0, 0]
@case("node-scale-zero")
def _(g): g["nodes"][0]["scale"] = [0, 0, 0]
@case("node-scale-tiny")
def _(g): g["nodes"][0]["scale"] = [1e-30, 1e-30, 1e-30]
@case("node-rotation-unnormalised")
def _(g): g["nodes"][0]["rotation"] = [1e30, 1e30, 0, 0]
@case("camera-aspect-zero")
def _(g):
    g["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1, "aspectRatio": 0}}]
    g["nodes"].append({"camera": 0, "translation": [0, 0, 3]}); g["scenes"][0]["nodes"].append(1)
@case("camera-ortho-zero-mag")
def _(g):
    g["cameras"] = [{"type": "orthographic", "orthographic": {"xmag": 0, "ymag": 0, "znear": 0, "zfar": 0}}]
    g["nodes"].append({"camera": 0, "translation": [0, 0, 3]}); g["scenes"][0]["nodes"].append(1)
@case("camera-yfov-tiny")
def _(g):
    g["cameras"] = [{"type": "perspective", "perspective": {"yfov": 1e-38, "znear": 1e-38, "zfar": 3e38}}]
    g["nodes"].append({"camera": 0, "translation": [0, 0, 3]}); g["scenes"][0]["nodes"].append(1)
@case("camera-type-mismatch")
def _(g):
    g["cameras"] = [{"type": "perspective"}]
    g["nodes"].append({"camera": 0}); g["scenes"][0]["nodes"].append(1)
@case("scene-index-out-of-range")
def _(g): g["scene"] = 4
@case("no-scenes-at-all")
def _(g): del g["scenes"]; del g["scene"]
@case("empty-object")
def _(g): return {}
@case("asset-missing")
def _(g): del g["asset"]
@case("buffer-uri-directory")
def _(g): g["buffers"][0] = {"byteLength": 120, "uri": "."}
@case("image-uri-dev-zero")
def _(g):
    g["images"] = [{"uri": "/dev/zero"}]
    g["textures"] = [{"source": 0}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
@case("image-uri-self")
def _(g):
    g["images"] = [{"uri": "self.gltf"}]
    g["textures"] = [{"source": 0}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
@case("image-bufferview-garbage")
def _(g):
    g["images"] = [{"bufferView": 0, "mimeType": "image/png"}]
    g["textures"] = [{"source": 0}]
    g["materials"][0]["pbrMetallicRoughness"]["baseColorTexture"] = {"index": 0}
@case("data-uri-bad-base64")
def _(g): g["buffers"][0]["uri"] = "data:application/octet-stream;base64,@@@@not base64@@@@"
@case("data-uri-huge-bytelength")
def _(g): g["buffers"][0]["byteLength"] = 2**62
@case("accessor-offset-misaligned")
def _(g): g["accessors"][0]["byteOffset"] = 1
@case("accessor-normalized-float")
def _(g): g["accessors"][0]["normalized"] = True
@case("accessor-count-zero")
def _(g):
    for a in g["accessors"]: a["count"] = 0
@case("accessor-type-mat4-positions")
def _(g): g["accessors"][0]["type"] = "MAT4"
@case("many-materials-1e5")
def _(g):
    g["materials"] = [{"pbrMetallicRoughness": {"baseColorFactor": [1, 1, 1, 1]}}] * 100000
@case("many-meshes-same-primitive")
def _(g):
    g["meshes"] = [g["meshes"][0]] * 50000
    g["nodes"] = [{"mesh": i} for i in range(50000)]
    g["scenes"][0]["nodes"] = list(range(50000))
@case("many-primitives-one-mesh")
def _(g):
    g["meshes"][0]["primitives"] = g["meshes"][0]["primitives"] * 200000
@case("many-lights-per-node")
def _(g):
    g["extensionsUsed"] = ["KHR_lights_punctual"]
    g["extensions"] = {"KHR_lights_punctual": {"lights": [{"type": "point", "intensity": 1e38}] * 5000}}
    g["nodes"] += [{"extensions": {"KHR_lights_punctual": {"light": i}}} for i in range(5000)]
    g["scenes"][0]["nodes"] += list(range(1, 5001))
@case("many-cameras")
def _(g):
    g["cameras"] = [{"type": "perspective", "perspective": {"yfov": 0.8, "znear": 0.1}}] * 100000
@case("many-animations-channels")
def _(g):
    anim(g, [0, 1], [0,0,0, 1,1,1])
    g["animations"] = g["animations"] * 20000
@case("emissive-strength-huge")
def _(g):
    g["extensionsUsed"] = ["KHR_materials_emissive_strength"]
    g["materials"][0]["emissiveFactor"] = [1, 1, 1]
    g["materials"][0]["extensions"] = {"KHR_materials_emissive_strength": {"emissiveStrength": 3.4e38}}
@case("metallic-nan-string")
def _(g): g["materials"][0]["pbrMetallicRoughness"]["metallicFactor"] = "NaN"
@case("number-1e400")
def _(g): g["nodes"][0]["translation"] = [1e400, 0, 0] if False else [0, 0, 0]; return json.loads(json.dumps(g).replace('"translation": [0, 0, 0]', '"translation": [1e400, 0, 0]'))

for name, g in cases.items():
    text = json.dumps(g) if name != "number-1e400" else json.dumps(g).replace('"translation": [0, 0, 0]', '"translation": [1e400, 0, 0]')
    open(os.path.join(out, name + ".gltf"), "w").write(text)
# scene JSON cases: from phong's own export of the triangle
open(os.path.join(out, "deep-json-nesting.gltf"), "w").write('{"asset": {"version": "2.0"}, "extras": ' + "[" * 100000 + "]" * 100000 + "}")
open(os.path.join(out, "self.gltf"), "w").write(json.dumps(base()))
print(len(cases))
