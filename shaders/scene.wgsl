// safecell scene shader: lit meshes with a shadowed key light, a procedural
// floor grid, moving conveyor belts, unlit overlays and a translucent
// safety shell. Colours are computed linear and written sRGB-encoded
// (`encode`): the target is plain `Rgba8Unorm`, so blending and the MSAA
// resolve happen on encoded values, as on most displays' pipelines, and
// llvmpipe converts nothing per sample.

struct Globals {
    view_proj: mat4x4<f32>,
    light_view_proj: mat4x4<f32>,
    // xyz: camera position (world, m)
    camera_pos: vec4<f32>,
    // xyz: unit direction towards the key light; w: 1 when shadows are on
    light_dir: vec4<f32>,
    // rgb: key light radiance; w: shadow-map texel size in uv
    key_color: vec4<f32>,
    // xyz: unit direction towards the fill light; w unused
    fill_dir: vec4<f32>,
    fill_color: vec4<f32>,
    ambient_sky: vec4<f32>,
    ambient_ground: vec4<f32>,
};

@group(0) @binding(0) var<uniform> globals: Globals;
@group(0) @binding(1) var shadow_map: texture_depth_2d;
@group(0) @binding(2) var shadow_sampler: sampler_comparison;

struct VertexIn {
    @location(0) position: vec3<f32>,
    @location(1) normal: vec3<f32>,
};

struct InstanceIn {
    @location(2) m0: vec4<f32>,
    @location(3) m1: vec4<f32>,
    @location(4) m2: vec4<f32>,
    @location(5) m3: vec4<f32>,
    @location(6) n0: vec4<f32>,
    @location(7) n1: vec4<f32>,
    @location(8) n2: vec4<f32>,
    @location(9) color: vec4<f32>,
    // x: kind (`Material::raw`), which picks the fragment entry point on
    // the CPU side and is not read here; y, z, w: per kind
    @location(10) material: vec4<f32>,
};

struct VertexOut {
    // Invariant: fixed surfaces are drawn again over their own depth (test
    // `Equal`) by another pipeline, which needs bit-identical positions.
    @invariant @builtin(position) clip: vec4<f32>,
    @location(0) world_pos: vec3<f32>,
    @location(1) normal: vec3<f32>,
    @location(2) color: vec4<f32>,
    @location(3) material: vec4<f32>,
    @location(4) local_pos: vec3<f32>,
};

@vertex
fn vs_main(v: VertexIn, i: InstanceIn) -> VertexOut {
    return place(v, i);
}

// A vertex of an instance in the world and on screen (shared by the vertex
// stages; an entry point cannot be called).
fn place(v: VertexIn, i: InstanceIn) -> VertexOut {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    let normal_matrix = mat3x3<f32>(i.n0.xyz, i.n1.xyz, i.n2.xyz);
    let world = model * vec4<f32>(v.position, 1.0);
    var out: VertexOut;
    out.clip = globals.view_proj * world;
    out.world_pos = world.xyz;
    out.normal = normalize(normal_matrix * v.normal);
    out.color = i.color;
    out.material = i.material;
    out.local_pos = v.position;
    return out;
}

@vertex
fn vs_shadow(v: VertexIn, i: InstanceIn) -> @builtin(position) vec4<f32> {
    let model = mat4x4<f32>(i.m0, i.m1, i.m2, i.m3);
    return globals.light_view_proj * model * vec4<f32>(v.position, 1.0);
}

// Linear → sRGB transfer function (IEC 61966-2-1), per channel: the
// linear toe exactly, the power segment by I. Taylor's fit in square roots
// (within 0.25 of an 8-bit step of 1.055 x^(1/2.4) − 0.055; a software
// rasteriser's pow is a log and an exp per channel and pixel).
fn encode(c: vec3<f32>) -> vec3<f32> {
    let x = clamp(c, vec3<f32>(0.0), vec3<f32>(1.0));
    let s1 = sqrt(x);
    let s2 = sqrt(s1);
    let s3 = sqrt(s2);
    let curve = clamp(0.662002687 * s1 + 0.684122060 * s2 - 0.323583601 * s3 - 0.0225411470 * x, vec3<f32>(0.0), vec3<f32>(1.0));
    return select(curve, x * 12.92, x <= vec3<f32>(0.0031308));
}

