//! The GPU wavefront path tracer: one compute dispatch per stage, over queues in storage buffers.
//! Reading `record_batch` tells the whole story of a batch; each stage is the WGSL file of the
//! same name in `shaders/wavefront/` and the function of the same name in `cpu::wavefront`.

use crate::device_data::layouts::*;
use crate::gpu::shader::ShaderFiles;
use crate::device_data::features::Features;
use crate::gpu::{
    BindingKind, GpuContext, GpuError, bind_group, bind_group_layout, scene_constants, uniform_buffer,
    workgroup_grid,
};
use crate::device_data::scene_data::SceneData;

/// The stages, in dispatch order. Each is `shaders/wavefront/<name>.wgsl` with an entry point of
/// that name, and `cpu::wavefront::<name>` on the CPU.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    GenerateCameraRays,
    IntersectClosest,
    PrepareShading,
    HandleEscapedRays,
    Shade,
    PrepareTracing,
    TraceShadowRays,
    Accumulate,
}

pub const STAGES: [Stage; 8] = [
    Stage::GenerateCameraRays,
    Stage::IntersectClosest,
    Stage::PrepareShading,
    Stage::HandleEscapedRays,
    Stage::Shade,
    Stage::PrepareTracing,
    Stage::TraceShadowRays,
    Stage::Accumulate,
];

impl Stage {
    pub fn name(self) -> &'static str {
        match self {
            Stage::GenerateCameraRays => "generate_camera_rays",
            Stage::IntersectClosest => "intersect_closest",
            Stage::PrepareShading => "prepare_shading",
            Stage::HandleEscapedRays => "handle_escaped_rays",
            Stage::Shade => "shade",
            Stage::PrepareTracing => "prepare_tracing",
            Stage::TraceShadowRays => "trace_shadow_rays",
            Stage::Accumulate => "accumulate",
        }
    }

    /// The prepare stages write the indirect dispatch arguments (bind group 2).
    fn writes_dispatch_arguments(self) -> bool {
        matches!(self, Stage::PrepareShading | Stage::PrepareTracing)
    }
}

enum Dispatch {
    Threads(u32),
    Single,
    Indirect(u64),
}

fn stage_file(stage: Stage) -> String {
    format!("wavefront/{}.wgsl", stage.name())
}

fn create_stage_pipeline(context: &GpuContext, shaders: &ShaderFiles, stage: Stage, layouts: &[wgpu::PipelineLayout; 2], constants: &[(&str, f64)]) -> Result<wgpu::ComputePipeline, GpuError> {
    let layout = &layouts[stage.writes_dispatch_arguments() as usize];
    context.create_pipeline(shaders, &stage_file(stage), stage.name(), layout, constants)
}

/// The megakernel's `entry` (it or its tally), on the stages' layout.
fn create_megakernel_pipeline(context: &GpuContext, shaders: &ShaderFiles, entry: &str, layouts: &[wgpu::PipelineLayout; 2], constants: &[(&str, f64)]) -> Result<wgpu::ComputePipeline, GpuError> {
    context.create_pipeline(shaders, MEGAKERNEL_FILE, entry, &layouts[0], constants)
}

