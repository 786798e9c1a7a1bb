//! The viewport's GPU side: [`SceneGpu`] (pipelines and buffers, made once, kept in egui's
//! callback resources) and [`SceneDraw`] (one frame's data, an `egui_wgpu` paint callback).
//! The mannequin is the glTF export's own mesh (`tracksuit_export::mannequin`), skinned on the
//! GPU (`scene.wgsl`); the floor, the tracker devices and their axes are drawn after it.

use bytemuck::{Pod, Zeroable};
use egui_wgpu::wgpu;
use egui_wgpu::wgpu::util::DeviceExt;
use glam::{Mat4, Vec3};
use tracksuit_export::SkinnedMesh;

/// The depth buffer eframe is asked for (`NativeOptions::depth_buffer = 24`).
pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth24Plus;

/// Most ghosts drawn over the character.
pub const MAX_GHOSTS: usize = 2;

/// Most joints a skin holds (the size of the shader's uniform array; the character has 64).
pub const MAX_JOINTS: usize = 128;

/// The shaders' uniforms (`Globals` in `scene.wgsl`).
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct Globals {
    /// Clip space from world.
    pub clip_from_world: [[f32; 4]; 4],
    /// Towards the light (world), w unused.
    pub light_dir: [f32; 4],
    /// The mannequin's linear RGBA.
    pub body_color: [f32; 4],
    /// The contact shadow: centre x, z (world), radius (m), strength.
    pub shadow: [f32; 4],
}

/// A vertex of the skinned mesh.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
struct SkinnedVertex {
    position: [f32; 3],
    normal: [f32; 3],
    joints: [u32; 4],
    weights: [f32; 4],
}

/// A vertex of the flat-coloured triangles and lines.
#[repr(C)]
#[derive(Debug, Clone, Copy, Pod, Zeroable)]
pub struct FlatVertex {
    /// World position, metres.
    pub position: [f32; 3],
    /// Linear RGBA.
    pub color: [f32; 4],
}

/// One frame of the viewport: what [`SceneGpu`] draws.
#[derive(Debug, Clone)]
pub struct SceneDraw {
    /// The uniforms of the reconstructed body.
    pub globals: Globals,
    /// `world_from_rest` of every joint of the reconstructed body.
    pub skin: Vec<Mat4>,
    /// The ghosts (the true pose, the IK-only engine), each with its colour; at most
    /// [`MAX_GHOSTS`].
    pub ghosts: Vec<(Vec<Mat4>, [f32; 4])>,
    /// Flat triangles (the tracker devices), three vertices each.
    pub triangles: Vec<FlatVertex>,
    /// Lines (axes, tracker-to-joint links), two vertices each.
    pub lines: Vec<FlatVertex>,
    /// Draw the body (off: only the floor and the trackers, e.g. for the screenshot test).
    pub show_body: bool,
    /// Which mesh the skin belongs to ([`SceneGpu::set_mesh`]'s `version`).
    pub mesh_version: u64,
}

/// A growable vertex buffer.
struct Dynamic {
    buffer: wgpu::Buffer,
    capacity: usize,
    len: u32,
}

impl Dynamic {
    fn new(device: &wgpu::Device, label: &str, capacity: usize) -> Self {
        Self {
            buffer: device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size: (capacity * std::mem::size_of::<FlatVertex>()) as u64,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            }),
            capacity,
            len: 0,
        }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, vertices: &[FlatVertex]) {
        if vertices.len() > self.capacity {
            *self = Self::new(
                device,
                "tracksuit flat vertices",
                vertices.len().next_power_of_two(),
            );
        }
        queue.write_buffer(&self.buffer, 0, bytemuck::cast_slice(vertices));
        self.len = vertices.len() as u32;
    }
}

/// The uniforms and skin of one body (the reconstruction, or the ghost).
struct BodyBinding {
    globals: wgpu::Buffer,
    skin: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

impl BodyBinding {
    fn new(device: &wgpu::Device, layout: &wgpu::BindGroupLayout) -> Self {
        let globals = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tracksuit globals"),
            size: std::mem::size_of::<Globals>() as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let skin = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("tracksuit skin"),
            size: (MAX_JOINTS * 64) as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("tracksuit body"),
            layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: globals.as_entire_binding(),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: skin.as_entire_binding(),
                },
            ],
        });
        Self {
            globals,
            skin,
            bind_group,
        }
    }

    fn write(&self, queue: &wgpu::Queue, globals: &Globals, skin: &[Mat4]) {
        queue.write_buffer(&self.globals, 0, bytemuck::bytes_of(globals));
        let matrices: Vec<[f32; 16]> = skin
            .iter()
            .take(MAX_JOINTS)
            .map(|m| m.to_cols_array())
            .collect();
        queue.write_buffer(&self.skin, 0, bytemuck::cast_slice(&matrices));
    }
}

