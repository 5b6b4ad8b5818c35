//! The GPU side: adapter and device (`GpuContext`), the WGSL composer (`shader`), host/shader
//! struct mirrors (`layouts`) and a harness that runs single WGSL functions for tests (`harness`).

#[cfg(feature = "test-support")]
pub mod harness;
pub mod shader;

use crate::device_data::scene_data::SceneData;
use std::sync::{Arc, Mutex};

#[derive(Debug, thiserror::Error)]
pub enum GpuError {
    #[error(
        "no GPU adapter found (Vulkan). Either install a Vulkan driver, for example Mesa's software \
         driver lavapipe: `sudo apt-get install -y mesa-vulkan-drivers` (or run `cargo xtask render`, \
         which installs it), or render on the CPU with `--device cpu`"
    )]
    NoAdapter,
    #[error("could not open the GPU device on {adapter}: {message}")]
    RequestDevice { adapter: String, message: String },
    #[error(transparent)]
    Shader(#[from] shader::ShaderError),
    #[error("GPU error: {0}")]
    Device(String),
    #[error(
        "the GPU device was lost ({0}): what it held is gone; a checkpoint written before it \
         (--checkpoint-every) is whole and continues with --resume"
    )]
    DeviceLost(String),
    #[error(
        "the GPU ran out of memory ({0}): render a smaller image, or on the CPU with --device cpu; \
         a checkpoint written before it (--checkpoint-every) is whole and continues with --resume"
    )]
    OutOfMemory(String),
    /// What wgpu or the driver refused of a shader naga accepted.
    #[error("shaders/{entry}: the pipeline could not be created: {message}")]
    Pipeline { entry: String, message: String },
}

const TIMESTAMPS: wgpu::Features = wgpu::Features::TIMESTAMP_QUERY.union(wgpu::Features::TIMESTAMP_QUERY_INSIDE_PASSES);
/// Read-only storage textures (the scene's word textures, `BindingKind::WordTexture`): wgpu
/// offers them on Vulkan, Metal and DX12 under this native feature.
const STORAGE_TEXTURE_READS: wgpu::Features = wgpu::Features::TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES;

/// wgpu's SUBGROUP feature, unless the environment's STRATA_NO_SUBGROUPS is set to anything but
/// "" or "0" (to test, or to work around a driver, the shaders without subgroup operations).
fn subgroups_wanted() -> wgpu::Features {
    match std::env::var("STRATA_NO_SUBGROUPS") {
        Ok(v) if !v.is_empty() && v != "0" => wgpu::Features::empty(),
        _ => wgpu::Features::SUBGROUP,
    }
}

/// An open device and queue, with errors captured instead of wgpu's default panic.
pub struct GpuContext {
    pub device: wgpu::Device,
    pub queue: wgpu::Queue,
    pub adapter_info: wgpu::AdapterInfo,
    /// Uncaptured errors since the last `take_error`, each with whether it is an out-of-memory.
    errors: Arc<Mutex<Vec<(bool, String)>>>,
    /// Why the device was lost, once it is.
    lost: Arc<Mutex<Option<String>>>,
}

