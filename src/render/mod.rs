//! The wgpu renderer of the page (wasm32 + feature `viewer`): WebGPU when the browser gives an
//! adapter, WebGL2 otherwise, from one build. Draws a background gradient, an optional ground
//! disc with the model's contact shadow, the panels (lit colour modes in a material, heat maps,
//! reflection lines), the seams as lines (sharp ones in their colour) and the reference surface
//! as a translucent ghost, with 4× MSAA where the [`tier::Tier`] allows it; orbit camera, CPU
//! ray picking, and offscreen images for the PNG export ([`image`]). `web::viewer` is its JS
//! face.

pub mod camera;
mod image;
mod pipelines;
pub mod scene;
pub mod tier;

use glam::Vec3;
use wgpu::util::DeviceExt;

pub use camera::Camera;
use pipelines::{Pipelines, DEPTH_FORMAT, UNIFORM_BYTES};
pub use scene::{Lighting, Material};
use tier::Tier;

/// Colour mode of the panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The per-vertex colour set by [`Renderer::set_panel_colors`], as the albedo.
    Colour = 0,
    /// Heat map of the per-vertex scalar set by [`Renderer::set_scalar`].
    Heat = 1,
    /// Reflection lines (zebra stripes).
    Zebra = 2,
}

/// What to draw and how.
#[derive(Debug, Clone, Copy)]
pub struct ViewState {
    pub mode: Mode,
    pub range: (f32, f32),
    pub selected: i32,
    pub ghost: bool,
    pub seams: bool,
    /// The cylinder and cone panels' axes (the seed's Fig. 9).
    pub axes: bool,
    /// Reflection lines across the model.
    pub zebra_stripes: f32,
    pub material: Material,
    /// The ground disc and the contact shadow.
    pub ground: bool,
}

struct PanelBuffers {
    pos: wgpu::Buffer,
    nrm: wgpu::Buffer,
    col: wgpu::Buffer,
    scalar: wgpu::Buffer,
    panel: wgpu::Buffer,
    idx: wgpu::Buffer,
    count: u32,
}

struct GhostBuffers {
    pos: wgpu::Buffer,
    nrm: wgpu::Buffer,
    idx: wgpu::Buffer,
    count: u32,
}

/// CPU copies for picking, recolouring per panel, framing and the reflection-line range.
#[derive(Default)]
struct CpuMesh {
    positions: Vec<f32>,
    normals: Vec<f32>,
    indices: Vec<u32>,
    tri_panel: Vec<u32>,
    vertex_panel: Vec<u32>,
    surface_positions: Vec<f32>,
    surface_normals: Vec<f32>,
}

fn bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: only used with f32 and u32 slices, which have no padding and any bit pattern is a byte.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const u8, std::mem::size_of_val(v)) }
}

/// The attachments a frame draws into besides the final colour texture: the multisampled
/// colour (None at one sample) and the depth-stencil, at one size.
struct Targets {
    msaa: Option<wgpu::TextureView>,
    depth: wgpu::TextureView,
}

impl Targets {
    fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32, w: u32, h: u32) -> Targets {
        let tex = |label, format, sample_count| {
            device
                .create_texture(&wgpu::TextureDescriptor {
                    label: Some(label),
                    size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
                    mip_level_count: 1,
                    sample_count,
                    dimension: wgpu::TextureDimension::D2,
                    format,
                    usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
                    view_formats: &[],
                })
                .create_view(&Default::default())
        };
        Targets { msaa: (samples > 1).then(|| tex("msaa colour", format, samples)), depth: tex("depth", DEPTH_FORMAT, samples) }
    }
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    pub tier: Tier,
    srgb: bool,
    targets: Targets,
    uniforms: wgpu::Buffer,
    bind: wgpu::BindGroup,
    pipes: Pipelines,
    panels: Option<PanelBuffers>,
    ghost: Option<GhostBuffers>,
    lines: Option<(wgpu::Buffer, u32)>,
    axes: Option<(wgpu::Buffer, u32)>,
    cpu: CpuMesh,
    pub camera: Camera,
    pub view: ViewState,
    /// Frames presented so far.
    pub frames: u32,
    image: Option<image::Pending>,
}

