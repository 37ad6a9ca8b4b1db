//! The three render pipelines (panels, reference-surface ghost, seam lines) over one shared
//! uniform bind group layout. Shaders are embedded from `shaders/*.wgsl` with `include_str!`.

use wgpu::{
    BlendState, ColorTargetState, ColorWrites, CompareFunction, DepthStencilState, Device, FragmentState,
    MultisampleState, PipelineCompilationOptions, PrimitiveState, PrimitiveTopology, RenderPipeline,
    RenderPipelineDescriptor, ShaderModule, TextureFormat, VertexAttribute, VertexBufferLayout, VertexFormat,
    VertexState, VertexStepMode,
};

pub const DEPTH_FORMAT: TextureFormat = TextureFormat::Depth24Plus;

/// All pipelines and the bind group layout they share.
pub struct Pipelines {
    pub layout: wgpu::BindGroupLayout,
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

fn depth(write: bool) -> Option<DepthStencilState> {
    Some(DepthStencilState {
        format: DEPTH_FORMAT,
        depth_write_enabled: Some(write),
        depth_compare: Some(CompareFunction::LessEqual),
        stencil: Default::default(),
        bias: Default::default(),
    })
}

#[allow(clippy::too_many_arguments)]
fn pipeline(
    device: &Device, layout: &wgpu::PipelineLayout, module: &ShaderModule, vs: &str, fs: &str,
    buffers: &[Option<VertexBufferLayout>], topology: PrimitiveTopology, format: TextureFormat,
    blend: Option<BlendState>, depth_write: bool,
) -> RenderPipeline {
    device.create_render_pipeline(&RenderPipelineDescriptor {
        label: Some(vs),
        layout: Some(layout),
        vertex: VertexState { module, entry_point: Some(vs), compilation_options: PipelineCompilationOptions::default(), buffers },
        primitive: PrimitiveState { topology, ..Default::default() },
        depth_stencil: depth(depth_write),
        multisample: MultisampleState::default(),
        fragment: Some(FragmentState {
            module,
            entry_point: Some(fs),
            compilation_options: PipelineCompilationOptions::default(),
            targets: &[Some(ColorTargetState { format, blend, write_mask: ColorWrites::ALL })],
        }),
        multiview_mask: None,
        cache: None,
    })
}

impl Pipelines {
    pub fn new(device: &Device, format: TextureFormat) -> Pipelines {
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
        let panels_src = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("panels.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/panels.wgsl").into()),
        });
        let lines_src = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("lines.wgsl"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/lines.wgsl").into()),
        });
        let vb = |stride: u64, attributes: &'static [VertexAttribute]| {
            Some(VertexBufferLayout { array_stride: stride, step_mode: VertexStepMode::Vertex, attributes })
        };
        let (a0, a1, a2, a3, a4) = (&A_POS[..], &A_NRM[..], &A_COL[..], &A_SCALAR[..], &A_PANEL[..]);
        let panel_buffers = [vb(12, a0), vb(12, a1), vb(16, a2), vb(4, a3), vb(4, a4)];
        let ghost_buffers = [vb(12, a0), vb(12, a1)];
        let line_buffers = [vb(28, &A_LINE[..])];
        let tri = PrimitiveTopology::TriangleList;
        Pipelines {
            panels: pipeline(device, &pl, &panels_src, "vs_main", "fs_main", &panel_buffers, tri, format, None, true),
            ghost: pipeline(device, &pl, &panels_src, "vs_ghost", "fs_ghost", &ghost_buffers, tri, format,
                Some(BlendState::ALPHA_BLENDING), false),
            lines: pipeline(device, &pl, &lines_src, "vs_main", "fs_main", &line_buffers, PrimitiveTopology::LineList, format,
                Some(BlendState::ALPHA_BLENDING), true),
            layout,
        }
    }
}