impl GpuContext {
    pub fn new() -> Result<GpuContext, GpuError> {
        let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle();
        descriptor.backends = wgpu::Backends::VULKAN | wgpu::Backends::METAL | wgpu::Backends::DX12;
        // Queue-driven stages compute their own dispatch sizes, always within limits; wgpu's
        // validation of them costs an extra dispatch each.
        descriptor.flags = wgpu::InstanceFlags::from_build_config().with_env() - wgpu::InstanceFlags::VALIDATION_INDIRECT_CALL;
        let instance = wgpu::Instance::new(descriptor);
        let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions {
            power_preference: wgpu::PowerPreference::HighPerformance,
            ..Default::default()
        }))
        .map_err(|_| GpuError::NoAdapter)?;
        let adapter_info = adapter.get_info();
        if !adapter.features().contains(STORAGE_TEXTURE_READS) {
            return Err(GpuError::RequestDevice {
                adapter: adapter_info.name.clone(),
                message: "the adapter cannot read storage textures (wgpu's TEXTURE_ADAPTER_SPECIFIC_FORMAT_FEATURES), which hold the scene; render on the CPU with --device cpu".into(),
            });
        }
        let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
            label: Some("strata"),
            // Per-stage GPU timing where the adapter has it (lavapipe does).
            // Subgroup operations where the adapter has them (queue appends then take one atomic
            // a subgroup, docs/perf.md) and STRATA_NO_SUBGROUPS does not turn them off.
            required_features: STORAGE_TEXTURE_READS | (adapter.features() & (TIMESTAMPS | subgroups_wanted())),
            // The defaults are small (8 storage buffers per stage); every adapter Strata targets
            // offers more.
            required_limits: adapter.limits(),
            ..Default::default()
        }))
        .map_err(|e| GpuError::RequestDevice { adapter: adapter_info.name.clone(), message: e.to_string() })?;
        let errors = Arc::new(Mutex::new(Vec::new()));
        let sink = errors.clone();
        device.on_uncaptured_error(Arc::new(move |e: wgpu::Error| sink.lock().unwrap().push((matches!(e, wgpu::Error::OutOfMemory { .. }), e.to_string()))));
        let lost = Arc::new(Mutex::new(None));
        let lost_sink = lost.clone();
        device.set_device_lost_callback(move |reason, message| {
            *lost_sink.lock().unwrap() = Some(if message.is_empty() { format!("{reason:?}") } else { format!("{reason:?}: {message}") });
        });
        Ok(GpuContext { device, queue, adapter_info, errors, lost })
    }

    /// The adapter, its driver's version and the backend, as renders, benches and reports name
    /// them: "llvmpipe (LLVM 15.0.6, 256 bits), driver Mesa 22.3.6 (LLVM 15.0.6), Vulkan".
    pub fn describe(&self) -> String {
        let info = &self.adapter_info;
        let driver = if info.driver_info.is_empty() { &info.driver } else { &info.driver_info };
        if driver.is_empty() { format!("{}, {:?}", info.name, info.backend) } else { format!("{}, driver {driver}, {:?}", info.name, info.backend) }
    }

    /// True when timestamps can be written between dispatches of a compute pass.
    pub fn has_timestamps(&self) -> bool {
        self.device.features().contains(TIMESTAMPS)
    }

    /// Whether the shaders' `#if SUBGROUPS` code runs here (`gpu::shader`).
    pub fn has_subgroups(&self) -> bool {
        self.device.features().contains(wgpu::Features::SUBGROUP)
    }

    /// Errors the device reported since the last call, as one error: the device's loss first,
    /// then running out of memory, then the rest.
    pub fn take_error(&self) -> Result<(), GpuError> {
        let mut errors = self.errors.lock().unwrap();
        if let Some(reason) = self.lost.lock().unwrap().clone() {
            errors.clear();
            return Err(GpuError::DeviceLost(reason));
        }
        if errors.is_empty() {
            return Ok(());
        }
        let out_of_memory = errors.iter().any(|(oom, _)| *oom);
        let message = errors.iter().map(|(_, m)| m.as_str()).collect::<Vec<_>>().join("; ");
        errors.clear();
        Err(if out_of_memory { GpuError::OutOfMemory(message) } else { GpuError::Device(message) })
    }

    /// `message` as this device's error: its loss where it was lost.
    fn failure(&self, message: String) -> GpuError {
        match self.take_error() {
            Err(e @ (GpuError::DeviceLost(_) | GpuError::OutOfMemory(_))) => e,
            _ => GpuError::Device(message),
        }
    }

    pub fn wait(&self) -> Result<(), GpuError> {
        self.device.poll(wgpu::PollType::Wait { submission_index: None, timeout: None }).map_err(|e| self.failure(e.to_string()))?;
        self.take_error()
    }

    /// Composes, validates on the host (errors point into shaders/), and creates a pipeline with
    /// those of the given override constants that the shader declares (wgpu rejects the others),
    /// inside error scopes: a pipeline wgpu or the driver refuses is this call's error, and
    /// leaves the device as it was.
    pub fn create_pipeline(
        &self,
        files: &shader::ShaderFiles,
        entry_file: &str,
        entry_point: &str,
        layout: &wgpu::PipelineLayout,
        constants: &[(&str, f64)],
    ) -> Result<wgpu::ComputePipeline, GpuError> {
        let composed = shader::compose(files, entry_file)?.specialized(self.has_subgroups())?;
        let declared = composed.validate()?.overrides;
        let constants: Vec<(&str, f64)> = constants
            .iter()
            .copied()
            .filter(|(name, _)| declared.iter().any(|(_, o)| o.name.as_deref() == Some(*name)))
            .collect();
        let internal = self.device.push_error_scope(wgpu::ErrorFilter::Internal);
        let validation = self.device.push_error_scope(wgpu::ErrorFilter::Validation);
        let module = self.device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some(entry_file),
            source: wgpu::ShaderSource::Wgsl(composed.source.into()),
        });
        let pipeline = self.device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(entry_point),
            layout: Some(layout),
            module: &module,
            entry_point: Some(entry_point),
            // Workgroup memory (the traversal stack's spill rows) is written before it is read.
            compilation_options: wgpu::PipelineCompilationOptions { constants: &constants, zero_initialize_workgroup_memory: false },
            cache: None,
        });
        let refused = [pollster::block_on(validation.pop()), pollster::block_on(internal.pop())];
        if let Some(e) = refused.into_iter().flatten().next() {
            return Err(GpuError::Pipeline { entry: entry_file.into(), message: e.to_string() });
        }
        Ok(pipeline)
    }

    /// Copies a buffer back to the host (the buffer needs COPY_SRC).
    pub fn read_buffer<T: bytemuck::Pod>(&self, buffer: &wgpu::Buffer, count: usize) -> Result<Vec<T>, GpuError> {
        let mut out = vec![T::zeroed(); count];
        self.read_buffer_into(buffer, &mut out)?;
        Ok(out)
    }

    /// The first `out.len()` elements of `buffer` into `out` (waits for the GPU).
    pub fn read_buffer_into<T: bytemuck::Pod>(&self, buffer: &wgpu::Buffer, out: &mut [T]) -> Result<(), GpuError> {
        if out.is_empty() {
            return Ok(());
        }
        let staging = self.staging_buffer("readback", size_of_val(out) as u64, wgpu::MapMode::Read);
        self.read_buffer_via(buffer, &staging, out)
    }

    /// A host-visible buffer of `size` bytes to copy from the device (`MapMode::Read`) or to it
    /// (`MapMode::Write`), for `read_buffer_via` and `write_buffer_via`.
    pub fn staging_buffer(&self, label: &str, size: u64, mode: wgpu::MapMode) -> wgpu::Buffer {
        let usage = match mode {
            wgpu::MapMode::Read => wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            wgpu::MapMode::Write => wgpu::BufferUsages::MAP_WRITE | wgpu::BufferUsages::COPY_SRC,
        };
        self.device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage, mapped_at_creation: false })
    }

    /// The first `out.len()` elements of `buffer` into `out` through `staging` (a `MapMode::Read`
    /// staging buffer at least as large; waits for the GPU).
    pub fn read_buffer_via<T: bytemuck::Pod>(&self, buffer: &wgpu::Buffer, staging: &wgpu::Buffer, out: &mut [T]) -> Result<(), GpuError> {
        let size = size_of_val(out) as u64;
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(buffer, 0, staging, 0, size);
        self.queue.submit([encoder.finish()]);
        let slice = staging.slice(..size);
        self.map(&slice, wgpu::MapMode::Read)?;
        let view = slice.get_mapped_range().map_err(|e| self.failure(e.to_string()))?;
        bytemuck::cast_slice_mut::<T, u8>(out).copy_from_slice(&view);
        drop(view);
        staging.unmap();
        Ok(())
    }

    /// `data` into the start of `buffer` through `staging` (a `MapMode::Write` staging buffer at
    /// least as large, not in use); waits for the copy.
    pub fn write_buffer_via<T: bytemuck::Pod>(&self, staging: &wgpu::Buffer, buffer: &wgpu::Buffer, data: &[T]) -> Result<(), GpuError> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let slice = staging.slice(..bytes.len() as u64);
        self.map(&slice, wgpu::MapMode::Write)?;
        slice.get_mapped_range_mut().map_err(|e| self.failure(e.to_string()))?.copy_from_slice(bytes);
        staging.unmap();
        let mut encoder = self.device.create_command_encoder(&Default::default());
        encoder.copy_buffer_to_buffer(staging, 0, buffer, 0, bytes.len() as u64);
        self.queue.submit([encoder.finish()]);
        self.wait()
    }

    /// Maps `slice` of a staging buffer for the host (waits for the GPU).
    fn map(&self, slice: &wgpu::BufferSlice, mode: wgpu::MapMode) -> Result<(), GpuError> {
        let (sender, receiver) = std::sync::mpsc::channel();
        slice.map_async(mode, move |r| {
            let _ = sender.send(r);
        });
        self.wait()?;
        receiver
            .recv()
            .map_err(|e| self.failure(e.to_string()))?
            .map_err(|e| self.failure(format!("mapping a staging buffer failed: {e}")))
    }
}

