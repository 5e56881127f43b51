//! The GPU device and the scene pipeline.

use wgpu::util::DeviceExt;

use super::mesh::{Mesh, Vertex};

/// Why no GPU could be used.
#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    /// No adapter matched.
    #[error(
        "no GPU adapter found ({0}). Install a software one with `apt-get install \
         mesa-vulkan-drivers` (lavapipe), or try WGPU_BACKEND=gl for Mesa's llvmpipe"
    )]
    NoAdapter(String),
    /// An environment variable that picks the adapter names nothing that exists.
    #[error("{variable}={value} {problem}")]
    BadChoice {
        /// `WGPU_BACKEND` or `WGPU_ADAPTER_NAME`.
        variable: &'static str,
        /// What it was set to.
        value: String,
        /// What is wrong, with what is allowed.
        problem: String,
    },
    /// The adapter refused a device.
    #[error("the GPU adapter {adapter} refused to open a device: {source}")]
    NoDevice {
        /// Adapter name.
        adapter: String,
        /// wgpu's reason.
        source: wgpu::RequestDeviceError,
    },
}

/// The backends `WGPU_BACKEND` may name, and whether this build has each (Vulkan and GL: the
/// others are for Windows, macOS and browsers).
const BACKENDS: [(&str, bool); 10] = [
    ("vulkan", true),
    ("vk", true),
    ("gl", true),
    ("gles", true),
    ("opengl", true),
    ("metal", false),
    ("mtl", false),
    ("dx12", false),
    ("d3d12", false),
    ("webgpu", false),
];

/// "name (backend)" of every adapter on every backend this build has.
fn adapters_here() -> Vec<String> {
    let mut all = wgpu::InstanceDescriptor::new_without_display_handle();
    all.backends = wgpu::Backends::VULKAN | wgpu::Backends::GL;
    let instance = wgpu::Instance::new(all);
    pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()))
        .iter()
        .map(|a| {
            let info = a.get_info();
            format!("{} ({:?})", info.name, info.backend)
        })
        .collect()
}

/// The adapters found, for a message: "the adapters here: …", or that there are none.
fn adapters_text() -> String {
    let names = adapters_here();
    if names.is_empty() {
        "no adapter was found on vulkan or gl".to_string()
    } else {
        format!("the adapters here: {}", names.join(", "))
    }
}

/// The adapter that `WGPU_BACKEND` and `WGPU_ADAPTER_NAME` pick (wgpu's default otherwise); a
/// setting that names nothing is an error that lists what there is, not a panic.
fn pick_adapter(
    instance: &wgpu::Instance,
    surface: Option<&wgpu::Surface<'_>>,
) -> Result<wgpu::Adapter, GpuError> {
    if let Ok(value) = std::env::var("WGPU_BACKEND") {
        let named: Vec<String> = value.split(',').map(|b| b.trim().to_lowercase()).collect();
        let known = |b: &String| BACKENDS.iter().find(|(name, _)| name == b);
        let unknown: Vec<&String> = named.iter().filter(|b| known(b).is_none()).collect();
        if !unknown.is_empty() {
            let unknown: Vec<&str> = unknown.iter().map(|b| b.as_str()).collect();
            return Err(GpuError::BadChoice {
                variable: "WGPU_BACKEND",
                value,
                problem: format!(
                    "names no backend ({}); allowed: vulkan, gl",
                    unknown.join(", ")
                ),
            });
        }
        if !named
            .iter()
            .any(|b| known(b).is_some_and(|(_, built)| *built))
        {
            return Err(GpuError::BadChoice {
                variable: "WGPU_BACKEND",
                value,
                problem: format!(
                    "names a backend this build does not have (it has vulkan and gl; metal \
                     is for macOS, dx12 for Windows, webgpu for browsers); {}",
                    adapters_text()
                ),
            });
        }
    }
    let Ok(wanted) = std::env::var("WGPU_ADAPTER_NAME") else {
        return pollster::block_on(wgpu::util::initialize_adapter_from_env_or_default(
            instance, surface,
        ))
        .map_err(|e| match std::env::var("WGPU_BACKEND") {
            // The backend exists in this build but has no adapter here: say what there is.
            Ok(value) => GpuError::BadChoice {
                variable: "WGPU_BACKEND",
                value,
                problem: format!("finds no adapter ({e}); {}", adapters_text()),
            },
            Err(_) => GpuError::NoAdapter(e.to_string()),
        });
    };
    let adapters = pollster::block_on(instance.enumerate_adapters(wgpu::Backends::all()));
    let names: Vec<String> = adapters
        .iter()
        .map(|a| {
            let info = a.get_info();
            format!("{} ({:?})", info.name, info.backend)
        })
        .collect();
    adapters
        .into_iter()
        .filter(|a| surface.is_none_or(|s| a.is_surface_supported(s)))
        .find(|a| {
            a.get_info()
                .name
                .to_lowercase()
                .contains(&wanted.to_lowercase())
        })
        .ok_or_else(|| GpuError::BadChoice {
            variable: "WGPU_ADAPTER_NAME",
            value: wanted,
            problem: if names.is_empty() {
                "matches no adapter, and none was found".to_string()
            } else {
                format!(
                    "matches no adapter; the adapters here: {}",
                    names.join(", ")
                )
            },
        })
}

