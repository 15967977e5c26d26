// Scene geometry and the ground, lit per vertex (Gouraud, as fixed-function OpenGL) or per
// fragment. lighting.wgsl is prepended.

// Draw flags (`gpu_types.rs`).
const DRAW_ALPHA_MASK: u32 = 1u;
const DRAW_ALPHA_BLEND: u32 = 2u;
const DRAW_BASE_TEXTURE: u32 = 4u;
const DRAW_EMISSIVE_TEXTURE: u32 = 8u;
const DRAW_MR_TEXTURE: u32 = 16u;
const DRAW_VERTEX_COLORS: u32 = 32u;
const DRAW_ON_SHADOW_PLANE: u32 = 64u;
const DRAW_BOUNDED_SPECULAR: u32 = 128u;
const DRAW_NORMAL_TEXTURE: u32 = 256u;
const DRAW_OCCLUSION_TEXTURE: u32 = 512u;

struct Draw {
    world_from_local: mat4x4f,
    // Columns of the normal matrix (inverse transpose of the upper 3x3).
    normal_matrix_0: vec4f,
    normal_matrix_1: vec4f,
    normal_matrix_2: vec4f,
    front: Material,
    back: Material,
    base_color_factor: vec4f,
    // Texture slot k (0 base colour, 1 emissive, 2 metallic-roughness, 3 normal,
    // 4 occlusion): rows 2k and 2k+1 of its 2x3 UV transform in xyz; w of row 2k is the
    // UV set (0 or 1).
    uv_transform: array<vec4f, 10>,
    metallic: f32,
    roughness: f32,
    alpha_cutoff: f32,
    flags: u32,
    light_offset: u32,
    light_count: u32,
    normal_scale: f32,
    occlusion_strength: f32,
    // Where each light group of the list ends (see `group_lights`): group g is entries
    // light_group_ends[g - 1] to light_group_ends[g] of the list.
    light_group_ends: vec4u,
}

// The lights and the draws' light lists come from uniform buffers when they fit
// (UNIFORM_LIGHTS; the capacities are prepended by `mesh_shader_source`), else from the
// storage buffers, which have no limit. CPU drivers load storage buffers lane by lane and
// uniform buffers once per draw, the difference of most of the fragment shading time on
// lavapipe. The unused pair is bound to small placeholders.
override UNIFORM_LIGHTS: bool = false;

// The draw reaches the shadow plane of a frame with shadows (set per draw's pipeline):
// its fragments that lie on the plane (a floor of the scene's own, say) read the shadow
// masks as the ground does, and are lit per fragment to do so in per-vertex mode too.
override PLANE_RECEIVERS: bool = false;

@group(0) @binding(0) var<uniform> frame: Frame;
@group(0) @binding(1) var<storage, read> lights: array<Light>;
@group(0) @binding(2) var<storage, read> light_indices: array<u32>;
@group(0) @binding(3) var shadow_masks: texture_2d_array<f32>;
@group(0) @binding(6) var mask_sampler: sampler;
@group(0) @binding(4) var<uniform> uniform_lights: array<Light, UNIFORM_LIGHT_CAPACITY>;
@group(0) @binding(5) var<uniform> uniform_light_indices: array<vec4u, UNIFORM_LIGHT_INDEX_CAPACITY / 4>;

// Light k of the current draw's list.
fn draw_light(k: u32) -> Light {
    let entry = draw.light_offset + k;
    if UNIFORM_LIGHTS {
        return uniform_lights[uniform_light_indices[entry / 4u][entry % 4u]];
    }
    return lights[light_indices[entry]];
}

@group(1) @binding(0) var<uniform> draw: Draw;

@group(2) @binding(0) var base_color_texture: texture_2d<f32>;
@group(2) @binding(1) var base_color_sampler: sampler;
@group(2) @binding(2) var emissive_texture: texture_2d<f32>;
@group(2) @binding(3) var emissive_sampler: sampler;
@group(2) @binding(4) var metallic_roughness_texture: texture_2d<f32>;
@group(2) @binding(5) var metallic_roughness_sampler: sampler;
@group(2) @binding(6) var normal_texture: texture_2d<f32>;
@group(2) @binding(7) var normal_sampler: sampler;
@group(2) @binding(8) var occlusion_texture: texture_2d<f32>;
@group(2) @binding(9) var occlusion_sampler: sampler;