pub struct Wavefront {
    /// One pipeline per stage the integrator dispatches, indexed by `Stage as usize` (the
    /// megakernel's batches dispatch only `accumulate` of them).
    pipelines: Vec<Option<wgpu::ComputePipeline>>,
    /// Of the stages, and of those that write dispatch arguments; with the override constants,
    /// what a reload needs to recreate a stage's pipeline.
    layouts: [wgpu::PipelineLayout; 2],
    constants: Vec<(&'static str, f64)>,
    scene_group: wgpu::BindGroup,
    state_group: wgpu::BindGroup,
    /// `state_group`'s layout, to bind the state again when a buffer is replaced (the path slots
    /// as batches grow, the sample list).
    state_layout: wgpu::BindGroupLayout,
    dispatch_group: wgpu::BindGroup,
    pass_params: wgpu::Buffer,
    queues: wgpu::Buffer,
    /// `path_slot_buffers`, replaced when a batch needs more slots.
    path_slots: [wgpu::Buffer; 6],
    film: wgpu::Buffer,
    /// Host-visible copies of the film (upload, readback), made when a first tile is copied
    /// and kept: buffers made anew for every tile cost more in page faults than the copies do.
    tile_staging: Option<[wgpu::Buffer; 2]>,
    /// (pixel, first sample) of the pixels adaptive sampling still feeds, or the samples of a
    /// `LIST_SAMPLES` batch; it grows for the latter.
    pixel_list: wgpu::Buffer,
    dispatch_args: wgpu::Buffer,
    /// Paths one batch can hold.
    pub queue_capacity: u32,
    /// Path slots allocated so far: as many as the first pass needs, else `queue_capacity`.
    slots: u32,
    pixel_count: u32,
    /// Stages a scene does not need are not dispatched.
    features: Features,
    profiler: Option<Profiler>,
    /// The megakernel and its tally (`shaders/wavefront/megakernel.wgsl`), which replace every
    /// stage but `accumulate` where the integrator is the megakernel.
    megakernel: Option<[wgpu::ComputePipeline; 2]>,
}

crate::choices! {
    /// How a batch's paths are traced on the GPU (`--integrator`, `integrator.gpu`).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum Integrator {
        /// The one measured faster on the adapter's kind (`Integrator::resolve`; the default).
        #[default]
        Auto = "auto",
        /// One dispatch per stage over queues of rays.
        Wavefront = "wavefront",
        /// One dispatch that follows each path to its end, the same functions in registers.
        Megakernel = "megakernel",
    }
}

impl Integrator {
    /// `Auto` made concrete for an adapter of `kind`, from `strata bench --only throughput`
    /// (docs/perf.md, "The two integrators again, the setup apart"); the others as they are.
    pub fn resolve(self, kind: wgpu::DeviceType) -> Integrator {
        match (self, kind) {
            // lavapipe, which wgpu reports as a CPU: the megakernel's passes ran 1.05x to 1.11x
            // the wavefront's speed on Mesa 25.0.7 and 22.3.6 (its setup, one large pipeline,
            // takes 0.13 s longer).
            (Integrator::Auto, wgpu::DeviceType::Cpu) => Integrator::Megakernel,
            // Discrete GPUs keep the wavefront (Laine, Karras and Aila 2013); no other kind has
            // been measured yet.
            (Integrator::Auto, _) => Integrator::Wavefront,
            (chosen, _) => chosen,
        }
    }
}

const MEGAKERNEL_FILE: &str = "wavefront/megakernel.wgsl";
/// Its entry points: the kernel and its tally of the batch's rays.
const MEGAKERNEL_ENTRIES: [&str; 2] = ["megakernel", "megakernel_tally"];
/// Threads of a megakernel dispatch (at most): enough workgroups to keep every core busy to the
/// end of the pool of paths.
const MEGAKERNEL_THREADS: u32 = 1 << 14;

/// A storage buffer of `size` bytes, zeroed (by wgpu) before its first use.
fn zeroed(device: &wgpu::Device, label: &str, size: u64, extra_usage: wgpu::BufferUsages) -> wgpu::Buffer {
    device.create_buffer(&wgpu::BufferDescriptor { label: Some(label), size, usage: wgpu::BufferUsages::STORAGE | extra_usage, mapped_at_creation: false })
}

/// Where the path states are among `path_slot_buffers`.
const PATH_STATES: usize = 5;

/// `state.wgsl`'s buffers of `slots` path slots (bindings 2 to 7): rays (two queues), hits, the
/// hit and escaped queues, shadow rays and path states.
fn path_slot_buffers(device: &wgpu::Device, slots: u32) -> [wgpu::Buffer; 6] {
    let slots = slots as u64;
    let buffer = |label: &str, size: u64, extra_usage: wgpu::BufferUsages| zeroed(device, label, size, extra_usage);
    let none = wgpu::BufferUsages::empty();
    [
        buffer("rays", 2 * slots * size_of::<RayWorkItem>() as u64, none),
        buffer("hits", slots * size_of::<Hit>() as u64, none),
        buffer("hit queue", slots * 4, none),
        buffer("escaped queue", slots * 4, none),
        buffer("shadow rays", slots * size_of::<ShadowRayWorkItem>() as u64, none),
        // Read back for comparisons of single paths (`read_paths`).
        buffer("paths", slots * size_of::<PathState>() as u64, wgpu::BufferUsages::COPY_SRC),
    ]
}

