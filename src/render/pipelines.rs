//! The render pipelines (background, ground, contact shadow, panels, reference-surface ghost,
//! lines) over one shared uniform bind group layout, for one colour format and sample count.
//! The ground and the shadow, off by default, are made the first time a frame draws them: each
//! pipeline is a shader compile (in the GPU process; on WebGL2 also a GLSL translation in the
//! page's wasm) that a page opening on a machine without a GPU pays out of the cores its
//! solver runs on.
//! Shaders are embedded from `shaders/*.wgsl` with `include_str!`, each after
//! `shaders/common.wgsl` (the uniform block and the lighting model).

use std::cell::OnceCell;

use wgpu::{
    BlendState, ColorTargetState, ColorWrites, CompareFunction, DepthStencilState, Device, FragmentState,
    MultisampleState, PipelineCompilationOptions, PrimitiveState, PrimitiveTopology, RenderPipeline,
    RenderPipelineDescriptor, ShaderModule, StencilFaceState, StencilOperation, StencilState, TextureFormat,
    VertexAttribute, VertexBufferLayout, VertexFormat, VertexState, VertexStepMode,
};

/// Depth for the model, stencil for the contact shadow (each pixel darkened once).
pub const DEPTH_FORMAT: TextureFormat = TextureFormat::Depth24PlusStencil8;

/// Bytes of the uniform block (`Uniforms` in shaders/common.wgsl: a matrix and 18 vectors).
pub const UNIFORM_BYTES: u64 = (16 + 18 * 4) * 4;

/// All pipelines and the bind group layout they share.
pub struct Pipelines {
    pub layout: wgpu::BindGroupLayout,
    pub samples: u32,
    pub background: RenderPipeline,
    /// The ground disc and the contact shadow, made on first use ([`Pipelines::ground`]).
    ground: OnceCell<(RenderPipeline, RenderPipeline)>,
    /// What [`Pipelines::ground`] makes them from.
    pipeline_layout: wgpu::PipelineLayout,
    scene: ShaderModule,
    target: Target,
    pub panels: RenderPipeline,
    pub ghost: RenderPipeline,
    pub lines: RenderPipeline,
}

const fn attr(location: u32, format: VertexFormat) -> [VertexAttribute; 1] {
    [VertexAttribute { format, offset: 0, shader_location: location }]
}

// One vertex buffer per attribute for the panels, so colours and scalars update alone.
static A_POS: [VertexAttribute; 1] = attr(0, VertexFormat::Float32x3);
static A_NRM: [VertexAttribute; 1] = attr(1, VertexFormat::Float32x3);
static A_COL: [VertexAttribute; 1] = attr(2, VertexFormat::Float32x4);
static A_SCALAR: [VertexAttribute; 1] = attr(3, VertexFormat::Float32);
static A_PANEL: [VertexAttribute; 1] = attr(4, VertexFormat::Float32);
// Lines: interleaved position + colour.
static A_LINE: [VertexAttribute; 2] = [
    VertexAttribute { format: VertexFormat::Float32x3, offset: 0, shader_location: 0 },
    VertexAttribute { format: VertexFormat::Float32x4, offset: 12, shader_location: 1 },
];

/// How a pipeline uses depth and stencil.
#[derive(Clone, Copy)]
enum Depth {
    /// Tested and written (panels, lines).
    Write,
    /// Tested, not written (the ghost).
    Test,
    /// Neither (background, ground).
    Ignore,
    /// Not tested; drawn where the stencil is still 0, which it then increments (the shadow).
    StencilOnce,
}

fn depth(mode: Depth) -> Option<DepthStencilState> {
    let (write, compare) = match mode {
        Depth::Write => (true, CompareFunction::LessEqual),
        Depth::Test => (false, CompareFunction::LessEqual),
        Depth::Ignore | Depth::StencilOnce => (false, CompareFunction::Always),
    };
    let stencil = match mode {
        Depth::StencilOnce => {
            let face = StencilFaceState {
                compare: CompareFunction::Equal,
                fail_op: StencilOperation::Keep,
                depth_fail_op: StencilOperation::Keep,
                pass_op: StencilOperation::IncrementClamp,
            };
            StencilState { front: face, back: face, read_mask: 0xff, write_mask: 0xff }
        }
        _ => StencilState::default(),
    };
    Some(DepthStencilState { format: DEPTH_FORMAT, depth_write_enabled: Some(write), depth_compare: Some(compare), stencil, bias: Default::default() })
}

