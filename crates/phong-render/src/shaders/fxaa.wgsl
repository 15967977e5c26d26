// FXAA, the post-process anti-aliasing of Timothy Lottes (NVIDIA, 2009), in its compact
// form: per pixel, the luma of the four diagonal neighbours gives the edge's direction;
// two and four taps along it blend across the edge, and the four-tap blend is kept unless
// it leaves the neighbourhood's luma range. Runs on the encoded (display) colours, as
// the algorithm intends.

@group(0) @binding(0) var source: texture_2d<f32>;
@group(0) @binding(1) var source_sampler: sampler;

// The smallest and the relative damping of the direction's normaliser, and the longest
// blend in pixels (the published defaults).
const REDUCE_MIN: f32 = 1.0 / 128.0;
const REDUCE_MUL: f32 = 1.0 / 8.0;
const SPAN_MAX: f32 = 8.0;

struct VertexOut {
    @builtin(position) position: vec4<f32>,
    @location(0) uv: vec2<f32>,
}

// One triangle that covers the target.
@vertex
fn vs_fullscreen(@builtin(vertex_index) index: u32) -> VertexOut {
    let uv = vec2<f32>(f32((index << 1u) & 2u), f32(index & 2u));
    var out: VertexOut;
    out.position = vec4<f32>(uv.x * 2.0 - 1.0, 1.0 - uv.y * 2.0, 0.0, 1.0);
    out.uv = uv;
    return out;
}

fn luma(colour: vec3<f32>) -> f32 {
    return dot(colour, vec3<f32>(0.299, 0.587, 0.114));
}

fn tap(uv: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(source, source_sampler, uv, 0.0).rgb;
}

// The luma of the texel `offset` from `pixel`, clamped to the target (as the sampler's
// clamp-to-edge addressing).
fn neighbour_luma(pixel: vec2<i32>, offset: vec2<i32>, last: vec2<i32>) -> f32 {
    return luma(textureLoad(source, clamp(pixel + offset, vec2<i32>(0), last), 0).rgb);
}

@fragment
fn fs_fxaa(in: VertexOut) -> @location(0) vec4<f32> {
    let size = vec2<i32>(textureDimensions(source));
    let last = size - vec2<i32>(1);
    let pixel = vec2<i32>(in.position.xy);
    let texel = 1.0 / vec2<f32>(size);
    let centre = textureLoad(source, pixel, 0);
    let l_nw = neighbour_luma(pixel, vec2<i32>(-1, -1), last);
    let l_ne = neighbour_luma(pixel, vec2<i32>(1, -1), last);
    let l_sw = neighbour_luma(pixel, vec2<i32>(-1, 1), last);
    let l_se = neighbour_luma(pixel, vec2<i32>(1, 1), last);
    let l_m = luma(centre.rgb);
    let l_min = min(l_m, min(min(l_nw, l_ne), min(l_sw, l_se)));
    let l_max = max(l_m, max(max(l_nw, l_ne), max(l_sw, l_se)));
    // A neighbourhood of one luma has no edge to blend across: the pixel as it is (the
    // blends below would sample the centre alone and give the same).
    if l_max == l_min {
        return centre;
    }
    var dir = vec2<f32>(-((l_nw + l_ne) - (l_sw + l_se)), (l_nw + l_sw) - (l_ne + l_se));
    let reduce = max((l_nw + l_ne + l_sw + l_se) * 0.25 * REDUCE_MUL, REDUCE_MIN);
    let scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    dir = clamp(dir * scale, vec2<f32>(-SPAN_MAX), vec2<f32>(SPAN_MAX)) * texel;
    let two = 0.5 * (tap(in.uv + dir * (1.0 / 3.0 - 0.5)) + tap(in.uv + dir * (2.0 / 3.0 - 0.5)));
    let four = two * 0.5 + 0.25 * (tap(in.uv - dir * 0.5) + tap(in.uv + dir * 0.5));
    let l_four = luma(four);
    if l_four < l_min || l_four > l_max {
        return vec4<f32>(two, centre.a);
    }
    return vec4<f32>(four, centre.a);
}
