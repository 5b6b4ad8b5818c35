// The wavefront's state between stages: bind group 1, written by the stages themselves
// (struct mirrors in src/device_data/layouts.rs; the stages are listed in src/render/wavefront.rs).
#import "lib/film.wgsl"
#import "lib/sampler.wgsl"
#import "lib/workgroup.wgsl"
#import "lib/motion.wgsl"

struct PassParams {
    width: u32,
    height: u32,
    max_depth: u32,
    seed: u32,
    first_sample: u32,
    samples_per_pixel: u32,
    first_pixel: u32,
    pixel_count: u32,
    path_count: u32,
    queue_capacity: u32,
    // The angle a sample's footprint subtends at the camera (texture mip selection).
    footprint_spread: f32,
    // 0: the batch covers pixels first_pixel .. first_pixel + pixel_count from sample
    // first_sample on; LIST_PIXELS: entries first_pixel .. of `pixel_list` name each pixel and
    // its first sample (adaptive sampling, src/render/adaptive.rs); LIST_SAMPLES: each path is a
    // listed sample (`listed_sample`), traced but not accumulated (src/render/refine.rs).
    listed_pixels: u32,
    // The first pixel of the film tile bound as `film`: film[i] is pixel tile_first_pixel + i
    // (src/render/tiles.rs).
    tile_first_pixel: u32,
}

const LIST_PIXELS = 1u;
const LIST_SAMPLES = 2u;
const REGION_UNITS = 32768.0;

struct RayWorkItem {
    origin: vec3f,
    path: u32,
    direction: vec3f,
    bsdf_pdf: f32,
}

struct Hit {
    t: f32,
    b1: f32,
    b2: f32,
    triangle: u32,
}

struct ShadowRayWorkItem {
    origin: vec3f,
    path: u32,
    direction: vec3f,
    t_max: f32,
    contribution: vec3f,
}

struct PathState {
    throughput: vec3f,
    // The pixel filter's weight, applied when the radiance reaches the film.
    filter_weight: f32,
    radiance: vec3f,
    // When the path's rays are traced, in [0, 1) across the shutter (MOTION only).
    time: f32,
}

// The records as the buffers hold them: whole vec4 words, u32 members bitcast. lavapipe compiles
// each access to a member to a loop over the lanes of its own (docs/perf.md, "Where the floor
// is"): a record read member by member costs a loop per member, read as vec4 words one per word.
// The stages work with the structs above; the functions below convert.
struct RayRecord {
    origin_path: vec4f,
    direction_pdf: vec4f,
}

struct ShadowRayRecord {
    origin_path: vec4f,
    direction_t_max: vec4f,
    contribution: vec4f,
}

struct PathRecord {
    throughput_filter: vec4f,
    radiance_time: vec4f,
}

struct QueueCounters {
    depth: u32,
    ray_count: array<atomic<u32>, 2>,
    hit_count: atomic<u32>,
    escaped_count: atomic<u32>,
    shadow_count: atomic<u32>,
    extension_rays: vec2u,
    shadow_rays: vec2u,
}

@group(1) @binding(0) var<uniform> pass_params: PassParams;
@group(1) @binding(1) var<storage, read_write> queues: QueueCounters;
// Two ray queues back to back: rays of depth d are in queue d % 2, their continuations go to the other.
@group(1) @binding(2) var<storage, read_write> rays: array<RayRecord>;
// Indexed like the ray queue being traced: t, b1, b2, triangle.
@group(1) @binding(3) var<storage, read_write> hits: array<vec4f>;
// Indices into the ray queue of rays that hit something, and of rays that escaped.
@group(1) @binding(4) var<storage, read_write> hit_queue: array<u32>;
@group(1) @binding(5) var<storage, read_write> escaped_queue: array<u32>;
@group(1) @binding(6) var<storage, read_write> shadow_rays: array<ShadowRayRecord>;
@group(1) @binding(7) var<storage, read_write> paths: array<PathRecord>;
// One tile of the film: the pixels from pass_params.tile_first_pixel on.
@group(1) @binding(8) var<storage, read_write> film: array<FilmPixel>;
// (pixel, first sample) of the pixels still sampled, for LIST_PIXELS; two entries a sample for
// LIST_SAMPLES.
@group(1) @binding(9) var<storage, read> pixel_list: array<vec2u>;

