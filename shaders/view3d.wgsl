// The 3-D view's surfaces (`render::view3d`), rasterized offscreen by wgpu's render pipeline.
// Rust twin: `view3d::rasterize` (the CPU rasterizer) — the same orthographic camera
// (`Camera::project`), the same shading (`shade`), the same two layers: the opaque surface's
// colour and depth, and the sum and count of the translucent fragments in front of it.

struct View {
    right: vec4<f32>,
    up: vec4<f32>,
    toward: vec4<f32>,
    centre: vec4<f32>,
    light: vec4<f32>,
    // The surface's colour (rgb, 0..1).
    base: vec4<f32>,
    // x: pixels per metre, y, z: the image point of the centre (pixels of the target).
    map: vec4<f32>,
    // x, y: the target's size in pixels; z, w: the least and the largest depth (m; the largest
    // is the nearest, at clip depth 0).
    screen: vec4<f32>,
}

@group(0) @binding(0) var<uniform> v: View;

struct VOut {
    @builtin(position) pos: vec4<f32>,
    @location(0) normal: vec3<f32>,
    // Towards the viewer, m: larger is nearer (as `Camera::project`'s depth).
    @location(1) depth: f32,
}

// Twin of `Camera::project`.
@vertex
fn vs(@location(0) p: vec3<f32>, @location(1) n: vec3<f32>) -> VOut {
    let d = p - v.centre.xyz;
    let px = v.map.y + dot(d, v.right.xyz) * v.map.x;
    let py = v.map.z - dot(d, v.up.xyz) * v.map.x;
    let t = dot(d, v.toward.xyz);
    var o: VOut;
    o.pos = vec4<f32>(
        px / v.screen.x * 2.0 - 1.0,
        1.0 - py / v.screen.y * 2.0,
        (v.screen.w - t) / (v.screen.w - v.screen.z),
        1.0,
    );
    o.normal = n;
    o.depth = t;
    return o;
}

// Twin of `shade`: Lambert, both faces lit.
fn shade(n: vec3<f32>) -> vec3<f32> {
    let len = length(n);
    var u = vec3<f32>(0.0, 0.0, -1.0);
    if len > 0.0 {
        u = n / len;
    }
    let l = abs(dot(u, v.light.xyz));
    return min(v.base.rgb * (0.38 + 0.62 * l), vec3<f32>(1.0));
}

// The opaque surface: its shade, and its depth in alpha.
@fragment
fn fs_solid(i: VOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(i.normal), i.depth);
}

// A translucent fragment in front of the opaque surface: its shade, counted once (blended by
// addition).
@fragment
fn fs_glass(i: VOut) -> @location(0) vec4<f32> {
    return vec4<f32>(shade(i.normal), 1.0);
}