struct VertexIn {
    @location(0) position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv0: vec2f,
    @location(3) uv1: vec2f,
    @location(4) color: vec4f,
    @location(5) tangent: vec4f,
}

struct VertexOut {
    @builtin(position) clip: vec4f,
    @location(0) world_position: vec3f,
    @location(1) normal: vec3f,
    @location(2) uv0: vec2f,
    @location(3) uv1: vec2f,
    @location(4) color: vec4f,
    // Per-vertex mode: the clamped colours of each side (rgb; a of primary is alpha).
    @location(5) front_primary: vec4f,
    @location(6) front_secondary: vec3f,
    @location(7) back_primary: vec4f,
    @location(8) back_secondary: vec3f,
    // World-space tangent, and in w the bitangent's sign (the model's mirroring included).
    @location(9) tangent: vec4f,
}

fn safe_normalize(v: vec3f) -> vec3f {
    let length = length(v);
    return select(vec3f(0.0), v / length, length > 0.0);
}

fn to_eye_at(p: vec3f) -> vec3f {
    if LOCAL_VIEWER {
        return safe_normalize(frame.eye_position.xyz - p);
    }
    return frame.view_direction.xyz;
}

// The material with vertex colours applied to ambient and diffuse (glColorMaterial's
// GL_AMBIENT_AND_DIFFUSE, which is what glTF's COLOR_0 scaling the base colour means).
fn colored(material: Material, color: vec4f) -> Material {
    var m = material;
    if (draw.flags & DRAW_VERTEX_COLORS) != 0u {
        m.ambient = vec4f(m.ambient.rgb * color.rgb, m.ambient.a);
        m.diffuse = m.diffuse * color;
    }
    return m;
}

// Mask layer `layer` (four lights) at the point p of the plane seen at `pixel`: loaded at
// the pixel from screen-space masks; from plane-space ones sampled bilinearly where p lies
// on the mask's square, and no shadow outside it.
fn mask_texel(layer: i32, pixel: vec2u, p: vec3f) -> vec4f {
    if frame.plane_masks == 0u {
        return textureLoad(shadow_masks, pixel, layer, 0);
    }
    let uv = vec2f(dot(frame.mask_u, vec4f(p, 1.0)), dot(frame.mask_v, vec4f(p, 1.0)));
    if any(uv < vec2f(0.0)) || any(uv > vec2f(1.0)) {
        return vec4f(0.0);
    }
    return textureSampleLevel(shadow_masks, mask_sampler, uv, layer, 0.0);
}

// The mask layers of the frame's shadows (four lights each, SHADOW_LAYERS of them: a
// constant per pipeline), read once per fragment on the plane. CPU drivers run both
// sides of every branch, so a layer read only where a light needs it would be read once
// per light.
override SHADOW_LAYERS: u32 = 8u;
struct MaskLayers {
    layer_0: vec4f,
    layer_1: vec4f,
    layer_2: vec4f,
    layer_3: vec4f,
    layer_4: vec4f,
    layer_5: vec4f,
    layer_6: vec4f,
    layer_7: vec4f,
}

fn read_mask_layers(pixel: vec2u, p: vec3f) -> MaskLayers {
    var m: MaskLayers;
    if SHADOW_LAYERS > 0u { m.layer_0 = mask_texel(0, pixel, p); }
    if SHADOW_LAYERS > 1u { m.layer_1 = mask_texel(1, pixel, p); }
    if SHADOW_LAYERS > 2u { m.layer_2 = mask_texel(2, pixel, p); }
    if SHADOW_LAYERS > 3u { m.layer_3 = mask_texel(3, pixel, p); }
    if SHADOW_LAYERS > 4u { m.layer_4 = mask_texel(4, pixel, p); }
    if SHADOW_LAYERS > 5u { m.layer_5 = mask_texel(5, pixel, p); }
    if SHADOW_LAYERS > 6u { m.layer_6 = mask_texel(6, pixel, p); }
    if SHADOW_LAYERS > 7u { m.layer_7 = mask_texel(7, pixel, p); }
    return m;
}

