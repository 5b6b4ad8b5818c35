//! Runs one WGSL test entry point (`shaders/test/*.wgsl`) over an input buffer and returns its
//! output buffer, so single shader functions can be checked against their Rust twins. The test
//! shader binds `inputs` at @group(0) @binding(0) and `outputs` at @group(0) @binding(1); shaders
//! that import `lib/sampler.wgsl` also get the sampler's pattern and override constants, and
//! those that import `lib/distribution.wgsl` the distribution tables.

use super::shader::ShaderFiles;
use super::{
    BindingKind, DISTRIBUTIONS_BINDING, GpuContext, GpuError, SAMPLE_PATTERN_BINDING, bind_group_at, bind_group_layout_at, sampler_constants,
    storage_buffer, uniform_buffer,
};
use crate::device_data::sampler_data::SamplerData;

/// What a test kernel reads besides its inputs.
#[derive(Clone, Debug)]
pub struct KernelData {
    pub sampler: SamplerData,
    /// Distribution tables (`device_data::distributions`), at binding 6.
    pub distributions: Vec<u32>,
    /// Invocations to run (workgroups of 64, laid out in 2D past 65535 of them); one per input
    /// element when None.
    pub threads: Option<u32>,
}

impl Default for KernelData {
    fn default() -> Self {
        KernelData { sampler: SamplerData::default(), distributions: vec![0, 0], threads: None }
    }
}

/// A test kernel's pipeline and bind group 0: inputs, outputs, the distribution tables and the
/// sample pattern.
struct TestKernel {
    pipeline: wgpu::ComputePipeline,
    group: wgpu::BindGroup,
    output: wgpu::Buffer,
}

impl TestKernel {
    fn new<I: bytemuck::Pod, O: bytemuck::Pod>(
        context: &GpuContext,
        entry_file: &str,
        entry_point: &str,
        inputs: &[I],
        outputs: &[O],
        data: &KernelData,
    ) -> Result<TestKernel, GpuError> {
        let device = &context.device;
        let layout = bind_group_layout_at(
            device,
            "test",
            &[
                (0, BindingKind::ReadOnly),
                (1, BindingKind::ReadWrite),
                (DISTRIBUTIONS_BINDING, BindingKind::WordTexture),
                (SAMPLE_PATTERN_BINDING, BindingKind::Uniform),
            ],
        );
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("test"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let constants = sampler_constants(&data.sampler);
        let pipeline = context.create_pipeline(&ShaderFiles::Embedded, entry_file, entry_point, &pipeline_layout, &constants)?;
        let input = storage_buffer(device, "test inputs", inputs, wgpu::BufferUsages::empty());
        let output = storage_buffer(device, "test outputs", outputs, wgpu::BufferUsages::COPY_SRC);
        let pattern = uniform_buffer(device, "sample pattern", bytemuck::cast_slice(&data.sampler.pattern_uniform()));
        let distributions = super::word_texture(context, "distributions", bytemuck::cast_slice(&data.distributions))?.create_view(&Default::default());
        let group = bind_group_at(
            device,
            "test",
            &layout,
            &[
                (0, input.as_entire_binding()),
                (1, output.as_entire_binding()),
                (DISTRIBUTIONS_BINDING, wgpu::BindingResource::TextureView(&distributions)),
                (SAMPLE_PATTERN_BINDING, pattern.as_entire_binding()),
            ],
        );
        Ok(TestKernel { pipeline, group, output })
    }
}

/// `repeats` dispatches of `threads` invocations in one submission, waited for.
fn dispatch(context: &GpuContext, pipeline: &wgpu::ComputePipeline, groups: &[&wgpu::BindGroup], threads: u32, repeats: u32) -> Result<(), GpuError> {
    let mut encoder = context.device.create_command_encoder(&Default::default());
    {
        let mut pass = encoder.begin_compute_pass(&Default::default());
        pass.set_pipeline(pipeline);
        for (i, group) in groups.iter().enumerate() {
            pass.set_bind_group(i as u32, *group, &[]);
        }
        let (x, y) = super::workgroup_grid(threads);
        for _ in 0..repeats {
            pass.dispatch_workgroups(x, y, 1);
        }
    }
    context.queue.submit([encoder.finish()]);
    context.wait()
}

/// Output elements are pre-filled with `sentinel`, so an element the shader never wrote shows up.
pub fn run_test_kernel<I: bytemuck::Pod, O: bytemuck::Pod>(
    context: &GpuContext,
    entry_file: &str,
    entry_point: &str,
    inputs: &[I],
    output_count: usize,
    sentinel: O,
    data: &KernelData,
) -> Result<Vec<O>, GpuError> {
    let kernel = TestKernel::new(context, entry_file, entry_point, inputs, &vec![sentinel; output_count], data)?;
    dispatch(context, &kernel.pipeline, &[&kernel.group], data.threads.unwrap_or(inputs.len() as u32), 1)?;
    context.read_buffer(&kernel.output, output_count)
}

/// Wall time of `repeats` dispatches of a test kernel over `threads` invocations (after one
/// untimed dispatch that compiles it), for benchmarks: outputs are `threads` u32.
pub fn time_test_kernel(
    context: &GpuContext,
    entry_file: &str,
    entry_point: &str,
    inputs: &[u32],
    threads: u32,
    repeats: u32,
    data: &KernelData,
) -> Result<std::time::Duration, GpuError> {
    let kernel = TestKernel::new(context, entry_file, entry_point, inputs, &vec![0u32; threads as usize], data)?;
    dispatch(context, &kernel.pipeline, &[&kernel.group], threads, 1)?;
    let start = std::time::Instant::now();
    dispatch(context, &kernel.pipeline, &[&kernel.group], threads, repeats)?;
    Ok(start.elapsed())
}

/// Runs a test entry point with the scene bound as bind group 0 (as the renderer binds it) and
/// `inputs` / `outputs` at @group(1) @binding(0) and @binding(1): for kernels that trace rays.
pub fn run_scene_kernel<I: bytemuck::Pod, O: bytemuck::Pod>(
    context: &GpuContext,
    scene: &crate::device_data::scene_data::SceneData,
    entry_file: &str,
    entry_point: &str,
    inputs: &[I],
    output_count: usize,
    sentinel: O,
) -> Result<Vec<O>, GpuError> {
    let device = &context.device;
    let (scene_layout, scene_group) = super::scene_bind_group(context, scene)?;
    let io_layout = bind_group_layout_at(device, "test", &[(0, BindingKind::ReadOnly), (1, BindingKind::ReadWrite)]);
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("scene test"),
        bind_group_layouts: &[Some(&scene_layout), Some(&io_layout)],
        immediate_size: 0,
    });
    let pipeline =
        context.create_pipeline(&ShaderFiles::Embedded, entry_file, entry_point, &pipeline_layout, &super::scene_constants(scene, crate::device_data::features::Features::of(scene)))?;
    let input = storage_buffer(device, "test inputs", inputs, wgpu::BufferUsages::empty());
    let output = storage_buffer(device, "test outputs", &vec![sentinel; output_count], wgpu::BufferUsages::COPY_SRC);
    let io_group = bind_group_at(device, "test", &io_layout, &[(0, input.as_entire_binding()), (1, output.as_entire_binding())]);
    dispatch(context, &pipeline, &[&scene_group, &io_group], inputs.len() as u32, 1)?;
    context.read_buffer(&output, output_count)
}