// Fraction of the key light reaching `p` (1 = lit), 3x3 PCF.
fn shadow_factor(p: vec3<f32>, n: vec3<f32>) -> f32 {
    if (globals.light_dir.w < 0.5) {
        return 1.0;
    }
    // Normal offset against acne on surfaces facing away from the light.
    let offset = p + n * 0.01;
    let lp = globals.light_view_proj * vec4<f32>(offset, 1.0);
    let ndc = lp.xyz / lp.w;
    let uv = vec2<f32>(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
    if (uv.x < 0.0 || uv.x > 1.0 || uv.y < 0.0 || uv.y > 1.0 || ndc.z > 1.0) {
        return 1.0;
    }
    // Four bilinear comparison taps (each one is a 2x2 PCF in hardware):
    // a soft 3x3-texel footprint for a quarter of the cost of nine taps.
    let texel = globals.key_color.w;
    let z = ndc.z - 0.0015;
    var sum = 0.0;
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-0.5, -0.5) * texel, z);
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(0.5, -0.5) * texel, z);
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(-0.5, 0.5) * texel, z);
    sum = sum + textureSampleCompareLevel(shadow_map, shadow_sampler, uv + vec2<f32>(0.5, 0.5) * texel, z);
    return sum * 0.25;
}

// Blinn-Phong lobe max(n·h, 0)^e for the two exponents in use, by
// repeated squaring: `glossy` gives e = 24, otherwise e = 8.
fn lobe(n_dot_h: f32, glossy: bool) -> f32 {
    let x2 = max(n_dot_h, 0.0) * max(n_dot_h, 0.0);
    let x8 = x2 * x2 * x2 * x2;
    return select(x8, x8 * x8 * x8, glossy);
}

// `front`: the fragment's triangle faces the camera. A back face (drawn
// only by the two-sided pipeline, for open meshes) is lit from the side the
// camera sees. A front face keeps its interpolated normal even where, near
// a silhouette, it turns slightly away from the camera: flipping it there
// would light the fragment from inside.
fn shade(base: vec3<f32>, p: vec3<f32>, n_in: vec3<f32>, front: bool, glossy: bool, specular: f32) -> vec3<f32> {
    let v = normalize(globals.camera_pos.xyz - p);
    let n = select(-n_in, n_in, front);
    let l = globals.light_dir.xyz;
    let h = normalize(l + v);
    let n_dot_l = dot(n, l);
    // Surfaces facing away from the key light get none of it: the shadow
    // map is only looked up where it matters.
    var lit = 0.0;
    if (n_dot_l > 0.0) {
        lit = shadow_factor(p, n);
    }
    let key = max(n_dot_l, 0.0) * lit;
    let spec = lobe(dot(n, h), glossy) * specular * lit;
    let fill = max(dot(n, globals.fill_dir.xyz), 0.0);
    let ambient = mix(globals.ambient_ground.rgb, globals.ambient_sky.rgb, n.z * 0.5 + 0.5);
    return base * (ambient + globals.key_color.rgb * key + globals.fill_color.rgb * fill)
        + globals.key_color.rgb * spec;
}

// Anti-aliased grid line intensity for coordinate `x` with spacing `s`.
fn grid_line(x: vec2<f32>, s: f32, width: f32) -> f32 {
    let c = x / s;
    let d = abs(fract(c - 0.5) - 0.5) / max(fwidth(c), vec2<f32>(1e-5));
    return 1.0 - clamp(min(d.x, d.y) - width + 0.5, 0.0, 1.0);
}

// The opaque surfaces, one entry point per material (`Shading` in
// render/scene.rs): a software rasteriser runs every branch of a shader
// under a mask, so a kind chosen per pixel would cost every surface the
// floor's grid and the belts' ribs. The per-kind parameters are in the
// instance's `material` (y, z).

// Lit and shadowed.
@fragment
fn fs_lit(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(shade(in.color.rgb, in.world_pos, in.normal, front, true, 0.25)), 1.0);
}