/// `state.wgsl`'s bind group: pass parameters and queue counters, the path slots, the film and
/// the pixel list, in binding order.
fn state_bind_group(device: &wgpu::Device, layout: &wgpu::BindGroupLayout, before: [&wgpu::Buffer; 2], path_slots: &[wgpu::Buffer; 6], after: [&wgpu::Buffer; 2]) -> wgpu::BindGroup {
    let buffers: Vec<&wgpu::Buffer> = before.into_iter().chain(path_slots).chain(after).collect();
    bind_group(device, "wavefront state", layout, &buffers.iter().map(|b| b.as_entire_binding()).collect::<Vec<_>>())
}

/// The film's staging buffers (upload, readback), made on first use.
fn tile_staging<'a>(kept: &'a mut Option<[wgpu::Buffer; 2]>, film: &wgpu::Buffer, context: &GpuContext) -> &'a [wgpu::Buffer; 2] {
    kept.get_or_insert_with(|| [wgpu::MapMode::Write, wgpu::MapMode::Read].map(|mode| context.staging_buffer("film tile staging", film.size(), mode)))
}

/// GPU time per stage from timestamp queries written around every dispatch.
struct Profiler {
    queries: wgpu::QuerySet,
    resolved: wgpu::Buffer,
    capacity: u32,
    /// What each dispatch recorded in the last batch ran.
    dispatches: Vec<Timed>,
    /// Per stage, in `STAGES` order.
    nanoseconds: [f64; 8],
    /// The megakernel's dispatches (it and its tally).
    megakernel_nanoseconds: f64,
}

/// What a timed dispatch runs: a stage, or the megakernel or its tally.
#[derive(Clone, Copy)]
enum Timed {
    Stage(Stage),
    Megakernel,
    Tally,
}

impl Wavefront {
    /// A wavefront whose film holds `film_pixels` pixels: the whole image's, or one tile's
    /// (`render::tiles`, at most `most_film_pixels`).
    /// `integrator` traces its batches (`Auto` resolved for the context's adapter); only its
    /// pipelines are compiled.
    pub fn new(context: &GpuContext, scene: &SceneData, shaders: &ShaderFiles, film_pixels: u32, queue_capacity: u32, integrator: Integrator) -> Result<Wavefront, GpuError> {
        Self::with_features(context, scene, Features::of(scene), shaders, film_pixels, queue_capacity, integrator)
    }

    /// The most pixels a film tile may hold on this device: its film (and the adaptive pixel
    /// list, 8 bytes a pixel) must fit in one storage binding and one buffer.
    pub fn most_film_pixels(context: &GpuContext) -> u32 {
        let limits = context.device.limits();
        let bytes = limits.max_storage_buffer_binding_size.min(limits.max_buffer_size);
        (bytes / size_of::<FilmPixel>() as u64).min(u32::MAX as u64) as u32
    }