/// Set when the GPU device is lost; see [`Gpu::watch_device_lost`].
#[derive(Debug, Clone, Default)]
pub struct DeviceLost(std::sync::Arc<std::sync::Mutex<Option<String>>>);

impl DeviceLost {
    /// Why the device was lost, once it has been.
    pub fn reason(&self) -> Option<String> {
        self.0.lock().ok().and_then(|r| r.clone())
    }
}

/// An adapter, device and queue.
pub struct Gpu {
    /// The instance the adapter came from (a window surface needs it).
    pub instance: wgpu::Instance,
    /// The adapter.
    pub adapter: wgpu::Adapter,
    /// The device.
    pub device: wgpu::Device,
    /// Its queue.
    pub queue: wgpu::Queue,
}

impl Gpu {
    /// An offscreen instance with the backends of `WGPU_BACKEND` (all by default).
    pub fn instance() -> wgpu::Instance {
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env())
    }

    /// An instance for windows on `display` (GL needs the display to open EGL).
    pub fn instance_for_display(
        display: Box<dyn wgpu::wgt::WgpuHasDisplayHandle>,
    ) -> wgpu::Instance {
        wgpu::Instance::new(wgpu::InstanceDescriptor::new_with_display_handle_from_env(
            display,
        ))
    }

    /// Opens a device on `instance` that can draw to `surface` (or offscreen when `None`); the
    /// adapter can be chosen with `WGPU_ADAPTER_NAME` and `WGPU_BACKEND`.
    pub fn new(
        instance: wgpu::Instance,
        surface: Option<&wgpu::Surface<'_>>,
    ) -> Result<Self, GpuError> {
        let adapter = pick_adapter(&instance, surface)?;
        pollster::block_on(Self::open(instance, adapter))
    }

    /// In a browser page (docs/web.md), which cannot block: WebGPU where the browser has an
    /// adapter for it, WebGL2 otherwise, drawing to `surface`.
    pub async fn for_page(
        surface: &wgpu::Surface<'static>,
        instance: wgpu::Instance,
    ) -> Result<Self, GpuError> {
        let adapter = instance
            .request_adapter(&wgpu::RequestAdapterOptions {
                compatible_surface: Some(surface),
                ..Default::default()
            })
            .await
            .map_err(|e| {
                GpuError::NoAdapter(format!("{e}; the browser offers neither WebGPU nor WebGL2"))
            })?;
        Self::open(instance, adapter).await
    }

    /// Opens the device on `adapter`, within WebGL2's limits so that every target can run it.
    async fn open(instance: wgpu::Instance, adapter: wgpu::Adapter) -> Result<Self, GpuError> {
        let info = adapter.get_info();
        let (device, queue) = adapter
            .request_device(&wgpu::DeviceDescriptor {
                label: Some("skidpad"),
                required_limits: wgpu::Limits::downlevel_webgl2_defaults()
                    .using_resolution(adapter.limits()),
                ..Default::default()
            })
            .await
            .map_err(|source| GpuError::NoDevice {
                adapter: format!("{} ({:?})", info.name, info.backend),
                source,
            })?;
        Ok(Self {
            instance,
            adapter,
            device,
            queue,
        })
    }

    /// Watches for the device being lost (driver reset, GPU removed): the returned flag holds
    /// wgpu's reason once it happens.
    pub fn watch_device_lost(&self) -> DeviceLost {
        let lost = DeviceLost::default();
        let slot = lost.0.clone();
        self.device
            .set_device_lost_callback(move |reason, message| {
                log::error!("GPU device lost ({reason:?}): {message}");
                if let Ok(mut slot) = slot.lock() {
                    *slot = Some(format!("{reason:?}: {message}"));
                }
            });
        lost
    }

    /// "name (backend)" of the adapter, for messages and test reports.
    pub fn adapter_name(&self) -> String {
        let info = self.adapter.get_info();
        format!("{} ({:?})", info.name, info.backend)
    }
}