// Workgroups are laid out in 2D when a stage needs more than 65535 of them.
fn thread_index(id: vec3u, workgroups: vec3u) -> u32 {
    return id.x + id.y * workgroups.x * WORKGROUP_SIZE;
}

fn current_queue_offset() -> u32 {
    return (queues.depth & 1u) * pass_params.queue_capacity;
}

fn next_queue_offset() -> u32 {
    return ((queues.depth + 1u) & 1u) * pass_params.queue_capacity;
}

fn store_ray(slot: u32, r: RayWorkItem) {
    rays[slot] = RayRecord(vec4f(r.origin, bitcast<f32>(r.path)), vec4f(r.direction, r.bsdf_pdf));
}

fn ray_path(slot: u32) -> u32 {
    return bitcast<u32>(rays[slot].origin_path.w);
}

fn store_hit(index: u32, h: Hit) {
    hits[index] = vec4f(h.t, h.b1, h.b2, bitcast<f32>(h.triangle));
}

fn load_hit(index: u32) -> Hit {
    let w = hits[index];
    return Hit(w.x, w.y, w.z, bitcast<u32>(w.w));
}

fn store_shadow_ray(i: u32, s: ShadowRayWorkItem) {
    shadow_rays[i] = ShadowRayRecord(vec4f(s.origin, bitcast<f32>(s.path)), vec4f(s.direction, s.t_max), vec4f(s.contribution, 0.0));
}

fn load_shadow_ray(i: u32) -> ShadowRayWorkItem {
    let r = shadow_rays[i];
    return ShadowRayWorkItem(r.origin_path.xyz, bitcast<u32>(r.origin_path.w), r.direction_t_max.xyz, r.direction_t_max.w, r.contribution.xyz);
}

fn store_path(path: u32, p: PathState) {
    paths[path] = PathRecord(vec4f(p.throughput, p.filter_weight), vec4f(p.radiance, p.time));
}

fn load_path(path: u32) -> PathState {
    let r = paths[path];
    return PathState(r.throughput_filter.xyz, r.throughput_filter.w, r.radiance_time.xyz, r.radiance_time.w);
}

fn add_path_radiance(path: u32, radiance: vec3f) {
    let r = paths[path].radiance_time;
    paths[path].radiance_time = vec4f(r.xyz + radiance, r.w);
}

fn path_time(path: u32) -> f32 {
    if MOTION {
        return paths[path].radiance_time.w;
    }
    return 0.0;
}

// The batch's pixel `local` and the index of its first sample in this pass.
fn batch_pixel(local: u32) -> vec2u {
    if pass_params.listed_pixels == LIST_PIXELS {
        return pixel_list[pass_params.first_pixel + local];
    }
    return vec2u(pass_params.first_pixel + local, pass_params.first_sample);
}

// A LIST_SAMPLES path: (pixel, sample index), then the corners of the region of the pixel's
// square its position is uniform in, x | y << 16 in 1/REGION_UNITS of a pixel (ListedSample in
// src/device_data/layouts.rs).
fn listed_sample(path: u32) -> vec4u {
    let entry = 2u * (pass_params.first_pixel + path);
    return vec4u(pixel_list[entry], pixel_list[entry + 1u]);
}

fn unpack_region_corner(corner: u32) -> vec2f {
    return vec2f(f32(corner & 0xffffu), f32(corner >> 16u)) / REGION_UNITS;
}

fn path_sample_key(path: u32) -> SampleKey {
    if pass_params.listed_pixels == LIST_SAMPLES {
        let sample = listed_sample(path);
        return SampleKey(sample.x, sample.y, pass_params.seed);
    }
    let pixel = batch_pixel(path % pass_params.pixel_count);
    return SampleKey(pixel.x, pixel.y + path / pass_params.pixel_count, pass_params.seed);
}
