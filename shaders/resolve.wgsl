// safecell MSAA resolve: the mean of a pixel's four samples, drawn as a
// full-screen triangle (scissored to the rectangles that changed). The
// samples are sRGB-encoded values, as the scene writes them; so is the mean.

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
