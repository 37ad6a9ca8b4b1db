// Seams and axes as 1-pixel lines (after common.wgsl), in their vertex colour (display sRGB):
// dark for seams, their own colour for sharp seams. Each vertex moves a fraction u.eye.w of
// its distance towards the eye: the same pixel, nearer in depth, so the panels the lines lie on
// never hide them (no z-fighting) at any zoom.

struct VIn {
    @location(0) pos: vec3<f32>,
    @location(1) col: vec4<f32>,
};

struct VOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) col: vec4<f32>,
};

@vertex
fn vs_main(v: VIn) -> VOut {
    var o: VOut;
    let lifted = v.pos + (u.eye.xyz - v.pos) * u.eye.w;
    o.clip = u.view_proj * vec4<f32>(lifted, 1.0);
    o.col = v.col;
    return o;
}

@fragment
fn fs_main(v: VOut) -> @location(0) vec4<f32> {
    return vec4<f32>(to_target(srgb_to_linear(v.col.rgb)), v.col.a);
}
