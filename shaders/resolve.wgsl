// safecell's resolves, drawn as a full-screen triangle (scissored to the
// rectangles that changed), from the 3-D pass's colour into the
// single-sample image:
//
// * fs_resolve: 4× MSAA, the mean of a pixel's four samples;
// * fs_fxaa: single-sample, FXAA (Lottes's "FXAA lite": the luma of the
//   pixel and its four diagonal neighbours gives the local edge's
//   direction, along which up to ±4 px are blended; where it is flat the
//   taps fall on the pixel itself). Every pixel takes the same path: on a
//   software rasteriser a branch that skips flat pixels cost more than it
//   saved.
//
// The values are sRGB-encoded, as the scene writes them; so is the result
// (FXAA works on encoded luma by design).

@group(0) @binding(0) var samples: texture_multisampled_2d<f32>;

@vertex
fn vs_full(@builtin(vertex_index) i: u32) -> @builtin(position) vec4<f32> {
    // (-1, -1), (3, -1), (-1, 3): one triangle covering the viewport.
    let x = f32(i32(i & 1u) * 4 - 1);
    let y = f32(i32(i >> 1u) * 4 - 1);
    return vec4<f32>(x, y, 0.0, 1.0);
}

@fragment
fn fs_resolve(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let c = vec2<i32>(p.xy);
    let sum = textureLoad(samples, c, 0) + textureLoad(samples, c, 1) + textureLoad(samples, c, 2)
        + textureLoad(samples, c, 3);
    return sum * 0.25;
}

// The single-sample image FXAA reads (its own bindings: a pipeline uses
// either these or `samples`): the pixel and its corners exactly, the taps
// along the edge bilinear, clamped at the image's edges.
@group(0) @binding(1) var image: texture_2d<f32>;
@group(0) @binding(2) var bilinear: sampler;

// The blend's reach along the edge (px; the resolve's margin in
// render/resolve.rs covers it) and the damping of short directions.
const SPAN_MAX: f32 = 8.0;
const REDUCE_MUL: f32 = 0.125;
const REDUCE_MIN: f32 = 0.0078125;

fn luma(c: vec3<f32>) -> f32 {
    return dot(c, vec3<f32>(0.299, 0.587, 0.114));
}

fn at(uv: vec2<f32>) -> vec3<f32> {
    return textureSampleLevel(image, bilinear, uv, 0.0).rgb;
}

@fragment
fn fs_fxaa(@builtin(position) p: vec4<f32>) -> @location(0) vec4<f32> {
    let texel = 1.0 / vec2<f32>(textureDimensions(image));
    // p.xy is the pixel's centre.
    let uv = p.xy * texel;
    let c = vec2<i32>(p.xy);
    let last = vec2<i32>(textureDimensions(image)) - 1;
    let m = textureLoad(image, c, 0).rgb;
    let nw = luma(textureLoad(image, clamp(c + vec2<i32>(-1, -1), vec2<i32>(0), last), 0).rgb);
    let ne = luma(textureLoad(image, clamp(c + vec2<i32>(1, -1), vec2<i32>(0), last), 0).rgb);
    let sw = luma(textureLoad(image, clamp(c + vec2<i32>(-1, 1), vec2<i32>(0), last), 0).rgb);
    let se = luma(textureLoad(image, clamp(c + vec2<i32>(1, 1), vec2<i32>(0), last), 0).rgb);
    let lm = luma(m);
    let lo = min(lm, min(min(nw, ne), min(sw, se)));
    let hi = max(lm, max(max(nw, ne), max(sw, se)));
    // Along the edge: perpendicular to the luma gradient.
    var dir = vec2<f32>(-((nw + ne) - (sw + se)), (nw + sw) - (ne + se));
    let reduce = max((nw + ne + sw + se) * (0.25 * REDUCE_MUL), REDUCE_MIN);
    let scale = 1.0 / (min(abs(dir.x), abs(dir.y)) + reduce);
    dir = clamp(dir * scale, vec2<f32>(-SPAN_MAX), vec2<f32>(SPAN_MAX)) * texel;
    let a = 0.5 * (at(uv + dir * (1.0 / 3.0 - 0.5)) + at(uv + dir * (2.0 / 3.0 - 0.5)));
    let b = a * 0.5 + 0.25 * (at(uv - dir * 0.5) + at(uv + dir * 0.5));
    // The wider blend unless it leaves the neighbourhood's range (it
    // crossed into another edge).
    let lb = luma(b);
    return vec4<f32>(select(b, a, lb < lo || lb > hi), 1.0);
}