// The share of the point in the shadow of mask slot `slot` (layer slot / 4, channel
// slot % 4); 0 for -1 (no slot), which as a u32 lies past every layer.
fn mask_share(m: MaskLayers, slot: i32) -> f32 {
    let s = u32(slot);
    let channel = s % 4u;
    var share = 0.0;
    if SHADOW_LAYERS > 0u && s / 4u == 0u { share = m.layer_0[channel]; }
    if SHADOW_LAYERS > 1u && s / 4u == 1u { share = m.layer_1[channel]; }
    if SHADOW_LAYERS > 2u && s / 4u == 2u { share = m.layer_2[channel]; }
    if SHADOW_LAYERS > 3u && s / 4u == 3u { share = m.layer_3[channel]; }
    if SHADOW_LAYERS > 4u && s / 4u == 4u { share = m.layer_4[channel]; }
    if SHADOW_LAYERS > 5u && s / 4u == 5u { share = m.layer_5[channel]; }
    if SHADOW_LAYERS > 6u && s / 4u == 6u { share = m.layer_6[channel]; }
    if SHADOW_LAYERS > 7u && s / 4u == 7u { share = m.layer_7[channel]; }
    return share;
}

// emission (unless an emissive texture adds it later) + global ambient * ambient + the
// sum over the draw's lights; unclamped. On the shadow plane (`on_plane`) a light's
// direct terms are scaled by the share of the pixel outside its shadow.
fn shade_side(material: Material, p: vec3f, n: vec3f, pixel: vec2u, on_plane: bool) -> Side {
    var primary = material.ambient.rgb * frame.global_ambient.rgb;
    if (draw.flags & DRAW_EMISSIVE_TEXTURE) == 0u {
        primary += material.emission.rgb;
    }
    var sum = Side(primary, vec3f(0.0));
    let to_eye = to_eye_at(p);
    var masks: MaskLayers;
    if on_plane {
        masks = read_mask_layers(pixel, p);
    }
    sum = scene_light_groups(sum, masks, material, p, n, to_eye, on_plane);
    if SEPARATE_SPECULAR {
        return Side(finite_or_zero(sum.primary), finite_or_zero(sum.secondary));
    }
    return Side(finite_or_zero(sum.primary + sum.secondary), vec3f(0.0));
}

// A draw's list comes in up to four groups (`light_group` in Rust): plain lights, lights
// with a specular colour, spots, spots with a specular colour. `scene_light_groups`,
// which `mesh_shader_source` writes for the groups the scene has, calls `group_lights` on
// each, with a `keep` (a constant) that clears the flags the group's lights lack, so that
// the spot cone and the specular term leave the code of the groups without them: CPU
// drivers run both sides of every branch, so one loop over mixed lights costs each light
// the terms of every kind.

// `sum` with entries first..end of the draw's list added, in order. The test comes at
// the end: CPU drivers run a loop's body once more after a test at the top fails (masked
// off, but computed).
fn group_lights(sum_in: Side, first: u32, end: u32, keep: u32, masks: MaskLayers, material: Material, p: vec3f, n: vec3f, to_eye: vec3f, on_plane: bool) -> Side {
    var sum = sum_in;
    var k = first;
    loop {
        if k >= end {
            break;
        }
        let light = draw_light(k);
        var direct = 1.0;
        if on_plane {
            direct = 1.0 - mask_share(masks, light.shadow_slot);
        }
        let c = light_side(light, light.flags & keep, material, p, n, to_eye, direct);
        sum = Side(sum.primary + c.primary, sum.secondary + c.secondary);
        k++;
        if k >= end {
            break;
        }
    }
    return sum;
}

fn uv_for(slot: u32, uv0: vec2f, uv1: vec2f) -> vec2f {
    let row0 = draw.uv_transform[2u * slot];
    let row1 = draw.uv_transform[2u * slot + 1u];
    let uv = select(uv0, uv1, row0.w > 0.5);
    return vec2f(dot(row0.xyz, vec3f(uv, 1.0)), dot(row1.xyz, vec3f(uv, 1.0)));
}

