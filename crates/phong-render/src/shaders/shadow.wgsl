// Planar projected shadows: the scene's geometry drawn through one light's shadow matrix
// into one channel of a shadow mask (1 where the plane is in that light's shadow).
// Writing the constant 1 makes overlapping shadow triangles count once (the job a stencil
// does in fixed-function OpenGL); nothing is depth tested, so the mask cannot z-fight
// with the plane, which later reads it per pixel. lighting.wgsl is prepended (for Frame).

struct ShadowPass {
    // clip_from_world * translate(origin) * shadow_matrix_about(origin), built in f64.
    clip_from_rebased: mat4x4f,
    // The scene's local origin that coordinates are taken relative to.
    origin: vec4f,
    // The plane for rebased coordinates, unit normal oriented towards the light.
    plane: vec4f,
    // Height of a point light above the plane; a huge value for directional lights.
    light_height: f32,
    // Points lower than this lie on the plane and cast nothing (a floor of the scene's
    // own would otherwise shadow itself).
    min_height: f32,
    _pad1: f32,
    _pad2: f32,
}

struct CasterDraw {
    world_from_local: mat4x4f,
}

@group(0) @binding(0) var<uniform> pass_: ShadowPass;
@group(1) @binding(0) var<uniform> caster: CasterDraw;

struct VertexIn {
    @location(0) position: vec3f,
}

struct VertexOut {
    @builtin(position) clip: vec4f,
    // Height of the casting point above the plane: only min_height <= h < light height
    // casts.
    @location(0) height: f32,
}

@vertex
fn vs_shadow(in: VertexIn) -> VertexOut {
    var out: VertexOut;
    let world = caster.world_from_local * vec4f(in.position, 1.0);
    let rebased = vec4f(world.xyz / world.w - pass_.origin.xyz, 1.0);
    out.clip = pass_.clip_from_rebased * rebased;
    out.height = dot(pass_.plane.xyz, rebased.xyz) + pass_.plane.w;
    return out;
}

@fragment
fn fs_shadow(in: VertexOut) -> @location(0) vec4f {
    // Geometry below or on the plane casts nothing; above the light the projected
    // homogeneous w is negative and the rasteriser's clipping has already removed it.
    if in.height < pass_.min_height || in.height >= pass_.light_height {
        discard;
    }
    return vec4f(1.0);
}

// A triangle covering the whole target, for clearing one mask channel (the pipeline's
// write mask picks it) while the other channels keep shadows drawn in earlier frames.
@vertex
fn vs_whole_target(@builtin(vertex_index) index: u32) -> @builtin(position) vec4f {
    let corner = vec2f(f32((index << 1u) & 2u), f32(index & 2u));
    return vec4f(corner * 2.0 - 1.0, 0.0, 1.0);
}

@fragment
fn fs_clear() -> @location(0) vec4f {
    return vec4f(0.0);
}
