#!/usr/bin/env python3
"""Cross-check `phong eval` against Mesa's own fixed-function lighting.

Sets random legal lighting state in a real OpenGL compatibility context (OSMesa,
llvmpipe; Debian package libosmesa6), draws vertices as points in feedback mode
(GL_3D_COLOR: the lit colours as floats) and compares them with what `phong eval`
answers for the same state and vertices. The OpenGL entry points come from
`../shared/tools/mesa_bench.py` (its GL class and constants), imported, not copied.

Away from the corners where OpenGL implementations disagree (lighting-model.md,
section 5: shininess or spot exponent 0, vertices on the cone edge) the colours must
agree to 1e-5. Exit status 0 when every case agrees, 1 otherwise; 3 when OSMesa or
the shared tools are missing.

Usage: mesa_conformance.py --phong target/debug/phong [--cases 40] [--seed 1]
"""

import argparse
import array
import ctypes
import json
import math
import os
import random
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
# The shared folder as the Rust tests find it (phong_test_support::shared_dir).
SHARED = os.environ.get("PHONG_SHARED_DIR") or os.path.join(HERE, "..", "..", "shared")
TOOLS = os.path.join(SHARED, "tools")
sys.path.insert(0, TOOLS)
try:
    import mesa_bench as gl_api  # noqa: E402
except ImportError as e:
    print("missing %s/mesa_bench.py: %s" % (TOOLS, e), file=sys.stderr)
    sys.exit(3)

TOLERANCE = 1e-5


def rand_colour(rng, scale=1.0):
    return [rng.uniform(0.0, 1.0) * scale for _ in range(3)] + [rng.uniform(0.5, 1.0)]


def unit(v):
    n = math.sqrt(sum(x * x for x in v))
    return [x / n for x in v]


def f32(x):
    return array.array("f", [x])[0]


def random_state(rng):
    """A random legal lighting state in the eval JSON field names."""
    n_lights = rng.randint(1, 8)
    lights = []
    for i in range(n_lights):
        kind = rng.choice(["directional", "point", "spot"])
        if kind == "directional":
            pos = unit([rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(0.2, 1)]) + [0.0]
        else:
            pos = [rng.uniform(-3, 3), rng.uniform(-3, 3), rng.uniform(-2, 2), 1.0]
        light = {
            "position": pos,
            "ambient": rand_colour(rng, 0.2),
            "diffuse": rand_colour(rng),
            "specular": rand_colour(rng),
        }
        if kind != "directional" and rng.random() < 0.7:
            light["constant_attenuation"] = rng.uniform(0.2, 2.0)
            light["linear_attenuation"] = rng.uniform(0.0, 0.5)
            light["quadratic_attenuation"] = rng.uniform(0.0, 0.2)
        if kind == "directional" and rng.random() < 0.4:
            # OpenGL applies the cone to directional lights too (constant factor).
            light["spot_direction"] = unit([-pos[0] + rng.uniform(-0.5, 0.5), -pos[1], -pos[2]])
            light["spot_cutoff"] = rng.uniform(10.0, 90.0)
            light["spot_exponent"] = rng.uniform(0.5, 64.0)
        if kind == "spot":
            target = [rng.uniform(-1, 1), rng.uniform(-1, 1), -2.0]
            light["spot_direction"] = unit([target[k] - pos[k] for k in range(3)])
            light["spot_cutoff"] = rng.uniform(10.0, 90.0)
            light["spot_exponent"] = rng.uniform(0.5, 64.0)
        lights.append(light)
    material = {
        "emission": rand_colour(rng, 0.1),
        "ambient": rand_colour(rng),
        "diffuse": rand_colour(rng),
        "specular": rand_colour(rng),
        "shininess": rng.uniform(1.0, 128.0),
    }
    # Round every number to float32 so both sides see identical inputs.
    def round_all(x):
        if isinstance(x, list):
            return [round_all(v) for v in x]
        if isinstance(x, dict):
            return {k: round_all(v) for k, v in x.items()}
        return f32(x) if isinstance(x, float) else x
    return round_all({
        "light_model": {
            "ambient": rand_colour(rng, 0.3),
            "local_viewer": rng.random() < 0.5,
            "two_side": False,
            "separate_specular": False,
        },
        "material": {"front": material, "back": material},
        "lights": lights,
        "normalize": False,
    })


def near_cone_edge(state, p):
    for light in state["lights"]:
        if "spot_cutoff" not in light:
            continue
        lp = light["position"]
        if lp[3] == 0.0:
            d = unit([-x for x in lp[:3]])
        else:
            d = unit([p[k] - lp[k] for k in range(3)])
        c = sum(d[k] * light["spot_direction"][k] for k in range(3))
        if abs(c - math.cos(math.radians(light["spot_cutoff"]))) < 1e-3:
            return True
    return False


def random_vertices(rng, state, n):
    verts = []
    while len(verts) < n:
        p = [f32(rng.uniform(-1, 1)), f32(rng.uniform(-1, 1)), f32(rng.uniform(-3, -1))]
        if near_cone_edge(state, p):
            continue
        nrm = [f32(x) for x in unit([rng.gauss(0, 1), rng.gauss(0, 1), rng.gauss(0, 1)])]
        verts.append((p, nrm))
    return verts