/// The mannequin's buffers.
struct MeshBuffers {
    vertices: wgpu::Buffer,
    indices: wgpu::Buffer,
    index_count: u32,
    version: u64,
}

/// Everything the viewport keeps on the GPU.
pub struct SceneGpu {
    skinned: wgpu::RenderPipeline,
    ghost: wgpu::RenderPipeline,
    floor: wgpu::RenderPipeline,
    triangles_pipeline: wgpu::RenderPipeline,
    lines_pipeline: wgpu::RenderPipeline,
    body: BodyBinding,
    ghost_bodies: [BodyBinding; MAX_GHOSTS],
    mesh: Option<MeshBuffers>,
    triangles: Dynamic,
    lines: Dynamic,
    ghosts_shown: usize,
    show_body: bool,
}

impl SceneGpu {
    /// The pipelines for a target of `color_format` with eframe's [`DEPTH_FORMAT`] buffer.
    pub fn new(device: &wgpu::Device, color_format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("tracksuit scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("scene.wgsl").into()),
        });
        let layout = bind_group_layout(device);
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("tracksuit scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let make =
            |spec: PipelineSpec| pipeline(device, &pipeline_layout, &shader, color_format, spec);
        Self {
            skinned: make(PipelineSpec::skinned(true)),
            ghost: make(PipelineSpec::skinned(false)),
            floor: make(PipelineSpec::floor()),
            triangles_pipeline: make(PipelineSpec::flat(wgpu::PrimitiveTopology::TriangleList)),
            lines_pipeline: make(PipelineSpec::flat(wgpu::PrimitiveTopology::LineList)),
            body: BodyBinding::new(device, &layout),
            ghost_bodies: std::array::from_fn(|_| BodyBinding::new(device, &layout)),
            mesh: None,
            triangles: Dynamic::new(device, "tracksuit triangles", 4096),
            lines: Dynamic::new(device, "tracksuit lines", 1024),
            ghosts_shown: 0,
            show_body: true,
        }
    }

    /// Uploads the mannequin of `version` (kept while the version stays the same).
    pub fn set_mesh(&mut self, device: &wgpu::Device, mesh: &SkinnedMesh, version: u64) {
        if self.mesh.as_ref().is_some_and(|m| m.version == version) {
            return;
        }
        let vertices: Vec<SkinnedVertex> = (0..mesh.vertex_count())
            .map(|k| SkinnedVertex {
                position: mesh.positions[k],
                normal: mesh.normals[k],
                joints: mesh.joints[k].map(u32::from),
                weights: mesh.weights[k],
            })
            .collect();
        self.mesh = Some(MeshBuffers {
            vertices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("tracksuit mannequin vertices"),
                contents: bytemuck::cast_slice(&vertices),
                usage: wgpu::BufferUsages::VERTEX,
            }),
            indices: device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some("tracksuit mannequin indices"),
                contents: bytemuck::cast_slice(&mesh.indices),
                usage: wgpu::BufferUsages::INDEX,
            }),
            index_count: mesh.indices.len() as u32,
            version,
        });
    }

    /// Uploads one frame.
    pub fn prepare(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, draw: &SceneDraw) {
        self.body.write(queue, &draw.globals, &draw.skin);
        self.show_body = draw.show_body;
        self.ghosts_shown = draw.ghosts.len().min(MAX_GHOSTS);
        for ((skin, color), binding) in draw.ghosts.iter().zip(&self.ghost_bodies) {
            let globals = Globals {
                body_color: *color,
                ..draw.globals
            };
            binding.write(queue, &globals, skin);
        }
        self.triangles.write(device, queue, &draw.triangles);
        self.lines.write(device, queue, &draw.lines);
    }

    /// Draws the frame uploaded last.
    pub fn paint(&self, pass: &mut wgpu::RenderPass<'static>) {
        pass.set_bind_group(0, &self.body.bind_group, &[]);
        pass.set_pipeline(&self.floor);
        pass.draw(0..6, 0..1);
        if let (Some(mesh), true) = (&self.mesh, self.show_body) {
            pass.set_pipeline(&self.skinned);
            pass.set_vertex_buffer(0, mesh.vertices.slice(..));
            pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
            pass.draw_indexed(0..mesh.index_count, 0, 0..1);
        }
        if self.triangles.len > 0 {
            pass.set_pipeline(&self.triangles_pipeline);
            pass.set_vertex_buffer(0, self.triangles.buffer.slice(..));
            pass.draw(0..self.triangles.len, 0..1);
        }
        if self.lines.len > 0 {
            pass.set_pipeline(&self.lines_pipeline);
            pass.set_vertex_buffer(0, self.lines.buffer.slice(..));
            pass.draw(0..self.lines.len, 0..1);
        }
        if let Some(mesh) = &self.mesh {
            for binding in &self.ghost_bodies[..self.ghosts_shown] {
                pass.set_bind_group(0, &binding.bind_group, &[]);
                pass.set_pipeline(&self.ghost);
                pass.set_vertex_buffer(0, mesh.vertices.slice(..));
                pass.set_index_buffer(mesh.indices.slice(..), wgpu::IndexFormat::Uint32);
                pass.draw_indexed(0..mesh.index_count, 0, 0..1);
            }
        }
    }
}