/// Storage buffer initialized from a slice (padded to one element: empty bindings are invalid).
pub fn storage_buffer<T: bytemuck::Pod>(
    device: &wgpu::Device,
    label: &str,
    data: &[T],
    extra_usage: wgpu::BufferUsages,
) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    let zero = [T::zeroed()];
    let contents: &[u8] = if data.is_empty() { bytemuck::cast_slice(&zero) } else { bytemuck::cast_slice(data) };
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage: wgpu::BufferUsages::STORAGE | extra_usage,
    })
}

pub fn uniform_buffer(device: &wgpu::Device, label: &str, contents: &[u8]) -> wgpu::Buffer {
    use wgpu::util::DeviceExt;
    device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
    })
}

/// A bind group layout with one entry per binding, numbered from 0.
pub fn bind_group_layout(device: &wgpu::Device, label: &str, bindings: &[BindingKind]) -> wgpu::BindGroupLayout {
    let numbered: Vec<(u32, BindingKind)> = bindings.iter().enumerate().map(|(i, k)| (i as u32, *k)).collect();
    bind_group_layout_at(device, label, &numbered)
}

/// A bind group layout with the given binding numbers.
pub fn bind_group_layout_at(device: &wgpu::Device, label: &str, bindings: &[(u32, BindingKind)]) -> wgpu::BindGroupLayout {
    let buffer = |ty| wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None };
    let entries: Vec<_> = bindings
        .iter()
        .map(|&(binding, kind)| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: match kind {
                BindingKind::Uniform => buffer(wgpu::BufferBindingType::Uniform),
                BindingKind::ReadOnly => buffer(wgpu::BufferBindingType::Storage { read_only: true }),
                BindingKind::ReadWrite => buffer(wgpu::BufferBindingType::Storage { read_only: false }),
                BindingKind::WordTexture => wgpu::BindingType::StorageTexture {
                    access: wgpu::StorageTextureAccess::ReadOnly,
                    format: wgpu::TextureFormat::Rgba32Uint,
                    view_dimension: wgpu::TextureViewDimension::D2,
                },
            },
            count: None,
        })
        .collect();
    device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some(label), entries: &entries })
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BindingKind {
    Uniform,
    ReadOnly,
    ReadWrite,
    /// A `word_texture` as `texture_storage_2d<rgba32uint, read>`, read with textureLoad.
    WordTexture,
}