impl Renderer {
    /// Creates the renderer on `canvas`. `force_webgl2` skips WebGPU. WebGPU support is decided
    /// before the surface exists (a canvas holds one context type).
    pub async fn new(canvas: web_sys::HtmlCanvasElement, force_webgl2: bool) -> Result<Renderer, String> {
        let webgpu = !force_webgl2 && wgpu::util::is_browser_webgpu_supported().await;
        let mut desc = wgpu::InstanceDescriptor::new_without_display_handle();
        desc.backends = if webgpu { wgpu::Backends::BROWSER_WEBGPU } else { wgpu::Backends::GL };
        let instance = wgpu::Instance::new(desc);
        let (w, h) = (canvas.width().max(1), canvas.height().max(1));
        let surface = instance
            .create_surface(wgpu::SurfaceTarget::Canvas(canvas))
            .map_err(|e| format!("cannot create a {} surface: {e}", if webgpu { "WebGPU" } else { "WebGL2" }))?;
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                force_fallback_adapter: false,
                compatible_surface: Some(&surface),
                apply_limit_buckets: false,
            })
            .await
            .map_err(|e| format!("no graphics adapter: {e}"))?;
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let max_dim = limits.max_texture_dimension_2d;
        let caps = surface.get_capabilities(&adapter);
        let format = caps.formats.iter().copied().find(|f| !f.is_srgb()).or(caps.formats.first().copied())
            .ok_or("the surface offers no format")?;
        let tier = Tier::new(&adapter, format, max_dim);
        let backend = tier.backend;
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("paneling"),
                required_features: wgpu::Features::empty(),
                required_limits: limits,
                ..Default::default()
            })
            .await
            .map_err(|e| format!("cannot open the {backend} device: {e}"))?;
        // wgpu's default handler panics; a rendering glitch must not take the page down.
        device.on_uncaptured_error(std::sync::Arc::new(|e: wgpu::Error| {
            web_sys::console::error_1(&format!("wgpu: {e}").into());
        }));
        let mut config = surface.get_default_config(&adapter, w.min(max_dim), h.min(max_dim)).ok_or("the surface is not supported")?;
        config.format = format;
        if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
            config.alpha_mode = wgpu::CompositeAlphaMode::Opaque;
        }
        surface.configure(&device, &config);
        let samples = tier.samples(4);
        let pipes = Pipelines::new(&device, format, samples);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: UNIFORM_BYTES,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = bind_group(&device, &pipes, &uniforms);
        let targets = Targets::new(&device, format, samples, config.width, config.height);
        let mut camera = Camera::default();
        camera.aspect = config.width as f32 / config.height as f32;
        Ok(Renderer {
            device, queue, surface, tier, srgb: format.is_srgb(), targets, uniforms, bind, pipes,
            panels: None, ghost: None, lines: None, axes: None, cpu: CpuMesh::default(), camera,
            view: ViewState {
                mode: Mode::Colour, range: (0.0, 1.0), selected: -1, ghost: false, seams: true, axes: false,
                zebra_stripes: 20.0, material: Material::Matte, ground: false,
            },
            frames: 0, config, image: None,
        })
    }

    /// The backend: `"webgpu"` or `"webgl2"`.
    pub fn backend(&self) -> &'static str {
        self.tier.backend
    }

    /// Samples per pixel the frames are drawn with.
    pub fn samples(&self) -> u32 {
        self.pipes.samples
    }

    /// Draws with 4× MSAA (`samples` ≥ 4, where the tier allows it) or one sample.
    pub fn set_samples(&mut self, samples: u32) {
        let s = self.tier.samples(samples);
        if s == self.pipes.samples {
            return;
        }
        self.pipes = Pipelines::new(&self.device, self.config.format, s);
        self.bind = bind_group(&self.device, &self.pipes, &self.uniforms);
        self.targets = Targets::new(&self.device, self.config.format, s, self.config.width, self.config.height);
    }

    /// Resizes the drawing buffer (device pixels).
    pub fn resize(&mut self, w: u32, h: u32) {
        let max = self.tier.max_dim;
        let (w, h) = (w.clamp(1, max), h.clamp(1, max));
        if (w, h) == (self.config.width, self.config.height) {
            return;
        }
        self.config.width = w;
        self.config.height = h;
        self.surface.configure(&self.device, &self.config);
        self.targets = Targets::new(&self.device, self.config.format, self.pipes.samples, w, h);
        self.camera.aspect = w as f32 / h as f32;
    }

    pub fn size(&self) -> (u32, u32) {
        (self.config.width, self.config.height)
    }

    fn buf(&self, label: &str, contents: &[u8], usage: wgpu::BufferUsages) -> wgpu::Buffer {
        self.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents, usage })
    }

    /// Uploads the panel meshes and seam lines (positions relative to the model centre).
    #[allow(clippy::too_many_arguments)]
    pub fn set_panels(&mut self, positions: &[f32], normals: &[f32], indices: &[u32], tri_panel: &[u32],
        seam_lines: &[f32], seam_sharp: &[u8]) {
        let nv = positions.len() / 3;
        let mut vertex_panel = vec![0u32; nv];
        for (t, tri) in indices.chunks_exact(3).enumerate() {
            for &i in tri {
                if let Some(v) = vertex_panel.get_mut(i as usize) {
                    *v = tri_panel.get(t).copied().unwrap_or(0);
                }
            }
        }
        let v = wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST;
        self.panels = (nv > 0 && !indices.is_empty()).then(|| {
            let panel_f: Vec<f32> = vertex_panel.iter().map(|&p| p as f32).collect();
            PanelBuffers {
                pos: self.buf("pos", bytes(positions), v),
                nrm: self.buf("nrm", bytes(normals), v),
                col: self.buf("col", bytes(&vec![0.7f32; nv * 4]), v),
                scalar: self.buf("scalar", bytes(&vec![0f32; nv]), v),
                panel: self.buf("panel", bytes(&panel_f), v),
                idx: self.buf("idx", bytes(indices), wgpu::BufferUsages::INDEX),
                count: indices.len() as u32,
            }
        });
        let mut lv: Vec<f32> = Vec::with_capacity(seam_lines.len() / 3 * 7);
        for (k, p) in seam_lines.chunks_exact(3).enumerate() {
            let sharp = seam_sharp.get(k / 2).copied().unwrap_or(0) != 0;
            // Display (sRGB) values: dark seams, sharp seams in their orange-red.
            let c: [f32; 4] = if sharp { [0.95, 0.25, 0.1, 1.0] } else { [0.1, 0.1, 0.12, 0.8] };
            lv.extend_from_slice(p);
            lv.extend_from_slice(&c);
        }
        self.lines = (!lv.is_empty()).then(|| (self.buf("lines", bytes(&lv), wgpu::BufferUsages::VERTEX), (lv.len() / 7) as u32));
        let (surface_positions, surface_normals) = (std::mem::take(&mut self.cpu.surface_positions), std::mem::take(&mut self.cpu.surface_normals));
        self.cpu = CpuMesh {
            positions: positions.to_vec(), normals: normals.to_vec(), indices: indices.to_vec(), tri_panel: tri_panel.to_vec(),
            vertex_panel, surface_positions, surface_normals,
        };
        self.view.selected = -1;
    }

    /// Uploads the panels' axis segments (two xyz points each, relative to the model centre),
    /// drawn in magenta when [`ViewState::axes`] is on.
    pub fn set_axes(&mut self, axis_lines: &[f32]) {
        const MAGENTA: [f32; 4] = [0.85, 0.1, 0.85, 1.0];
        let lv: Vec<f32> = axis_lines.chunks_exact(3).flat_map(|p| p.iter().chain(&MAGENTA).copied()).collect();
        self.axes = (!lv.is_empty()).then(|| (self.buf("axes", bytes(&lv), wgpu::BufferUsages::VERTEX), (lv.len() / 7) as u32));
    }

    /// Uploads the reference surface (the ghost).
    pub fn set_surface(&mut self, positions: &[f32], normals: &[f32], indices: &[u32]) {
        let v = wgpu::BufferUsages::VERTEX;
        self.ghost = (!positions.is_empty() && !indices.is_empty()).then(|| GhostBuffers {
            pos: self.buf("ghost pos", bytes(positions), v),
            nrm: self.buf("ghost nrm", bytes(normals), v),
            idx: self.buf("ghost idx", bytes(indices), wgpu::BufferUsages::INDEX),
            count: indices.len() as u32,
        });
        self.cpu.surface_positions = positions.to_vec();
        self.cpu.surface_normals = normals.to_vec();
    }

    /// Sets each vertex's colour from its panel's RGBA (`rgba.len() = 4 × panels`).
    pub fn set_panel_colors(&mut self, rgba: &[f32]) {
        let Some(p) = &self.panels else { return };
        let mut c = Vec::with_capacity(self.cpu.vertex_panel.len() * 4);
        for &pid in &self.cpu.vertex_panel {
            let k = pid as usize * 4;
            c.extend_from_slice(rgba.get(k..k + 4).unwrap_or(&[0.6, 0.6, 0.6, 1.0]));
        }
        self.queue.write_buffer(&p.col, 0, bytes(&c));
    }

    /// Sets the per-vertex scalar of the heat map and its colour range.
    pub fn set_scalar(&mut self, values: &[f32], min: f32, max: f32) {
        self.view.range = (min, max);
        let Some(p) = &self.panels else { return };
        if values.len() == self.cpu.vertex_panel.len() {
            self.queue.write_buffer(&p.scalar, 0, bytes(values));
        }
    }

    /// The panel under pixel (x, y) of the drawing buffer, if any.
    pub fn pick(&self, x: f32, y: f32) -> Option<u32> {
        let (w, h) = self.size();
        let (o, d) = self.camera.ray(x, y, w as f32, h as f32);
        camera::pick(&self.cpu.positions, &self.cpu.indices, o, d).and_then(|(t, _)| self.cpu.tri_panel.get(t).copied())
    }

    /// The drawn model's vertices and normals: the panels, or the reference surface alone.
    fn model(&self) -> (&[f32], &[f32]) {
        if self.panels.is_some() { (&self.cpu.positions, &self.cpu.normals) } else { (&self.cpu.surface_positions, &self.cpu.surface_normals) }
    }

    /// Up to ~4000 of the model's vertices, for framing.
    fn sample_points(&self) -> Vec<Vec3> {
        let p = self.model().0;
        let n = p.len() / 3;
        (0..n).step_by((n / 4000).max(1)).map(|i| Vec3::from_slice(&p[3 * i..3 * i + 3])).collect()
    }

    /// The model's bounding box (the origin when there is none).
    fn bounds(&self) -> (Vec3, Vec3) {
        let (lo, hi) = self.model().0.chunks_exact(3).fold((Vec3::MAX, Vec3::MIN), |(l, h), p| {
            let v = Vec3::from_slice(p);
            (l.min(v), h.max(v))
        });
        if lo.x > hi.x { (Vec3::ZERO, Vec3::ZERO) } else { (lo, hi) }
    }

    /// Fits the camera to the model (inside a sphere of `radius` around the centre), keeping
    /// the view direction: its projection spans 80% of the canvas.
    pub fn fit(&mut self, radius: f32) {
        let pts = self.sample_points();
        self.camera.fit_points(&pts, radius, 0.8);
    }

    /// The opening view of a new model: three-quarter from a little above eye height, fitted.
    pub fn home(&mut self, radius: f32) {
        let n = self.model().1;
        let mean = n.chunks_exact(3).fold(Vec3::ZERO, |s, v| s + Vec3::from_slice(v)) / (n.len() / 3).max(1) as f32;
        self.camera.three_quarter(mean);
        self.fit(radius);
    }

    /// The lights of the current frame.
    pub fn lighting(&self) -> Lighting {
        Lighting::for_camera(&self.camera)
    }

    /// The uniform block for the camera `cam` (the frame's, or an image's of another aspect).
    fn write_uniforms(&self, cam: &Camera, transparent: bool) {
        let v = &self.view;
        let mut zebra = (1.0, 0.0);
        if v.mode == Mode::Zebra {
            let (b, c) = scene::zebra_frame(cam);
            let (p, n) = self.model();
            if let Some((lo, hi)) = scene::zebra_range(p, n, cam.eye(), b, c) {
                let per_rad = v.zebra_stripes.max(1.0) / (hi - lo).max(1e-3);
                zebra = (per_rad, lo + 0.5 / per_rad);
            }
        }
        let frame = scene::Frame {
            mode: v.mode as u32 as f32,
            range: v.range,
            selected: v.selected as f32,
            ghost_alpha: if self.panels.is_some() { 0.22 } else { 0.95 },
            srgb_target: self.srgb,
            material: v.material,
            zebra,
            ground: v.ground.then(|| {
                let (lo, hi) = self.bounds();
                scene::Ground::under(lo, hi)
            }),
            transparent,
        };
        self.queue.write_buffer(&self.uniforms, 0, bytes(&scene::uniforms(cam, &frame)));
    }

    /// Records the scene into `view` (through the multisampled `targets` when they have one).
    fn encode(&self, enc: &mut wgpu::CommandEncoder, view: &wgpu::TextureView, targets: &Targets, transparent: bool) {
        let (attach, resolve) = match &targets.msaa {
            Some(m) => (m, Some(view)),
            None => (view, None),
        };
        let store = if resolve.is_some() { wgpu::StoreOp::Discard } else { wgpu::StoreOp::Store };
        let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some("main"),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: attach,
                depth_slice: None,
                resolve_target: resolve,
                ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT), store },
            })],
            depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                view: &targets.depth,
                depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Discard }),
                stencil_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(0), store: wgpu::StoreOp::Discard }),
            }),
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        });
        pass.set_bind_group(0, &self.bind, &[]);
        if !transparent {
            pass.set_pipeline(&self.pipes.background);
            pass.draw(0..3, 0..1);
        }
        if self.view.ground {
            let (ground, shadow) = self.pipes.ground(&self.device);
            pass.set_pipeline(ground);
            pass.draw(0..6, 0..1);
            pass.set_pipeline(shadow);
            pass.set_stencil_reference(0);
            if let Some(p) = &self.panels {
                pass.set_vertex_buffer(0, p.pos.slice(..));
                pass.set_index_buffer(p.idx.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..p.count, 0, 0..1);
            } else if let Some(g) = &self.ghost {
                pass.set_vertex_buffer(0, g.pos.slice(..));
                pass.set_index_buffer(g.idx.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..g.count, 0, 0..1);
            }
        }
        if let Some(p) = &self.panels {
            pass.set_pipeline(&self.pipes.panels);
            for (slot, b) in [&p.pos, &p.nrm, &p.col, &p.scalar, &p.panel].into_iter().enumerate() {
                pass.set_vertex_buffer(slot as u32, b.slice(..));
            }
            pass.set_index_buffer(p.idx.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..p.count, 0, 0..1);
        }
        for (on, lines) in [(self.view.seams, &self.lines), (self.view.axes, &self.axes)] {
            if let (true, Some((b, n))) = (on, lines) {
                pass.set_pipeline(&self.pipes.lines);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.draw(0..*n, 0..1);
            }
        }
        if let (true, Some(g)) = (self.view.ghost || self.panels.is_none(), &self.ghost) {
            pass.set_pipeline(&self.pipes.ghost);
            pass.set_vertex_buffer(0, g.pos.slice(..));
            pass.set_vertex_buffer(1, g.nrm.slice(..));
            pass.set_index_buffer(g.idx.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..g.count, 0, 0..1);
        }
    }

    /// Draws one frame and presents it. Returns false when no frame could be drawn.
    pub fn render(&mut self) -> bool {
        let frame = match self.surface.get_current_texture() {
            wgpu::CurrentSurfaceTexture::Success(t) | wgpu::CurrentSurfaceTexture::Suboptimal(t) => t,
            wgpu::CurrentSurfaceTexture::Outdated | wgpu::CurrentSurfaceTexture::Lost => {
                self.surface.configure(&self.device, &self.config);
                return false;
            }
            _ => return false,
        };
        self.write_uniforms(&self.camera, false);
        let view = frame.texture.create_view(&Default::default());
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        self.encode(&mut enc, &view, &self.targets, false);
        self.queue.submit([enc.finish()]);
        self.queue.present(frame);
        self.frames += 1;
        true
    }
}

fn bind_group(device: &wgpu::Device, pipes: &Pipelines, uniforms: &wgpu::Buffer) -> wgpu::BindGroup {
    device.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("uniforms"),
        layout: &pipes.layout,
        entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
    })
}