def apply_state(gl, state):
    g = gl_api
    fv = g.fv
    gl.glMatrixMode(g.GL_MODELVIEW)
    gl.glLoadIdentity()
    m = state["material"]["front"]
    face = g.GL_FRONT_AND_BACK
    gl.glMaterialfv(face, g.GL_EMISSION, fv(*m["emission"]))
    gl.glMaterialfv(face, g.GL_AMBIENT, fv(*m["ambient"]))
    gl.glMaterialfv(face, g.GL_DIFFUSE, fv(*m["diffuse"]))
    gl.glMaterialfv(face, g.GL_SPECULAR, fv(*m["specular"]))
    gl.glMaterialf(face, g.GL_SHININESS, m["shininess"])
    lm = state["light_model"]
    gl.glLightModelfv(g.GL_LIGHT_MODEL_AMBIENT, fv(*lm["ambient"]))
    gl.glLightModeli(g.GL_LIGHT_MODEL_LOCAL_VIEWER, 1 if lm["local_viewer"] else 0)
    gl.glLightModeli(g.GL_LIGHT_MODEL_TWO_SIDE, 0)
    gl.glLightModeli(g.GL_LIGHT_MODEL_COLOR_CONTROL, g.GL_SINGLE_COLOR)
    gl.glDisable(g.GL_NORMALIZE)
    for i in range(8):
        gl.glDisable(g.GL_LIGHT0 + i)
    for i, light in enumerate(state["lights"]):
        e = g.GL_LIGHT0 + i
        gl.glLightfv(e, g.GL_AMBIENT, fv(*light["ambient"]))
        gl.glLightfv(e, g.GL_DIFFUSE, fv(*light["diffuse"]))
        gl.glLightfv(e, g.GL_SPECULAR, fv(*light["specular"]))
        gl.glLightfv(e, g.GL_POSITION, fv(*light["position"]))
        gl.glLightfv(e, g.GL_SPOT_DIRECTION, fv(*light.get("spot_direction", [0.0, 0.0, -1.0])))
        gl.glLightf(e, g.GL_SPOT_CUTOFF, light.get("spot_cutoff", 180.0))
        gl.glLightf(e, g.GL_SPOT_EXPONENT, light.get("spot_exponent", 0.0))
        gl.glLightf(e, g.GL_CONSTANT_ATTENUATION, light.get("constant_attenuation", 1.0))
        gl.glLightf(e, g.GL_LINEAR_ATTENUATION, light.get("linear_attenuation", 0.0))
        gl.glLightf(e, g.GL_QUADRATIC_ATTENUATION, light.get("quadratic_attenuation", 0.0))
        gl.glEnable(e)
    gl.glEnable(g.GL_LIGHTING)
    gl.check("apply_state")


def mesa_colours(gl, state, verts):
    g = gl_api
    data = array.array("f")
    for p, nrm in verts:
        data.extend(p + nrm)
    vbo = ctypes.c_uint(0)
    gl.glGenBuffers(1, ctypes.byref(vbo))
    gl.glBindBuffer(g.GL_ARRAY_BUFFER, vbo.value)
    addr, count = data.buffer_info()
    gl.glBufferData(g.GL_ARRAY_BUFFER, count * data.itemsize, ctypes.c_void_p(addr), g.GL_STATIC_DRAW)
    gl.glEnableClientState(g.GL_VERTEX_ARRAY)
    gl.glEnableClientState(g.GL_NORMAL_ARRAY)
    gl.glVertexPointer(3, g.GL_FLOAT, 24, ctypes.c_void_p(0))
    gl.glNormalPointer(g.GL_FLOAT, 24, ctypes.c_void_p(12))
    gl_api.set_projection(gl, "visible")
    apply_state(gl, state)
    n = len(verts)
    fb_len = 8 * n + 16
    fb = (ctypes.c_float * fb_len)()
    gl.glFeedbackBuffer(fb_len, g.GL_3D_COLOR, fb)
    gl.glRenderMode(g.GL_FEEDBACK)
    gl.glDrawArrays(g.GL_POINTS, 0, n)
    got = gl.glRenderMode(g.GL_RENDER)
    gl.check("feedback")
    if got != 8 * n:
        raise RuntimeError("feedback returned %d floats, expected %d" % (got, 8 * n))
    return [[fb[8 * j + 4 + k] for k in range(4)] for j in range(n)]


def phong_colours(phong, state, verts):
    doc = dict(state)
    doc["vertices"] = [{"position": p, "normal": nrm} for p, nrm in verts]
    out = subprocess.run([phong, "eval"], input=json.dumps(doc), capture_output=True, text=True)
    if out.returncode != 0:
        raise RuntimeError("phong eval failed: %s" % out.stderr)
    return json.loads(out.stdout)["front"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--phong", required=True)
    ap.add_argument("--cases", type=int, default=40)
    ap.add_argument("--vertices", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    try:
        gl = gl_api.GL()
    except SystemExit as e:
        print("OSMesa unavailable: %s" % e, file=sys.stderr)
        return 3
    rng = random.Random(args.seed)
    worst = 0.0
    failures = 0
    for case in range(args.cases):
        state = random_state(rng)
        verts = random_vertices(rng, state, args.vertices)
        mesa = mesa_colours(gl, state, verts)
        ours = phong_colours(args.phong, state, verts)
        case_worst = max(abs(a - b) for m, o in zip(mesa, ours) for a, b in zip(m, o))
        worst = max(worst, case_worst)
        if case_worst > TOLERANCE:
            failures += 1
            j = max(range(len(verts)), key=lambda j: max(abs(a - b) for a, b in zip(mesa[j], ours[j])))
            print("case %d: max difference %.3g at vertex %s: mesa %s phong %s"
                  % (case, case_worst, verts[j], mesa[j], ours[j]), file=sys.stderr)
    print("renderer: %s" % gl.glGetString(gl_api.GL_RENDERER).decode())
    print("cases: %d x %d vertices, max |mesa - phong| = %.3g (tolerance %g)"
          % (args.cases, args.vertices, worst, TOLERANCE))
    gl.close()
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
