//! The wgpu renderer of the page (wasm32 + feature `viewer`): WebGPU when the browser gives an
//! adapter, WebGL2 otherwise, from one build. Draws the panels (colour modes, heat maps,
//! reflection lines), the seams as lines (sharp ones highlighted) and the reference surface as
//! a translucent ghost; orbit camera and CPU ray picking. `web::viewer` is its JS face.

pub mod camera;
mod pipelines;

use glam::Vec3;
use wgpu::util::DeviceExt;

pub use camera::Camera;
use pipelines::{Pipelines, DEPTH_FORMAT};

/// Colour mode of the panels.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The per-vertex colour set by [`Renderer::set_panel_colors`].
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
    pub zebra_stripes: f32,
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

/// CPU copies for picking and for recolouring per panel.
#[derive(Default)]
struct CpuMesh {
    positions: Vec<f32>,
    indices: Vec<u32>,
    tri_panel: Vec<u32>,
    vertex_panel: Vec<u32>,
}

fn bytes<T: Copy>(v: &[T]) -> &[u8] {
    // SAFETY: only used with f32 and u32 slices, which have no padding and any bit pattern is a byte.
    unsafe { std::slice::from_raw_parts(v.as_ptr() as *const u8, std::mem::size_of_val(v)) }
}

pub struct Renderer {
    device: wgpu::Device,
    queue: wgpu::Queue,
    surface: wgpu::Surface<'static>,
    config: wgpu::SurfaceConfiguration,
    max_dim: u32,
    /// `"webgpu"` or `"webgl2"`.
    pub backend: &'static str,
    srgb: bool,
    depth: wgpu::TextureView,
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
}