@vertex
fn vs_main(in: VertexIn) -> VertexOut {
    var out: VertexOut;
    let world = draw.world_from_local * vec4f(in.position, 1.0);
    out.clip = frame.clip_from_world * world;
    out.world_position = world.xyz;
    let normal_matrix = mat3x3f(draw.normal_matrix_0.xyz, draw.normal_matrix_1.xyz, draw.normal_matrix_2.xyz);
    out.normal = safe_normalize(normal_matrix * in.normal);
    out.uv0 = in.uv0;
    out.uv1 = in.uv1;
    out.color = in.color;
    let model = mat3x3f(draw.world_from_local[0].xyz, draw.world_from_local[1].xyz, draw.world_from_local[2].xyz);
    let mirrored = select(1.0, -1.0, determinant(model) < 0.0);
    out.tangent = vec4f(safe_normalize(model * in.tangent.xyz), in.tangent.w * mirrored);
    if !PER_FRAGMENT && !IS_GROUND {
        let front_material = colored(draw.front, in.color);
        let front = shade_side(front_material, out.world_position, out.normal, vec2u(0u), false);
        out.front_primary = vec4f(clamp(front.primary, vec3f(0.0), vec3f(1.0)), front_material.diffuse.a);
        out.front_secondary = clamp(front.secondary, vec3f(0.0), vec3f(1.0));
        if TWO_SIDED {
            let back_material = colored(draw.back, in.color);
            let back = shade_side(back_material, out.world_position, -out.normal, vec2u(0u), false);
            out.back_primary = vec4f(clamp(back.primary, vec3f(0.0), vec3f(1.0)), back_material.diffuse.a);
            out.back_secondary = clamp(back.secondary, vec3f(0.0), vec3f(1.0));
        }
    }
    return out;
}

// glTF's metallic-roughness at one texel mapped to Phong by the importer's closed form,
// its specular scaled into [0, 1] when `bounded` (phong-scene `mapping::texel_terms`; the
// renderer's tests compare the two).
fn material_from_metallic_roughness(base: vec4f, metallic_in: f32, roughness_in: f32, emission: vec4f, bounded: bool) -> Material {
    let metallic = clamp(metallic_in, 0.0, 1.0);
    let r = clamp(roughness_in, 0.01, 1.0);
    let alpha2 = (r * r) * (r * r);
    let shininess = min(max(2.0 / alpha2 - 2.0, 0.0), 128.0);
    let f0 = mix(vec3f(0.04), base.rgb, metallic);
    let diffuse = base.rgb * (1.0 - metallic);
    var m: Material;
    m.emission = emission;
    m.ambient = vec4f(diffuse, 1.0);
    m.diffuse = vec4f(diffuse, base.a);
    var specular = f0 * ((shininess + 2.0) / 8.0);
    let brightest = max(specular.r, max(specular.g, specular.b));
    if bounded && brightest > 1.0 {
        specular = specular / brightest;
    }
    m.specular = vec4f(specular, 1.0);
    m.shininess = shininess;
    return m;
}

// glTF's normal texture: the texel (scaled in x and y by `normalTexture.scale`) in the
// tangent frame of the interpolated normal `n`, the tangent made orthogonal to it, the
// bitangent `cross(n, t) * w`. Falls back to `n` where the frame is degenerate.
fn perturbed_normal(n: vec3f, tangent: vec4f, texel: vec3f) -> vec3f {
    let t = safe_normalize(tangent.xyz - n * dot(n, tangent.xyz));
    if dot(t, t) == 0.0 || dot(n, n) == 0.0 {
        return n;
    }
    let b = cross(n, t) * select(1.0, -1.0, tangent.w < 0.0);
    let m = (texel * 2.0 - 1.0) * vec3f(draw.normal_scale, draw.normal_scale, 1.0);
    let perturbed = safe_normalize(t * m.x + b * m.y + n * m.z);
    return select(n, perturbed, dot(perturbed, perturbed) > 0.0);
}

fn srgb_encode(linear: vec3f) -> vec3f {
    let low = linear * 12.92;
    let high = 1.055 * pow(linear, vec3f(1.0 / 2.4)) - 0.055;
    return select(high, low, linear <= vec3f(0.0031308));
}