impl egui_wgpu::CallbackTrait for SceneDraw {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(scene) = resources.get_mut::<SceneGpu>() {
            scene.prepare(device, queue, self);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(scene) = resources.get::<SceneGpu>()
            && scene
                .mesh
                .as_ref()
                .is_some_and(|m| m.version == self.mesh_version)
        {
            scene.paint(pass);
        }
    }
}

fn bind_group_layout(device: &wgpu::Device) -> wgpu::BindGroupLayout {
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
        ty,
        count: None,
    };
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("tracksuit scene"),
        entries: &[
            entry(
                0,
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            ),
            entry(
                1,
                wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
            ),
        ],
    })
}

/// How one pipeline differs from the others.
struct PipelineSpec {
    vertex: &'static str,
    fragment: &'static str,
    buffers: Vec<Option<wgpu::VertexBufferLayout<'static>>>,
    topology: wgpu::PrimitiveTopology,
    blend: bool,
    depth_write: bool,
    /// An overlay: drawn over everything (no depth test), its back faces culled.
    overlay: bool,
}

const SKINNED_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3, 2 => Uint32x4, 3 => Float32x4];
const FLAT_ATTRIBUTES: [wgpu::VertexAttribute; 2] =
    wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x4];

/// One vertex buffer of `V`s with `attributes`.
fn vertex_buffer<V>(
    attributes: &'static [wgpu::VertexAttribute],
) -> Vec<Option<wgpu::VertexBufferLayout<'static>>> {
    vec![Some(wgpu::VertexBufferLayout {
        array_stride: std::mem::size_of::<V>() as u64,
        step_mode: wgpu::VertexStepMode::Vertex,
        attributes,
    })]
}

impl PipelineSpec {
    fn skinned(opaque: bool) -> Self {
        Self {
            vertex: "vs_skinned",
            fragment: "fs_skinned",
            buffers: vertex_buffer::<SkinnedVertex>(&SKINNED_ATTRIBUTES),
            topology: wgpu::PrimitiveTopology::TriangleList,
            blend: !opaque,
            depth_write: opaque,
            overlay: !opaque,
        }
    }

    fn floor() -> Self {
        Self {
            vertex: "vs_floor",
            fragment: "fs_floor",
            buffers: Vec::new(),
            topology: wgpu::PrimitiveTopology::TriangleList,
            blend: false,
            depth_write: true,
            overlay: false,
        }
    }

    fn flat(topology: wgpu::PrimitiveTopology) -> Self {
        Self {
            vertex: "vs_flat",
            fragment: "fs_flat",
            buffers: vertex_buffer::<FlatVertex>(&FLAT_ATTRIBUTES),
            topology,
            blend: true,
            depth_write: true,
            overlay: false,
        }
    }
}

fn pipeline(
    device: &wgpu::Device,
    layout: &wgpu::PipelineLayout,
    shader: &wgpu::ShaderModule,
    color_format: wgpu::TextureFormat,
    spec: PipelineSpec,
) -> wgpu::RenderPipeline {
    device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some(spec.vertex),
        layout: Some(layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some(spec.vertex),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &spec.buffers,
        },
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some(spec.fragment),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: color_format,
                blend: spec.blend.then_some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        }),
        primitive: wgpu::PrimitiveState {
            topology: spec.topology,
            // The mannequin winds its front faces counter-clockwise, as glTF asks.
            cull_mode: spec.overlay.then_some(wgpu::Face::Back),
            ..wgpu::PrimitiveState::default()
        },
        depth_stencil: Some(wgpu::DepthStencilState {
            format: DEPTH_FORMAT,
            depth_write_enabled: Some(spec.depth_write),
            depth_compare: Some(if spec.overlay {
                wgpu::CompareFunction::Always
            } else {
                wgpu::CompareFunction::LessEqual
            }),
            stencil: wgpu::StencilState::default(),
            bias: wgpu::DepthBiasState::default(),
        }),
        multisample: wgpu::MultisampleState::default(),
        multiview_mask: None,
        cache: None,
    })
}

/// `world_from_rest` of every joint: the posed joint times the inverse of its rest transform
/// (the rest pose has no rotations, so that inverse is a translation).
pub fn skin_matrices(rest_world: &[Vec3], posed: &[tracksuit_math::JointTransform]) -> Vec<Mat4> {
    rest_world
        .iter()
        .zip(posed)
        .map(|(rest, joint)| {
            Mat4::from_rotation_translation(joint.rot_world, joint.pos_world)
                * Mat4::from_translation(-*rest)
        })
        .collect()
}
