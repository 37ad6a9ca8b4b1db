// The scene around the model (after common.wgsl): the background gradient (a full-screen
// triangle), the ground disc, and the contact shadow (the model's triangles flattened onto the
// ground along u.shadow_dir, darkest where the model touches the ground; the stencil lets each
// pixel darken once).

struct BgOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) t: f32,
};

@vertex
fn vs_bg(@builtin(vertex_index) i: u32) -> BgOut {
    let x = f32(i32(i & 1u) * 4 - 1);
    let y = f32(i32(i >> 1u) * 4 - 1);
    var o: BgOut;
    o.clip = vec4<f32>(x, y, 1.0, 1.0);
    o.t = 0.5 + 0.5 * y;
    return o;
}

@fragment
fn fs_bg(v: BgOut) -> @location(0) vec4<f32> {
    let t = clamp(v.t, 0.0, 1.0);
    return vec4<f32>(to_target(mix(u.bg_bottom.rgb, u.bg_top.rgb, t * t * (3.0 - 2.0 * t))), 1.0);
}

struct GroundOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) world: vec3<f32>,
    @location(1) height: f32,
};

/// How much of the ground shows at `p` (fades out towards the disc's rim).
fn ground_fade(p: vec3<f32>) -> f32 {
    let d = length(p.xy - u.ground_plane.yz);
    return 1.0 - smoothstep(u.ground_size.y, u.ground_size.x, d);
}

@vertex
fn vs_ground(@builtin(vertex_index) i: u32) -> GroundOut {
    var corners = array<vec2<f32>, 6>(vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, -1.0), vec2<f32>(1.0, 1.0),
        vec2<f32>(-1.0, -1.0), vec2<f32>(1.0, 1.0), vec2<f32>(-1.0, 1.0));
    let c = corners[i];
    let p = vec3<f32>(u.ground_plane.yz + c * u.ground_size.x, u.ground_plane.x);
    var o: GroundOut;
    o.clip = u.view_proj * vec4<f32>(p, 1.0);
    o.world = p;
    o.height = 0.0;
    return o;
}

@fragment
fn fs_ground(v: GroundOut) -> @location(0) vec4<f32> {
    if (u.eye.z < u.ground_plane.x) { discard; }
    let view = normalize(u.eye.xyz - v.world);
    let c = lit(srgb_to_linear(vec3<f32>(0.95, 0.95, 0.93)), vec3<f32>(0.0, 0.0, 1.0), view);
    return vec4<f32>(to_target(c), ground_fade(v.world));
}

@vertex
fn vs_shadow(@location(0) pos: vec3<f32>) -> GroundOut {
    let d = u.shadow_dir.xyz;
    let h = max(pos.z - u.ground_plane.x, 0.0);
    let p = vec3<f32>(pos.xy + d.xy * (h / max(-d.z, 1e-3)), u.ground_plane.x);
    var o: GroundOut;
    o.clip = u.view_proj * vec4<f32>(p, 1.0);
    o.world = p;
    o.height = h;
    return o;
}

@fragment
fn fs_shadow(v: GroundOut) -> @location(0) vec4<f32> {
    if (u.eye.z < u.ground_plane.x) { discard; }
    let a = u.ground_size.w * exp(-v.height / max(u.ground_size.z, 1e-6)) * ground_fade(v.world);
    return vec4<f32>(0.0, 0.0, 0.0, a);
}
