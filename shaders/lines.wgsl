// Seams as lines (sharp seams highlighted by their vertex colour), lifted a little towards the
// camera in depth so they are not hidden by the panels they lie on.

struct Uniforms {
    view_proj: mat4x4<f32>,
    eye: vec4<f32>,
    light: vec4<f32>,
    p0: vec4<f32>,
    p1: vec4<f32>,       // .w = depth lift in NDC units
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
    var c = u.view_proj * vec4<f32>(v.pos, 1.0);
    c.z = c.z - u.p1.w * c.w;
    o.clip = c;
    o.col = v.col;
    return o;
}

@fragment
fn fs_main(v: VOut) -> @location(0) vec4<f32> {
    var c = v.col.rgb;
    if (u.p1.z > 0.5) { c = pow(c, vec3<f32>(2.2)); }
    return vec4<f32>(c, v.col.a);
}