    /// With the code and stages of `features` as well as the scene's own (which render the same,
    /// bit for bit: the extra code finds nothing to do).
    pub fn with_features(
        context: &GpuContext,
        scene: &SceneData,
        features: Features,
        shaders: &ShaderFiles,
        film_pixels: u32,
        queue_capacity: u32,
        integrator: Integrator,
    ) -> Result<Wavefront, GpuError> {
        let features = features.union(Features::of(scene));
        let device = &context.device;
        use BindingKind::*;
        let (scene_layout, scene_group) = crate::gpu::scene_bind_group(context, scene)?;
        let state_layout = bind_group_layout(device, "wavefront state", &[Uniform, ReadWrite, ReadWrite, ReadWrite, ReadWrite, ReadWrite, ReadWrite, ReadWrite, ReadWrite, ReadOnly]);
        let dispatch_layout = bind_group_layout(device, "dispatch arguments", &[ReadWrite]);
        let stage_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("stage"),
            bind_group_layouts: &[Some(&scene_layout), Some(&state_layout)],
            immediate_size: 0,
        });
        let prepare_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("prepare"),
            bind_group_layouts: &[Some(&scene_layout), Some(&state_layout), Some(&dispatch_layout)],
            immediate_size: 0,
        });
        let constants = scene_constants(scene, features);
        let layouts = [stage_layout, prepare_layout];
        let megakernel = integrator.resolve(context.adapter_info.device_type) == Integrator::Megakernel;
        let dispatched = |stage: Stage| !megakernel || stage == Stage::Accumulate;
        // Compiled on threads of their own: the driver's compiler (LLVM on lavapipe) is most of a
        // cold start, and error scopes are per thread.
        let (pipelines, megakernel) = std::thread::scope(|scope| {
            let (layouts, constants) = (&layouts, &constants);
            let compiling: Vec<_> = STAGES.iter().map(|&stage| dispatched(stage).then(|| scope.spawn(move || create_stage_pipeline(context, shaders, stage, layouts, constants)))).collect();
            let kernels = megakernel.then(|| MEGAKERNEL_ENTRIES.map(|entry| scope.spawn(move || create_megakernel_pipeline(context, shaders, entry, layouts, constants))));
            let join = |c: std::thread::ScopedJoinHandle<'_, Result<wgpu::ComputePipeline, GpuError>>| c.join().expect("pipeline compilation panicked");
            let pipelines = compiling.into_iter().map(|c| c.map(join).transpose()).collect::<Result<Vec<_>, _>>()?;
            let megakernel = match kernels {
                Some([kernel, tally]) => Some([join(kernel)?, join(tally)?]),
                None => None,
            };
            Ok::<_, GpuError>((pipelines, megakernel))
        })?;

        let zeroed = |label: &str, size: u64, usage: wgpu::BufferUsages| zeroed(device, label, size, usage);
        let copy = wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
        let pixel_count = film_pixels;
        // The film is one storage binding (lavapipe's hold about 1.6 M pixels); the renderer
        // splits larger images into tiles that fit.
        let most = Self::most_film_pixels(context);
        crate::gpu::check_binding(
            context,
            &format!("a film of {pixel_count} pixels ({} bytes a pixel)", size_of::<FilmPixel>()),
            pixel_count as u64 * size_of::<FilmPixel>() as u64,
            &format!("a film tile holds at most {most} pixels on this GPU (`render::tiles` splits larger images)"),
        )?;
        let pass_params = uniform_buffer(device, "pass params", bytemuck::bytes_of(&PassParams::default()));
        let queues = zeroed("queue counters", size_of::<QueueCounters>() as u64, copy);
        // A first pass traces one sample per pixel: a full batch's slots are allocated when a pass
        // needs them, since lavapipe's zeroing of them (168 MiB by default) takes longer than a
        // first 256x256 pass does (docs/perf.md).
        let slots = queue_capacity.min(pixel_count);
        let path_slots = path_slot_buffers(device, slots);
        let film = zeroed("film", pixel_count as u64 * size_of::<FilmPixel>() as u64, copy);
        let dispatch_args = zeroed("dispatch arguments", DISPATCH_ARGS_SIZE, wgpu::BufferUsages::INDIRECT | copy);
        let pixel_list = zeroed("pixel list", pixel_count as u64 * 8, copy);
        let state_group = state_bind_group(device, &state_layout, [&pass_params, &queues], &path_slots, [&film, &pixel_list]);
        let dispatch_group = bind_group(device, "dispatch arguments", &dispatch_layout, &[dispatch_args.as_entire_binding()]);
        context.take_error()?;
        Ok(Wavefront {
            pipelines,
            layouts,
            constants,
            scene_group,
            state_group,
            state_layout,
            dispatch_group,
            pass_params,
            queues,
            path_slots,
            film,
            tile_staging: None,
            pixel_list,
            dispatch_args,
            queue_capacity,
            slots,
            pixel_count,
            features,
            profiler: None,
            megakernel,
        })
    }

    /// The megakernel and its tally again, for a reload.
    fn create_megakernel(&self, context: &GpuContext, shaders: &ShaderFiles) -> Result<[wgpu::ComputePipeline; 2], GpuError> {
        let [kernel, tally] = MEGAKERNEL_ENTRIES.map(|entry| create_megakernel_pipeline(context, shaders, entry, &self.layouts, &self.constants));
        Ok([kernel?, tally?])
    }

    /// Recreates the pipeline of every stage whose composed source includes one of `changed`
    /// (paths under the shader folder), each validated by naga and created inside error scopes;
    /// swaps them in only if all succeed. The number replaced.
    pub fn reload(&mut self, context: &GpuContext, shaders: &ShaderFiles, changed: &[String]) -> Result<usize, GpuError> {
        let mut replaced = Vec::new();
        for &stage in STAGES.iter().filter(|&&stage| self.pipelines[stage as usize].is_some()) {
            let composed = crate::gpu::shader::compose(shaders, &stage_file(stage))?;
            if composed.files.iter().any(|f| changed.contains(f)) {
                replaced.push((stage as usize, create_stage_pipeline(context, shaders, stage, &self.layouts, &self.constants)?));
            }
        }
        let megakernel = match self.megakernel {
            Some(_) if crate::gpu::shader::compose(shaders, MEGAKERNEL_FILE)?.files.iter().any(|f| changed.contains(f)) => Some(self.create_megakernel(context, shaders)?),
            _ => None,
        };
        let count = replaced.len() + megakernel.is_some() as usize;
        for (index, pipeline) in replaced {
            self.pipelines[index] = Some(pipeline);
        }
        if megakernel.is_some() {
            self.megakernel = megakernel;
        }
        Ok(count)
    }

    /// Replaces the film (a resumed render's, or the tile about to be rendered).
    pub fn write_film(&self, context: &GpuContext, film: &[FilmPixel]) {
        context.queue.write_buffer(&self.film, 0, bytemuck::cast_slice(film));
    }

    /// Empties the film (and the ray counters) for a render that starts again.
    pub fn clear_film(&self, context: &GpuContext) {
        let mut encoder = context.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("clear film") });
        encoder.clear_buffer(&self.film, 0, None);
        encoder.clear_buffer(&self.queues, 0, None);
        context.queue.submit([encoder.finish()]);
    }

    /// The pixels that batches with `listed_pixels` sample: (pixel, first sample) each.
    pub fn set_pixel_list(&self, context: &GpuContext, pixels: &[[u32; 2]]) {
        assert!(pixels.len() <= self.pixel_count as usize);
        context.queue.write_buffer(&self.pixel_list, 0, bytemuck::cast_slice(pixels));
    }

    /// Binds the state buffers again, after one of them was replaced.
    fn rebind_state(&mut self, device: &wgpu::Device) {
        self.state_group = state_bind_group(device, &self.state_layout, [&self.pass_params, &self.queues], &self.path_slots, [&self.film, &self.pixel_list]);
    }

    /// The samples that batches with `LIST_SAMPLES` trace (the list grows as needed).
    pub fn set_sample_list(&mut self, context: &GpuContext, samples: &[ListedSample]) {
        let bytes: &[u8] = bytemuck::cast_slice(samples);
        if bytes.len() as u64 > self.pixel_list.size() {
            let usage = wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST;
            // Grown by doubling: a refinement's rounds grow as its pixels take more samples.
            let size = (bytes.len() as u64).next_power_of_two();
            self.pixel_list = context.device.create_buffer(&wgpu::BufferDescriptor { label: Some("sample list"), size, usage, mapped_at_creation: false });
            self.rebind_state(&context.device);
        }
        context.queue.write_buffer(&self.pixel_list, 0, bytes);
    }

    /// Queues one batch of paths (at most `queue_capacity`) on the GPU; `wait` to finish it.
    pub fn submit_batch(&mut self, context: &GpuContext, pass: &PassParams) -> Result<(), GpuError> {
        // The entries of the pixel list, or the pixels of the film tile, the batch covers.
        let first = match pass.listed_pixels {
            0 => pass.first_pixel.checked_sub(pass.tile_first_pixel),
            _ => Some(pass.first_pixel),
        };
        let fits = first.is_some_and(|first| first as u64 + pass.pixel_count as u64 <= self.pixel_count as u64);
        assert!(pass.path_count <= self.queue_capacity && (pass.listed_pixels == LIST_SAMPLES || fits));
        if pass.path_count > self.slots {
            self.slots = self.queue_capacity;
            self.path_slots = path_slot_buffers(&context.device, self.slots);
            self.rebind_state(&context.device);
        }
        let pass = &PassParams { queue_capacity: self.slots, ..*pass };
        let queue = &context.queue;
        queue.write_buffer(&self.pass_params, 0, bytemuck::bytes_of(pass));
        // Reset the per-batch counters; the ray statistics after them keep accumulating.
        let counters = [0u32, pass.path_count, 0, 0, 0, 0];
        queue.write_buffer(&self.queues, 0, bytemuck::cast_slice(&counters));
        let mut args = [0u32; (DISPATCH_ARGS_SIZE / 4) as usize];
        args[(DISPATCH_INTERSECT / 4) as usize..][..3].copy_from_slice(&[workgroup_grid(pass.path_count).0, 1, 1]);
        queue.write_buffer(&self.dispatch_args, 0, bytemuck::cast_slice(&args));
        let mut encoder = context.device.create_command_encoder(&Default::default());
        self.record_batch(&mut encoder, pass);
        queue.submit([encoder.finish()]);
        if self.profiler.is_some() {
            self.collect_timestamps(context)?;
        }
        Ok(())
    }

    /// From now on, time every dispatch (for batches up to `max_depth`); see `stage_times`.
    pub fn enable_profiling(&mut self, context: &GpuContext, max_depth: u32) -> Result<(), GpuError> {
        if !context.has_timestamps() {
            return Err(GpuError::Device(format!("{} has no timestamp queries", context.adapter_info.name)));
        }
        let capacity = 2 * (2 + 6 * (max_depth + 1));
        self.profiler = Some(Profiler {
            queries: context.device.create_query_set(&wgpu::QuerySetDescriptor {
                label: Some("stage timestamps"),
                ty: wgpu::QueryType::Timestamp,
                count: capacity,
            }),
            resolved: context.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some("resolved timestamps"),
                size: capacity as u64 * 8,
                usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
                mapped_at_creation: false,
            }),
            capacity,
            dispatches: Default::default(),
            nanoseconds: Default::default(),
            megakernel_nanoseconds: 0.0,
        });
        context.take_error()
    }

    fn record_batch(&mut self, encoder: &mut wgpu::CommandEncoder, pass: &PassParams) {
        let mut cp = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("batch"), timestamp_writes: None });
        cp.set_bind_group(0, &self.scene_group, &[]);
        cp.set_bind_group(1, &self.state_group, &[]);
        cp.set_bind_group(2, &self.dispatch_group, &[]);
        let mut dispatches = Vec::new();
        let mut run = |cp: &mut wgpu::ComputePass, timed: Timed, size: Dispatch| {
            let query = 2 * dispatches.len() as u32;
            let profiler = self.profiler.as_ref().filter(|p| query + 2 <= p.capacity);
            if let Some(p) = profiler {
                cp.write_timestamp(&p.queries, query);
            }
            let pipeline = match (timed, &self.megakernel) {
                (Timed::Stage(stage), _) => self.pipelines[stage as usize].as_ref().expect("the integrator's stages are compiled"),
                (Timed::Megakernel, Some([kernel, _])) => kernel,
                (Timed::Tally, Some([_, tally])) => tally,
                (_, None) => unreachable!("the megakernel is dispatched only once made"),
            };
            cp.set_pipeline(pipeline);
            match size {
                Dispatch::Threads(n) => {
                    let (x, y) = workgroup_grid(n);
                    cp.dispatch_workgroups(x, y, 1);
                }
                Dispatch::Single => cp.dispatch_workgroups(1, 1, 1),
                Dispatch::Indirect(offset) => cp.dispatch_workgroups_indirect(&self.dispatch_args, offset),
            }
            if let Some(p) = profiler {
                cp.write_timestamp(&p.queries, query + 1);
                dispatches.push(timed);
            }
        };
        use Dispatch::*;
        let stage = Timed::Stage;
        if self.megakernel.is_some() {
            // Fewer threads than paths: each traces every stride-th one.
            run(&mut cp, Timed::Megakernel, Threads(pass.path_count.min(MEGAKERNEL_THREADS)));
            run(&mut cp, Timed::Tally, Single);
        } else {
            run(&mut cp, stage(Stage::GenerateCameraRays), Threads(pass.path_count));
            for depth in 0..=pass.max_depth {
                run(&mut cp, stage(Stage::IntersectClosest), Indirect(DISPATCH_INTERSECT));
                run(&mut cp, stage(Stage::PrepareShading), Single);
                if self.features.environment {
                    run(&mut cp, stage(Stage::HandleEscapedRays), Indirect(DISPATCH_ESCAPED));
                }
                run(&mut cp, stage(Stage::Shade), Indirect(DISPATCH_SHADE));
                if depth == pass.max_depth {
                    break; // the last depth only adds emission
                }
                run(&mut cp, stage(Stage::PrepareTracing), Single);
                if self.features.light_sampling {
                    run(&mut cp, stage(Stage::TraceShadowRays), Indirect(DISPATCH_SHADOW));
                }
            }
        }
        if pass.listed_pixels != LIST_SAMPLES {
            run(&mut cp, stage(Stage::Accumulate), Threads(pass.pixel_count));
        }
        drop(cp);
        if let Some(p) = &mut self.profiler {
            let count = 2 * dispatches.len() as u32;
            if count > 0 {
                encoder.resolve_query_set(&p.queries, 0..count, &p.resolved, 0);
            }
            p.dispatches = dispatches;
        }
    }

    /// Adds the last batch's timestamps to the per-stage totals (waits for the GPU).
    fn collect_timestamps(&mut self, context: &GpuContext) -> Result<(), GpuError> {
        let Some(p) = &mut self.profiler else { return Ok(()) };
        let ticks: Vec<u64> = context.read_buffer(&p.resolved, 2 * p.dispatches.len())?;
        let period = context.queue.get_timestamp_period() as f64;
        for (i, &timed) in p.dispatches.iter().enumerate() {
            let nanoseconds = ticks[2 * i + 1].saturating_sub(ticks[2 * i]) as f64 * period;
            match timed {
                Timed::Stage(stage) => p.nanoseconds[stage as usize] += nanoseconds,
                Timed::Megakernel | Timed::Tally => p.megakernel_nanoseconds += nanoseconds,
            }
        }
        Ok(())
    }

    /// GPU time per stage (in `STAGES` order) since profiling was enabled; the wavefront's only
    /// (the megakernel runs every stage but `accumulate` in one dispatch).
    pub fn stage_times(&self) -> Option<[std::time::Duration; 8]> {
        let p = self.profiler.as_ref().filter(|_| self.megakernel.is_none())?;
        Some(p.nanoseconds.map(|ns| std::time::Duration::from_nanos(ns as u64)))
    }

    /// GPU time of every dispatch since profiling was enabled, with either integrator.
    pub fn gpu_time(&self) -> Option<std::time::Duration> {
        let p = self.profiler.as_ref()?;
        Some(std::time::Duration::from_nanos((p.nanoseconds.iter().sum::<f64>() + p.megakernel_nanoseconds) as u64))
    }

    pub fn read_film(&self, context: &GpuContext) -> Result<Vec<FilmPixel>, GpuError> {
        context.read_buffer(&self.film, self.pixel_count as usize)
    }

    /// The film becomes `tile` (at most the film's pixels), through the kept staging buffers;
    /// waits for the copy.
    pub fn upload_tile(&mut self, context: &GpuContext, tile: &[FilmPixel]) -> Result<(), GpuError> {
        let [upload, _] = tile_staging(&mut self.tile_staging, &self.film, context);
        context.write_buffer_via(upload, &self.film, tile)
    }

    /// The film's first `out.len()` pixels into `out` (a tile's place in the host's film),
    /// through the kept staging buffers; waits for the GPU.
    pub fn download_tile(&mut self, context: &GpuContext, out: &mut [FilmPixel]) -> Result<(), GpuError> {
        let [_, readback] = tile_staging(&mut self.tile_staging, &self.film, context);
        context.read_buffer_via(&self.film, readback, out)
    }


    /// Every path of the last batch, in path order (for GPU-vs-CPU comparisons of single paths).
    pub fn read_paths(&self, context: &GpuContext, count: u32) -> Result<Vec<PathState>, GpuError> {
        context.read_buffer(&self.path_slots[PATH_STATES], count as usize)
    }

    pub fn read_counters(&self, context: &GpuContext) -> Result<QueueCounters, GpuError> {
        Ok(context.read_buffer::<QueueCounters>(&self.queues, 1)?[0])
    }
}