fn depth_view(device: &wgpu::Device, w: u32, h: u32) -> wgpu::TextureView {
    device
        .create_texture(&wgpu::TextureDescriptor {
            label: Some("depth"),
            size: wgpu::Extent3d { width: w, height: h, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: DEPTH_FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        })
        .create_view(&Default::default())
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
        let backend = match adapter.get_info().backend {
            wgpu::Backend::BrowserWebGpu => "webgpu",
            _ => "webgl2",
        };
        let limits = wgpu::Limits::downlevel_webgl2_defaults().using_resolution(adapter.limits());
        let max_dim = limits.max_texture_dimension_2d;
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
        let caps = surface.get_capabilities(&adapter);
        let format = caps.formats.iter().copied().find(|f| !f.is_srgb()).or(caps.formats.first().copied())
            .ok_or("the surface offers no format")?;
        let mut config = surface.get_default_config(&adapter, w.min(max_dim), h.min(max_dim)).ok_or("the surface is not supported")?;
        config.format = format;
        if caps.alpha_modes.contains(&wgpu::CompositeAlphaMode::Opaque) {
            config.alpha_mode = wgpu::CompositeAlphaMode::Opaque;
        }
        surface.configure(&device, &config);
        let pipes = Pipelines::new(&device, format);
        let uniforms = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("uniforms"),
            size: 128,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("uniforms"),
            layout: &pipes.layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: uniforms.as_entire_binding() }],
        });
        let depth = depth_view(&device, config.width, config.height);
        let mut camera = Camera::default();
        camera.aspect = config.width as f32 / config.height as f32;
        Ok(Renderer {
            device, queue, surface, max_dim, backend, srgb: format.is_srgb(), depth, uniforms, bind, pipes,
            panels: None, ghost: None, lines: None, axes: None, cpu: CpuMesh::default(), camera,
            view: ViewState { mode: Mode::Colour, range: (0.0, 1.0), selected: -1, ghost: false, seams: true, axes: false, zebra_stripes: 24.0 },
            frames: 0, config,
        })
    }

    /// Resizes the drawing buffer (device pixels).
    pub fn resize(&mut self, w: u32, h: u32) {
        let (w, h) = (w.clamp(1, self.max_dim), h.clamp(1, self.max_dim));
        if (w, h) == (self.config.width, self.config.height) {
            return;
        }
        self.config.width = w;
        self.config.height = h;
        self.surface.configure(&self.device, &self.config);
        self.depth = depth_view(&self.device, w, h);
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
            let c: [f32; 4] = if sharp { [0.95, 0.25, 0.1, 1.0] } else { [0.08, 0.08, 0.1, 0.85] };
            lv.extend_from_slice(p);
            lv.extend_from_slice(&c);
        }
        self.lines = (!lv.is_empty()).then(|| (self.buf("lines", bytes(&lv), wgpu::BufferUsages::VERTEX), (lv.len() / 7) as u32));
        self.cpu = CpuMesh { positions: positions.to_vec(), indices: indices.to_vec(), tri_panel: tri_panel.to_vec(), vertex_panel };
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

    /// Fits the camera to the model (a sphere of `radius` around the centre).
    pub fn fit(&mut self, radius: f32) {
        self.camera.fit(Vec3::ZERO, radius);
    }

    fn write_uniforms(&self) {
        let mut u = [0f32; 32];
        u[..16].copy_from_slice(&self.camera.view_proj().to_cols_array());
        u[16..19].copy_from_slice(&self.camera.eye().to_array());
        let light = (self.camera.eye() - self.camera.target).normalize_or_zero() + Vec3::new(0.3, -0.2, 0.8);
        u[20..23].copy_from_slice(&light.normalize_or_zero().to_array());
        let v = &self.view;
        u[24..28].copy_from_slice(&[v.mode as u32 as f32, v.range.0, v.range.1, v.selected as f32]);
        let ghost_alpha = if self.panels.is_some() { 0.22 } else { 0.95 };
        let lift = 0.004 * self.camera.radius.min(self.camera.distance);
        u[28..32].copy_from_slice(&[v.zebra_stripes, ghost_alpha, self.srgb as u32 as f32, lift]);
        self.queue.write_buffer(&self.uniforms, 0, bytes(&u));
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
        self.write_uniforms();
        let view = frame.texture.create_view(&Default::default());
        let mut enc = self.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("frame") });
        {
            let bg = if self.srgb { 0.86f64.powf(2.2) } else { 0.86 };
            let mut pass = enc.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("main"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations { load: wgpu::LoadOp::Clear(wgpu::Color { r: bg, g: bg, b: bg * 1.02, a: 1.0 }), store: wgpu::StoreOp::Store },
                })],
                depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                    view: &self.depth,
                    depth_ops: Some(wgpu::Operations { load: wgpu::LoadOp::Clear(1.0), store: wgpu::StoreOp::Store }),
                    stencil_ops: None,
                }),
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_bind_group(0, &self.bind, &[]);
            if let Some(p) = &self.panels {
                pass.set_pipeline(&self.pipes.panels);
                for (slot, b) in [&p.pos, &p.nrm, &p.col, &p.scalar, &p.panel].into_iter().enumerate() {
                    pass.set_vertex_buffer(slot as u32, b.slice(..));
                }
                pass.set_index_buffer(p.idx.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..p.count, 0, 0..1);
            }
            if let (true, Some((b, n))) = (self.view.seams, &self.lines) {
                pass.set_pipeline(&self.pipes.lines);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.draw(0..*n, 0..1);
            }
            if let (true, Some((b, n))) = (self.view.axes, &self.axes) {
                pass.set_pipeline(&self.pipes.lines);
                pass.set_vertex_buffer(0, b.slice(..));
                pass.draw(0..*n, 0..1);
            }
            if let (true, Some(g)) = (self.view.ghost || self.panels.is_none(), &self.ghost) {
                pass.set_pipeline(&self.pipes.ghost);
                pass.set_vertex_buffer(0, g.pos.slice(..));
                pass.set_vertex_buffer(1, g.nrm.slice(..));
                pass.set_index_buffer(g.idx.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..g.count, 0, 0..1);
            }
        }
        self.queue.submit([enc.finish()]);
        self.queue.present(frame);
        self.frames += 1;
        true
    }
}
