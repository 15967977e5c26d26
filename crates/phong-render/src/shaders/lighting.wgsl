// The OpenGL fixed-function lighting model (lighting-model.md, sections 2 and 5), in world
// space: the same equation as phong-core's f64 reference (`reference.rs`), which the
// renderer's tests compare against. Prepended to mesh.wgsl and shadow.wgsl.

// ---- Specialisation: the renderer sets these per scene (`Specialization` in Rust). ----
// Meaning switches: they change the result.
override PER_FRAGMENT: bool = true;
override TWO_SIDED: bool = false;
override SEPARATE_SPECULAR: bool = false;
override LOCAL_VIEWER: bool = false;
override SRGB_OUTPUT: bool = true;
override IS_GROUND: bool = false;
// The draw's material uses alpha MASK: the only pipelines with a discard (the others keep
// early depth testing).
override ALPHA_MASK: bool = true;
// What the scene uses: false removes work whose result is known (true everywhere is the
// generic pipeline, which gives identical pixels).
override HAS_DIRECTIONAL: bool = true;
override HAS_POSITIONAL: bool = true;
override HAS_ATTENUATION: bool = true;
override HAS_SPOT: bool = true;
override HAS_SPECULAR: bool = true;
override HAS_GLTF_FALLOFF: bool = true;
override HAS_TEXTURES: bool = true;

// Light flags (`gpu_types.rs`).
const LIGHT_DIRECTIONAL: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
const LIGHT_ATTENUATED: u32 = 4u;
const LIGHT_GLTF_FALLOFF: u32 = 8u;
const LIGHT_HAS_RANGE: u32 = 16u;
const LIGHT_SPECULAR: u32 = 32u;

// Stands in for +infinity (attenuation 1/0): positive terms saturate to 1 after clamping,
// opposite saturated terms cancel to 0, as the reference's infinities do.
const SATURATED: f32 = 1e30;

struct Light {
    // xyz: position (already divided by w) or unit direction towards the light.
    position: vec4f,
    ambient: vec4f,
    diffuse: vec4f,
    specular: vec4f,
    spot_direction: vec3f,
    spot_cos_cutoff: f32,
    attenuation: vec3f,
    spot_exponent: f32,
    flags: u32,
    range: f32,
    spot_cos_inner: f32,
    // Shadow mask slot (layer * 4 + channel), or -1 when the light casts no shadow.
    shadow_slot: i32,
    // sin^2 of the outer (cutoff) and inner cone angles of the glTF falloff.
    spot_sin2_cutoff: f32,
    spot_sin2_inner: f32,
}

struct Material {
    emission: vec4f,
    ambient: vec4f,
    diffuse: vec4f,
    specular: vec4f,
    shininess: f32,
    _pad0: f32,
    _pad1: f32,
    _pad2: f32,
}

struct Frame {
    clip_from_world: mat4x4f,
    eye_position: vec4f,
    // Unit vector towards the viewer (the eye-space +z of a non-local viewer).
    view_direction: vec4f,
    global_ambient: vec4f,
    ground_plane: vec4f,
    light_count: u32,
    shadow_count: u32,
    // Fragments within this distance of the plane lie on it (they receive its shadows).
    plane_tolerance: f32,
    // 1: the masks lie on the plane (sampled at mask_uv of the point), 0: on the screen
    // (loaded at the pixel).
    plane_masks: u32,
    // Rows taking a world point (w = 1) to plane-space mask coordinates.
    mask_u: vec4f,
    mask_v: vec4f,
}

// x^e with the limit 0^0 = 1 (and x^0 = 1 for every x); x <= 0 with e > 0 gives 0.
fn pow_limit(x: f32, e: f32) -> f32 {
    if e == 0.0 {
        return 1.0;
    }
    if x <= 0.0 {
        return 0.0;
    }
    return pow(x, e);
}

// Multiplies by a factor that may be SATURATED, keeping zero components zero.
fn scale_saturating(c: vec3f, factor: f32) -> vec3f {
    return select(c * factor, vec3f(0.0), c == vec3f(0.0));
}

struct Side {
    // Unclamped primary (rgb) and secondary (rgb) colours.
    primary: vec3f,
    secondary: vec3f,
}

// 1 / (a0 + a1 d + a2 d^2), or KHR's windowed inverse square; SATURATED where infinite.
// `flags` are the light's, less those its group clears (`group_lights` in mesh.wgsl).
fn distance_factor(light: Light, flags: u32, d: f32) -> f32 {
    if HAS_GLTF_FALLOFF && (flags & LIGHT_GLTF_FALLOFF) != 0u {
        if d == 0.0 {
            return SATURATED;
        }
        var window = 1.0;
        if (flags & LIGHT_HAS_RANGE) != 0u {
            let q = d / light.range;
            window = clamp(1.0 - q * q * q * q, 0.0, 1.0);
        }
        return window / (d * d);
    }
    if HAS_ATTENUATION && (flags & LIGHT_ATTENUATED) != 0u {
        let denominator = light.attenuation.x + d * (light.attenuation.y + d * light.attenuation.z);
        if denominator <= 0.0 {
            return SATURATED;
        }
        return min(1.0 / denominator, SATURATED);
    }
    return 1.0;
}

