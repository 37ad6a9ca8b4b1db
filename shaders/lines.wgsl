// Seams as lines (sharp seams highlighted by their vertex colour), moved a little towards the
// camera (u.p1.w model units) so the panels they lie on do not hide them.

struct Uniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    p0: vec4<f32>,
    p1: vec4<f32>,       // .z = 1 if the target is sRGB, .w = lift towards the camera (model units)
};

@group(0) @binding(0) var<uniform> u: Uniforms;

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
    let lifted = v.pos + normalize(u.eye.xyz - v.pos) * u.p1.w;
    o.clip = u.view_proj * vec4<f32>(lifted, 1.0);
    o.col = v.col;
    return o;
}

@fragment
fn fs_main(v: VOut) -> @location(0) vec4<f32> {
    var c = v.col.rgb;
    if (u.p1.z > 0.5) { c = pow(c, vec3<f32>(2.2)); }
    return vec4<f32>(c, v.col.a);
}