struct Target {
    format: TextureFormat,
    samples: u32,
}

#[allow(clippy::too_many_arguments)]
fn pipeline(
    device: &Device, layout: &wgpu::PipelineLayout, module: &ShaderModule, vs: &str, fs: &str,
    buffers: &[Option<VertexBufferLayout>], topology: PrimitiveTopology, target: &Target,
    blend: Option<BlendState>, depth_mode: Depth,
) -> RenderPipeline {
    device.create_render_pipeline(&RenderPipelineDescriptor {
        label: Some(vs),
        layout: Some(layout),
        vertex: VertexState { module, entry_point: Some(vs), compilation_options: PipelineCompilationOptions::default(), buffers },
        primitive: PrimitiveState { topology, ..Default::default() },
        depth_stencil: depth(depth_mode),
        multisample: MultisampleState { count: target.samples, ..Default::default() },
        fragment: Some(FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: PipelineCompilationOptions::default(),
            targets: &[Some(ColorTargetState { format: target.format, blend, write_mask: ColorWrites::ALL })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

/// One vertex buffer of `stride` bytes per vertex.
fn vb(stride: u64, attributes: &'static [VertexAttribute]) -> Option<VertexBufferLayout<'static>> {
    Some(VertexBufferLayout { array_stride: stride, step_mode: VertexStepMode::Vertex, attributes })
}

fn shader(device: &Device, label: &str, source: &'static str) -> ShaderModule {
    device.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some(label), source: wgpu::ShaderSource::Wgsl(source.into()) })
}

impl Pipelines {
    /// The pipelines drawing into `format` with `samples` samples per pixel (1 or 4).
    pub fn new(device: &Device, format: TextureFormat, samples: u32) -> Pipelines {
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
                ty: wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None },
                count: None,
            }],
        });
        let pl = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("uniforms"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let panels_src = shader(device, "panels.wgsl", concat!(include_str!("../../shaders/common.wgsl"), include_str!("../../shaders/panels.wgsl")));
        let lines_src = shader(device, "lines.wgsl", concat!(include_str!("../../shaders/common.wgsl"), include_str!("../../shaders/lines.wgsl")));
        let scene_src = shader(device, "scene.wgsl", concat!(include_str!("../../shaders/common.wgsl"), include_str!("../../shaders/scene.wgsl")));
        let (a0, a1, a2, a3, a4) = (&A_POS[..], &A_NRM[..], &A_COL[..], &A_SCALAR[..], &A_PANEL[..]);
        let panel_buffers = [vb(12, a0), vb(12, a1), vb(16, a2), vb(4, a3), vb(4, a4)];
        let ghost_buffers = [vb(12, a0), vb(12, a1)];
        let line_buffers = [vb(28, &A_LINE[..])];
        let tri = PrimitiveTopology::TriangleList;
        let t = Target { format, samples };
        let alpha = Some(BlendState::ALPHA_BLENDING);
        Pipelines {
            background: pipeline(device, &pl, &scene_src, "vs_bg", "fs_bg", &[], tri, &t, None, Depth::Ignore),
            panels: pipeline(device, &pl, &panels_src, "vs_main", "fs_main", &panel_buffers, tri, &t, None, Depth::Write),
            ghost: pipeline(device, &pl, &panels_src, "vs_ghost", "fs_ghost", &ghost_buffers, tri, &t, alpha, Depth::Test),
            lines: pipeline(device, &pl, &lines_src, "vs_main", "fs_main", &line_buffers, PrimitiveTopology::LineList, &t, alpha, Depth::Write),
            ground: OnceCell::new(),
            pipeline_layout: pl,
            scene: scene_src,
            target: t,
            layout,
            samples,
        }
    }

    /// The ground disc's pipeline and the contact shadow's, made the first time they are asked
    /// for.
    pub fn ground(&self, device: &Device) -> &(RenderPipeline, RenderPipeline) {
        self.ground.get_or_init(|| {
            let (pl, scene, t) = (&self.pipeline_layout, &self.scene, &self.target);
            let pos_only = [vb(12, &A_POS[..])];
            let (tri, alpha) = (PrimitiveTopology::TriangleList, Some(BlendState::ALPHA_BLENDING));
            (
                pipeline(device, pl, scene, "vs_ground", "fs_ground", &[], tri, t, alpha, Depth::Ignore),
                pipeline(device, pl, scene, "vs_shadow", "fs_shadow", &pos_only, tri, t, alpha, Depth::StencilOnce),
            )
        })
    }
}