// The spot factor of a vertex in the unit direction `to_vertex` from the light (1
// without a cone).
fn spot_factor(light: Light, flags: u32, to_vertex: vec3f) -> f32 {
    if !HAS_SPOT || (flags & LIGHT_SPOT) == 0u {
        return 1.0;
    }
    let c = dot(to_vertex, light.spot_direction);
    if HAS_GLTF_FALLOFF && (flags & LIGHT_GLTF_FALLOFF) != 0u {
        // KHR's t = (c - cos o) / (cos i - cos o) without subtracting cosines near 1
        // (narrow cones lose every digit that way in f32): with s2 = sin^2 of the angle,
        // c - cos o = (sin^2 o - s2) / (c + cos o). Outer angles are at most 90 degrees.
        let side = cross(to_vertex, light.spot_direction);
        let s2 = dot(side, side);
        if c <= 0.0 || s2 >= light.spot_sin2_cutoff {
            return 0.0;
        }
        let width = (light.spot_sin2_cutoff - light.spot_sin2_inner) / (light.spot_cos_inner + light.spot_cos_cutoff);
        if width <= 0.0 {
            return 1.0;
        }
        let t = clamp((light.spot_sin2_cutoff - s2) / (c + light.spot_cos_cutoff) / width, 0.0, 1.0);
        return t * t;
    }
    // Narrow cones (cos(cutoff) > 0.5, below 60 degrees) are tested by sin^2 of the angle,
    // whose f32 rounding is relative; the cosine rounds to 1 near the axis.
    if light.spot_cos_cutoff > 0.5 {
        let side = cross(to_vertex, light.spot_direction);
        if c <= 0.0 || dot(side, side) > light.spot_sin2_cutoff {
            return 0.0;
        }
    } else if c < light.spot_cos_cutoff {
        return 0.0;
    }
    return pow_limit(max(c, 0.0), light.spot_exponent);
}

// One light's contribution to one side; `direct` scales its diffuse and specular terms
// (1 - shadow coverage on the ground, 1 elsewhere). Returns ambient+diffuse in the
// first, specular in the second field. `flags` are the light's `LIGHT_*` flags, passed apart
// so that a group's loop can clear, as constants, those its lights lack, and its code
// holds none of their terms.
fn light_side(light: Light, flags: u32, material: Material, p: vec3f, n: vec3f, to_eye: vec3f, direct: f32) -> Side {
    var l = light.position.xyz;
    var distance = -1.0;
    if HAS_POSITIONAL && (!HAS_DIRECTIONAL || (flags & LIGHT_DIRECTIONAL) == 0u) {
        let to_light = light.position.xyz - p;
        distance = length(to_light);
        l = select(vec3f(0.0), to_light / distance, distance > 0.0);
    }
    var factor = 1.0;
    if distance >= 0.0 {
        factor = distance_factor(light, flags, distance);
        // At the apex the direction is undefined: inside the cone with factor 1.
        if distance > 0.0 {
            factor *= spot_factor(light, flags, -l);
        }
    }
    if factor == 0.0 {
        return Side(vec3f(0.0), vec3f(0.0));
    }
    let ambient = light.ambient.rgb * material.ambient.rgb;
    let n_dot_l = dot(n, l);
    let diffuse = max(n_dot_l, 0.0) * light.diffuse.rgb * material.diffuse.rgb;
    var specular = vec3f(0.0);
    if HAS_SPECULAR && (flags & LIGHT_SPECULAR) != 0u && n_dot_l > 0.0 {
        let h = l + to_eye;
        let h_length = length(h);
        // L + Obs = 0: the halfway vector is undefined, no specular.
        if h_length > 0.0 {
            let n_dot_h = max(dot(n, h / h_length), 0.0);
            specular = pow_limit(n_dot_h, material.shininess) * light.specular.rgb * material.specular.rgb;
        }
    }
    return Side(scale_saturating(ambient + diffuse * direct, factor), scale_saturating(specular * direct, factor));
}

// Removes NaN from opposite saturated terms (+SATURATED + -SATURATED is 0 already; this
// guards against products of SATURATED overflowing to infinity and meeting).
fn finite_or_zero(v: vec3f) -> vec3f {
    return select(v, vec3f(0.0), v != v);
}