/// The scene's render pipeline and its growing vertex and index buffers.
pub struct ScenePipeline {
    pipeline: wgpu::RenderPipeline,
    uniform: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    vertices: Option<(wgpu::Buffer, u64)>,
    indices: Option<(wgpu::Buffer, u64)>,
    index_count: u32,
}

impl ScenePipeline {
    /// A pipeline that draws into targets of `format` with premultiplied-alpha blending.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat) -> Self {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("scene"),
            source: wgpu::ShaderSource::Wgsl(include_str!("../../shaders/scene.wgsl").into()),
        });
        let uniform = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("scene screen size"),
            contents: bytemuck::cast_slice(&[1.0f32, 1.0, 0.0, 0.0]),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("scene"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("scene"),
            layout: &layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: uniform.as_entire_binding(),
            }],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("scene"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("scene"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[Some(wgpu::VertexBufferLayout {
                    array_stride: std::mem::size_of::<Vertex>() as u64,
                    step_mode: wgpu::VertexStepMode::Vertex,
                    attributes: &wgpu::vertex_attr_array![0 => Float32x2, 1 => Unorm8x4],
                })],
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format,
                    blend: Some(wgpu::BlendState::PREMULTIPLIED_ALPHA_BLENDING),
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            primitive: wgpu::PrimitiveState::default(),
            depth_stencil: None,
            multisample: wgpu::MultisampleState::default(),
            multiview_mask: None,
            cache: None,
        });
        Self {
            pipeline,
            uniform,
            bind_group,
            vertices: None,
            indices: None,
            index_count: 0,
        }
    }

    /// Uploads `mesh` for a target of `size` pixels; buffers grow as needed.
    pub fn upload(
        &mut self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        mesh: &Mesh,
        size: [u32; 2],
    ) {
        queue.write_buffer(
            &self.uniform,
            0,
            bytemuck::cast_slice(&[size[0] as f32, size[1] as f32, 0.0, 0.0]),
        );
        write_growing(
            device,
            queue,
            &mut self.vertices,
            bytemuck::cast_slice(&mesh.vertices),
            wgpu::BufferUsages::VERTEX,
        );
        write_growing(
            device,
            queue,
            &mut self.indices,
            bytemuck::cast_slice(&mesh.indices),
            wgpu::BufferUsages::INDEX,
        );
        self.index_count = mesh.indices.len() as u32;
    }

    /// Draws the last uploaded mesh.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (Some((vertices, _)), Some((indices, _))) = (&self.vertices, &self.indices) else {
            return;
        };
        if self.index_count == 0 {
            return;
        }
        pass.set_pipeline(&self.pipeline);
        pass.set_bind_group(0, &self.bind_group, &[]);
        pass.set_vertex_buffer(0, vertices.slice(..));
        pass.set_index_buffer(indices.slice(..), wgpu::IndexFormat::Uint32);
        pass.draw_indexed(0..self.index_count, 0, 0..1);
    }
}

/// Writes `data` into `slot`, replacing the buffer with one twice as large when it is too small.
fn write_growing(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    slot: &mut Option<(wgpu::Buffer, u64)>,
    data: &[u8],
    usage: wgpu::BufferUsages,
) {
    let needed = (data.len() as u64)
        .max(4)
        .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT);
    if slot.as_ref().is_none_or(|(_, capacity)| *capacity < needed) {
        let capacity = needed.next_power_of_two().max(1024);
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("scene mesh"),
            size: capacity,
            usage: usage | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        *slot = Some((buffer, capacity));
    }
    if let Some((buffer, _)) = slot
        && !data.is_empty()
    {
        let mut padded = data.to_vec();
        padded.resize(
            data.len()
                .next_multiple_of(wgpu::COPY_BUFFER_ALIGNMENT as usize),
            0,
        );
        queue.write_buffer(buffer, 0, &padded);
    }
}