// Conveyor belt: ribs across the local X axis (y: ribs per unit), moving
// with the belt (z: travel in ribs).
@fragment
fn fs_belt(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let rib = fract(in.local_pos.x * in.material.y - in.material.z);
    let groove = smoothstep(0.0, 0.08, rib) * (1.0 - smoothstep(0.72, 0.8, rib));
    let base = in.color.rgb * (0.55 + 0.45 * groove);
    return vec4<f32>(encode(shade(base, in.world_pos, in.normal, front, true, 0.25)), 1.0);
}

// Floor: minor (y, m) and major (z, m) grid lines, fading with distance.
@fragment
fn fs_floor(in: VertexOut, @builtin(front_facing) front: bool) -> @location(0) vec4<f32> {
    let xy = in.world_pos.xy;
    let minor = grid_line(xy, in.material.y, 0.8);
    let major = grid_line(xy, in.material.z, 1.3);
    let dist = length(globals.camera_pos.xyz - in.world_pos);
    let fade = clamp(1.6 - dist / 12.0, 0.0, 1.0);
    let base = mix(in.color.rgb, in.color.rgb * 0.62, max(minor * 0.35, major * 0.8) * fade);
    return vec4<f32>(encode(shade(base, in.world_pos, in.normal, front, false, 0.05)), 1.0);
}

// Unlit overlays.
@fragment
fn fs_unlit(in: VertexOut) -> @location(0) vec4<f32> {
    return vec4<f32>(encode(in.color.rgb), 1.0);
}

// Translucent shell (the d0 envelope): brighter at grazing angles so the
// outline reads, faint where it faces the camera. Premultiplied, and worked
// out per vertex: the envelope is smooth and finely tessellated, and each
// fragment of the ~third of a frame it covers then only interpolates one
// colour (the fragment stage is what a software rasteriser pays for).
struct ShellOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) color: vec4<f32>,
};

@vertex
fn vs_shell(v: VertexIn, i: InstanceIn) -> ShellOut {
    let p = place(v, i);
    let view = normalize(globals.camera_pos.xyz - p.world_pos);
    let facing = abs(dot(p.normal, view));
    let rim = (1.0 - facing) * (1.0 - facing) * (1.0 - facing);
    let alpha = i.color.a * (0.25 + 1.75 * rim);
    return ShellOut(p.clip, vec4<f32>(encode(i.color.rgb) * alpha, alpha));
}

// The shell in the multisampled pass, depth tested there.
@fragment
fn fs_shell(in: ShellOut) -> @location(0) vec4<f32> {
    return in.color;
}

// The multisampled pass's depth, for the shell drawn over the resolved
// image (group 1 of that pipeline only).
@group(1) @binding(0) var scene_depth: texture_depth_multisampled_2d;

// The shell over the resolved image, single-sample: blended over the share
// of the pixel's four samples whose scene depth is behind it (test `Less`,
// as in the multisampled pass), so what stands in front of it hides it
// sample by sample.
@fragment
fn fs_shell_over(in: ShellOut) -> @location(0) vec4<f32> {
    let c = vec2<i32>(in.clip.xy);
    let z = in.clip.z;
    let seen = select(0.0, 0.25, z < textureLoad(scene_depth, c, 0))
        + select(0.0, 0.25, z < textureLoad(scene_depth, c, 1))
        + select(0.0, 0.25, z < textureLoad(scene_depth, c, 2))
        + select(0.0, 0.25, z < textureLoad(scene_depth, c, 3));
    return in.color * seen;
}

// The single-sample pass's depth, for the shell over an FXAA-resolved image
// (bindings 1 and 2: a pipeline reads these or `scene_depth`, never both),
// compared by a sampler (`Less`, nearest, at the pixel's centre, which is
// its texel): GLSL reads a depth texture by no `textureLoad`.
@group(1) @binding(1) var scene_depth_1: texture_depth_2d;
@group(1) @binding(2) var behind: sampler_comparison;

// As fs_shell_over, for a single-sample pass: blended where the scene's
// depth is behind it.
@fragment
fn fs_shell_over_1(in: ShellOut) -> @location(0) vec4<f32> {
    let uv = in.clip.xy / vec2<f32>(textureDimensions(scene_depth_1));
    return in.color * textureSampleCompareLevel(scene_depth_1, behind, uv, in.clip.z);
}