@fragment
fn fs_main(in: VertexOut, @builtin(front_facing) is_front: bool) -> @location(0) vec4f {
    var base_texel = vec4f(1.0);
    var emissive_texel = vec4f(1.0);
    var mr_texel = vec4f(1.0);
    if HAS_TEXTURES {
        if (draw.flags & DRAW_BASE_TEXTURE) != 0u {
            base_texel = textureSampleLevel(base_color_texture, base_color_sampler, uv_for(0u, in.uv0, in.uv1), 0.0);
        }
        if (draw.flags & DRAW_EMISSIVE_TEXTURE) != 0u {
            emissive_texel = textureSampleLevel(emissive_texture, emissive_sampler, uv_for(1u, in.uv0, in.uv1), 0.0);
        }
        if (draw.flags & DRAW_MR_TEXTURE) != 0u {
            mr_texel = textureSampleLevel(metallic_roughness_texture, metallic_roughness_sampler, uv_for(2u, in.uv0, in.uv1), 0.0);
        }
    }
    let back = TWO_SIDED && !is_front;
    var primary: vec4f;
    var secondary: vec3f;
    // GL_MODULATE: the lit primary colour times the base colour texel.
    var modulate = base_texel;
    var on_plane = IS_GROUND;
    if !IS_GROUND && PLANE_RECEIVERS && (draw.flags & DRAW_ON_SHADOW_PLANE) != 0u {
        let height = dot(frame.ground_plane.xyz, in.world_position) + frame.ground_plane.w;
        on_plane = abs(height) <= frame.plane_tolerance;
    }
    if PER_FRAGMENT || on_plane {
        var material = draw.front;
        if back {
            material = draw.back;
        }
        if HAS_TEXTURES && PER_FRAGMENT && (draw.flags & DRAW_MR_TEXTURE) != 0u {
            // The texel's own Phong material; the base texel is part of it.
            var base = draw.base_color_factor * base_texel;
            if (draw.flags & DRAW_VERTEX_COLORS) != 0u {
                base *= in.color;
            }
            material = material_from_metallic_roughness(base, draw.metallic * mr_texel.b, draw.roughness * mr_texel.g, material.emission, (draw.flags & DRAW_BOUNDED_SPECULAR) != 0u);
            modulate = vec4f(1.0);
        } else {
            material = colored(material, in.color);
        }
        var n = safe_normalize(in.normal);
        if HAS_TEXTURES && PER_FRAGMENT {
            if (draw.flags & DRAW_NORMAL_TEXTURE) != 0u {
                let texel = textureSampleLevel(normal_texture, normal_sampler, uv_for(3u, in.uv0, in.uv1), 0.0);
                n = perturbed_normal(n, in.tangent, texel.rgb);
            }
            if (draw.flags & DRAW_OCCLUSION_TEXTURE) != 0u {
                // Occlusion scales the ambient terms (global and per light), which all
                // go through the material's ambient colour.
                let texel = textureSampleLevel(occlusion_texture, occlusion_sampler, uv_for(4u, in.uv0, in.uv1), 0.0);
                let occlusion = 1.0 + draw.occlusion_strength * (texel.r - 1.0);
                material.ambient = vec4f(material.ambient.rgb * occlusion, material.ambient.a);
            }
        }
        n = select(1.0, -1.0, back) * n;
        let side = shade_side(material, in.world_position, n, vec2u(in.clip.xy), on_plane);
        primary = vec4f(clamp(side.primary, vec3f(0.0), vec3f(1.0)), material.diffuse.a);
        secondary = clamp(side.secondary, vec3f(0.0), vec3f(1.0));
    } else {
        primary = select(in.front_primary, in.back_primary, back);
        secondary = select(in.front_secondary, in.back_secondary, back);
    }
    var color = primary * modulate;
    if (draw.flags & DRAW_EMISSIVE_TEXTURE) != 0u {
        let emission = select(draw.front.emission.rgb, draw.back.emission.rgb, back);
        color = vec4f(clamp(color.rgb + emission * emissive_texel.rgb, vec3f(0.0), vec3f(1.0)), color.a);
    }
    color = vec4f(color.rgb + secondary, color.a);
    if ALPHA_MASK && (draw.flags & DRAW_ALPHA_MASK) != 0u && color.a < draw.alpha_cutoff {
        discard;
    }
    var alpha = 1.0;
    if (draw.flags & DRAW_ALPHA_BLEND) != 0u {
        alpha = clamp(color.a, 0.0, 1.0);
    }
    var rgb = clamp(color.rgb, vec3f(0.0), vec3f(1.0));
    if SRGB_OUTPUT {
        rgb = srgb_encode(rgb);
    }
    return vec4f(rgb, alpha);
}
