//! The blade view's own wgpu pipeline (an egui_wgpu paint callback): the deflected blade
//! mesh (built on the CPU from the modal state every frame) is transformed by a
//! view-projection matrix in the vertex shader, depth-tested and Lambert-shaded on the GPU.
//! Used when the app runs on the wgpu renderer with a depth buffer; otherwise the blade view
//! falls back to projecting the same mesh on the CPU and drawing it with egui's painter.

use eframe::egui_wgpu::{self, CallbackResources, CallbackTrait, ScreenDescriptor, wgpu};

/// Floats per vertex: position (3), normal (3), colour (4).
pub const FLOATS_PER_VERTEX: usize = 10;

/// Depth buffer bits the app asks eframe for (the pipeline is built with the matching format).
pub const DEPTH_BITS: u8 = 24;

const SHADER: &str = r"
struct Uniforms { view_proj: mat4x4<f32>, light_dir: vec4<f32> };
@group(0) @binding(0) var<uniform> u: Uniforms;
struct VsOut {
    @builtin(position) clip: vec4<f32>,
    @location(0) normal: vec3<f32>,
    @location(1) color: vec4<f32>,
};
@vertex
fn vs_main(@location(0) pos: vec3<f32>, @location(1) normal: vec3<f32>, @location(2) color: vec4<f32>) -> VsOut {
    var o: VsOut;
    o.clip = u.view_proj * vec4<f32>(pos, 1.0);
    o.normal = normal;
    o.color = color;
    return o;
}
@fragment
fn fs_main(i: VsOut) -> @location(0) vec4<f32> {
    let l = abs(dot(normalize(i.normal), normalize(u.light_dir.xyz)));
    let k = 0.35 + 0.65 * l;
    return vec4<f32>(i.color.rgb * k, i.color.a);
}
";

/// GPU resources of the blade view, stored in egui_wgpu's callback resources.
#[derive(Debug)]
pub struct BladeGpu {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    vertices: wgpu::Buffer,
    capacity_bytes: u64,
    vertex_count: u32,
}

/// Creates the pipeline and registers it; returns false when there is no wgpu renderer.
pub fn init(render_state: Option<&egui_wgpu::RenderState>) -> bool {
    let Some(rs) = render_state else {
        return false;
    };
    let gpu = BladeGpu::new(
        &rs.device,
        rs.target_format,
        egui_wgpu::depth_format_from_bits(DEPTH_BITS, 0),
    );
    rs.renderer.write().callback_resources.insert(gpu);
    true
}

impl BladeGpu {
    /// Builds the pipeline for a colour target of `color_format` and, when given, a depth
    /// buffer of `depth_format` (the formats of the render pass it will draw in).
    pub fn new(
        device: &wgpu::Device,
        color_format: wgpu::TextureFormat,
        depth_format: Option<wgpu::TextureFormat>,
    ) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("blade shader"),
            source: wgpu::ShaderSource::Wgsl(SHADER.into()),
        });
        let bgl = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("blade uniforms"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX | wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("blade layout"),
            bind_group_layouts: &[Some(&bgl)],
            immediate_size: 0,
        });
        let stride = (FLOATS_PER_VERTEX * 4) as u64;
        let attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Float32x4];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("blade pipeline"),
            layout: Some(&layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: stride,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &attributes,
                })],
            },
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: depth_format.map(|format| wgpu::DepthStencilState {
                format,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: wgpu::StencilState::default(),
                bias: wgpu::DepthBiasState::default(),
            }),
            multisample: wgpu::MultisampleState::default(),
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: wgpu::PipelineCompilationOptions::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: color_format,
                    blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let uniform = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blade uniforms"),
            size: 80,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("blade bind group"),
            layout: &bgl,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let capacity_bytes = 1 << 20;
        let vertices = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("blade vertices"),
            size: capacity_bytes,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Self {
            pipeline,
            uniform,
            bind_group,
            vertices,
            capacity_bytes,
            vertex_count: 0,
        }
    }

    /// Uploads one frame's matrix, light and mesh (growing the vertex buffer when needed).
    pub fn upload(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, frame: &BladeCallback) {
        let mut uniforms = [0f32; 20];
        uniforms[..16].copy_from_slice(&frame.view_proj);
        uniforms[16..].copy_from_slice(&frame.light_dir);
        queue.write_buffer(&self.uniform, 0, bytemuck::cast_slice(&uniforms));
        let bytes: &[u8] = bytemuck::cast_slice(&frame.vertices);
        if bytes.len() as u64 > self.capacity_bytes {
            self.capacity_bytes = (bytes.len() as u64).next_power_of_two();
            self.vertices = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("blade vertices"),
                size: self.capacity_bytes,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
        }
        queue.write_buffer(&self.vertices, 0, bytes);
        self.vertex_count = (frame.vertices.len() / FLOATS_PER_VERTEX) as u32;
    }

    /// Draws the uploaded mesh into `pass` (nothing when empty).
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        if self.vertex_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, self.vertices.slice(..));
        pass.draw(0..self.vertex_count, 0..1);
    }
}

/// One frame's blade mesh for the GPU.
#[derive(Debug)]
pub struct BladeCallback {
    /// Column-major view-projection matrix (world to clip).
    pub view_proj: [f32; 16],
    /// Light direction (world).
    pub light_dir: [f32; 4],
    /// Triangle-list vertices, [`FLOATS_PER_VERTEX`] floats each.
    pub vertices: Vec<f32>,
}

impl CallbackTrait for BladeCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(gpu) = resources.get_mut::<BladeGpu>() {
            gpu.upload(device, queue, self);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &CallbackResources,
    ) {
        if let Some(gpu) = resources.get::<BladeGpu>() {
            gpu.draw(render_pass);
        }
    }
}

/// Whether the GPU pipeline was registered for `ctx` (set by the app after [`init`]).
pub fn available(ctx: &egui::Context) -> bool {
    ctx.data(|d| d.get_temp::<bool>(egui::Id::unique("blade_gpu_available")))
        .unwrap_or(false)
}

/// Records that the GPU pipeline is registered.
pub fn set_available(ctx: &egui::Context, on: bool) {
    ctx.data_mut(|d| d.insert_temp(egui::Id::unique("blade_gpu_available"), on));
}

/// Builds the paint callback shape for `rect`.
pub fn paint_callback(rect: egui::Rect, cb: BladeCallback) -> egui::Shape {
    egui::Shape::Callback(egui_wgpu::Callback::new_paint_callback(rect, cb))
}