/// A bind group with one resource per binding, numbered from 0.
pub fn bind_group(device: &wgpu::Device, label: &str, layout: &wgpu::BindGroupLayout, resources: &[wgpu::BindingResource]) -> wgpu::BindGroup {
    let numbered: Vec<_> = resources.iter().enumerate().map(|(i, r)| (i as u32, r.clone())).collect();
    bind_group_at(device, label, layout, &numbered)
}

pub fn bind_group_at(device: &wgpu::Device, label: &str, layout: &wgpu::BindGroupLayout, resources: &[(u32, wgpu::BindingResource)]) -> wgpu::BindGroup {
    let entries: Vec<_> = resources
        .iter()
        .map(|(binding, resource)| wgpu::BindGroupEntry { binding: *binding, resource: resource.clone() })
        .collect();
    device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some(label), layout, entries: &entries })
}

/// The sampler's inputs (the Poisson pattern) sit at this binding of group 0, after the scene's
/// (`sample_pattern` in `shaders/lib/sampler.wgsl`).
pub const SAMPLE_PATTERN_BINDING: u32 = 9;
/// The distribution tables' binding in group 0 (`distributions` in `shaders/lib/distribution.wgsl`).
pub const DISTRIBUTIONS_BINDING: u32 = 6;

/// The override constants that specialize every shader importing `lib/sampler.wgsl`.
pub fn sampler_constants(sampler: &crate::device_data::sampler_data::SamplerData) -> [(&'static str, f64); 4] {
    [
        ("SAMPLER", sampler.kind.code() as f64),
        ("STRATA", sampler.strata as f64),
        ("POISSON_POINTS", sampler.pattern.len() as f64),
        ("POISSON_FIRST_LEVEL", sampler.first_level as f64),
    ]
}

/// Every override constant a scene's pipelines are specialized with (each shader takes those it
/// declares): the sampler, the pixel filter, Russian roulette and the scene's features.
pub fn scene_constants(scene: &SceneData, features: crate::device_data::features::Features) -> Vec<(&'static str, f64)> {
    let mut constants = sampler_constants(&scene.choices().sampler).to_vec();
    constants.push(("FILTER", scene.choices().filter.code() as f64));
    constants.push(("ROULETTE", if scene.choices().russian_roulette { 1.0 } else { 0.0 }));
    constants.extend(features.constants());
    constants
}

/// `what`, `bytes` long, as one storage binding of this adapter, or the refusal naming the sizes
/// and `advice` (lavapipe's bindings hold 128 MiB).
pub fn check_binding(context: &GpuContext, what: &str, bytes: u64, advice: &str) -> Result<(), GpuError> {
    let limit = context.device.limits().max_storage_buffer_binding_size;
    if bytes <= limit {
        return Ok(());
    }
    Err(GpuError::Device(format!(
        "{what}: {:.1} MiB in one storage binding, more than the {} MiB {} allows; {advice}",
        bytes as f64 / (1u64 << 20) as f64,
        limit >> 20,
        context.adapter_info.name
    )))
}

/// `what`, `bytes` long, as one `word_texture` of this adapter (its rows are at most
/// `max_texture_dimension_2d`), or the refusal naming the sizes and `advice`.
pub fn check_word_texture(context: &GpuContext, what: &str, bytes: u64, advice: &str) -> Result<(), GpuError> {
    let row = 16 * TEXELS_PER_ROW as u64;
    let rows = context.device.limits().max_texture_dimension_2d as u64;
    if bytes.div_ceil(row) <= rows {
        return Ok(());
    }
    let mib = |b: u64| b as f64 / (1u64 << 20) as f64;
    Err(GpuError::Device(format!(
        "{what}: {:.1} MiB in one texture, more than the {:.0} MiB ({rows} rows of {TEXELS_PER_ROW} texels) {} allows; {advice}",
        mib(bytes),
        mib(rows * row),
        context.adapter_info.name
    )))
}

/// Texels per row of a `word_texture`: element i is at (i % width, i / width)
/// (`TEXELS_PER_ROW_LOG2` in `shaders/lib/words.wgsl`).
pub const TEXELS_PER_ROW: usize = 4096;

/// An Rgba32Uint texture holding `bytes` as 16-byte texels (four 32-bit words each), row-major
/// (see `TEXELS_PER_ROW`), zero-padded to whole texels and rows; one zeroed texel when empty.
pub fn word_texture(context: &GpuContext, label: &str, bytes: &[u8]) -> Result<wgpu::Texture, GpuError> {
    use wgpu::util::DeviceExt;
    check_word_texture(context, label, bytes.len() as u64, "render on the CPU with --device cpu")?;
    let elements = bytes.len().div_ceil(16);
    let width = elements.clamp(1, TEXELS_PER_ROW);
    let height = elements.div_ceil(TEXELS_PER_ROW).max(1);
    let mut data = vec![0u8; 16 * width * height];
    data[..bytes.len()].copy_from_slice(bytes);
    Ok(context.device.create_texture_with_data(
        &context.queue,
        &wgpu::TextureDescriptor {
            label: Some(label),
            size: wgpu::Extent3d { width: width as u32, height: height as u32, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: wgpu::TextureFormat::Rgba32Uint,
            usage: wgpu::TextureUsages::STORAGE_BINDING,
            view_formats: &[],
        },
        wgpu::util::TextureDataOrder::LayerMajor,
        &data,
    ))
}

/// Workgroup counts for `threads` threads, in 2D when one dimension's 65535 limit is too few.
pub fn workgroup_grid(threads: u32) -> (u32, u32) {
    let groups = threads.div_ceil(crate::device_data::layouts::WORKGROUP_SIZE).max(1);
    if groups <= 65535 { (groups, 1) } else { (65535, groups.div_ceil(65535)) }
}

/// Bind group 0 (`shaders/lib/scene.wgsl`, `lib/distribution.wgsl`, `lib/sampler.wgsl`): the scene
/// and the sampler's pattern, read-only, uploaded once. Test kernels that trace rays bind it too.
pub fn scene_bind_group(context: &GpuContext, scene: &SceneData) -> Result<(wgpu::BindGroupLayout, wgpu::BindGroup), GpuError> {
    use BindingKind::*;
    let device = &context.device;
    let layout = bind_group_layout(
        device,
        "scene",
        &[Uniform, WordTexture, WordTexture, WordTexture, WordTexture, WordTexture, WordTexture, WordTexture, WordTexture, Uniform],
    );
    // Refused before anything is made, with the sizes, where the adapter's textures are smaller.
    let texture_advice = "use smaller textures (each texel takes 16 bytes, its mip levels a third more), or render on the CPU with --device cpu";
    check_word_texture(context, "the scene's textures", size_of_val(scene.scene.texels.as_slice()) as u64, texture_advice)?;
    let scene_params = uniform_buffer(device, "scene params", bytemuck::bytes_of(&scene.params));
    let shading: Vec<u8> = [bytemuck::cast_slice(&scene.scene.triangle_shading), bytemuck::cast_slice(&scene.scene.corner_attributes)].concat();
    // Bindings 1 to 8, in order (shaders/lib/scene.wgsl).
    let word_textures = [
        ("bvh nodes", bytemuck::cast_slice(&scene.scene.nodes)),
        ("triangle vertices", bytemuck::cast_slice(&scene.scene.triangle_vertices)),
        ("triangle shading", shading.as_slice()),
        ("materials", bytemuck::cast_slice(&scene.scene.materials)),
        ("lights", bytemuck::cast_slice(&scene.scene.lights)),
        ("the light and environment distributions", bytemuck::cast_slice(&scene.distributions)),
        ("texture descriptions", bytemuck::cast_slice(&scene.scene.textures)),
        ("the scene's textures", bytemuck::cast_slice(&scene.scene.texels)),
    ]
    .iter()
    .map(|(label, bytes)| word_texture(context, label, bytes).map(|t| t.create_view(&Default::default())))
    .collect::<Result<Vec<_>, _>>()?;
    let pattern = uniform_buffer(device, "sample pattern", bytemuck::cast_slice(&scene.choices().sampler.pattern_uniform()));
    let mut resources = vec![scene_params.as_entire_binding()];
    resources.extend(word_textures.iter().map(wgpu::BindingResource::TextureView));
    resources.push(pattern.as_entire_binding());
    let group = bind_group(device, "scene", &layout, &resources);
    Ok((layout, group))
}
