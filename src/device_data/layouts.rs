//! Structs shared by host and shaders: `#[repr(C)]` + Pod mirrors of the WGSL structs of the same
//! name. `tests/cpu/layouts.rs` checks every size and member offset against naga's reflection of
//! the WGSL, so a mismatch is a test failure, not a garbled image. Fields named `pad*` exist only
//! on the Rust side, where WGSL's alignment leaves a gap.

use bytemuck::{Pod, Zeroable};

/// `shaders/lib/scene.wgsl`: per-triangle shading attributes, in BVH order.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TriangleShading {
    pub normal0: [f32; 3],
    pub material: u32,
    pub normal1: [f32; 3],
    /// Index into the light list when the triangle emits, `NO_LIGHT` otherwise.
    pub light: u32,
    pub normal2: [f32; 3],
    /// Where the triangle's three tangents start in the shading texture (`SceneData::
    /// corner_attributes` follow the triangles), 0 where the file gives none.
    pub tangents: u32,
    pub uv0: [f32; 2],
    pub uv1: [f32; 2],
    pub uv2: [f32; 2],
    /// Where its three vertex colours start there, 0 where the file gives none.
    pub colors: u32,
    /// Where its second set of texture coordinates (TEXCOORD_1, in xy) starts there, 0 if none.
    pub second_uvs: u32,
}

pub const NO_LIGHT: u32 = u32::MAX;
pub const NO_TEXTURE: u32 = u32::MAX;

/// `shaders/lib/scene.wgsl`: a Lambertian material with emission.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Material {
    pub base_color: [f32; 3],
    pub base_color_texture: u32,
    pub emission: [f32; 3],
    pub double_sided: u32,
    pub metallic: f32,
    pub roughness: f32,
    pub specular: f32,
    pub metallic_roughness_texture: u32,
    pub normal_texture: u32,
    pub normal_scale: f32,
    pub emissive_texture: u32,
    /// `ALPHA_OPAQUE`, `ALPHA_MASK` or `ALPHA_BLEND`.
    pub alpha_mode: u32,
    pub alpha: f32,
    pub alpha_cutoff: f32,
    /// The specular coat's reflectance at normal incidence (from KHR_materials_ior).
    pub f0: f32,
    pub transmission: f32,
    pub transmission_texture: u32,
    /// KHR_materials_volume: a solid dielectric's index of refraction; 0 for a thin wall.
    pub volume_ior: f32,
    /// KHR_materials_specular's specularTexture (its alpha scales `specular`), or `NO_TEXTURE`.
    pub specular_texture: u32,
    /// KHR_materials_clearcoat's factor (0: none) and roughness.
    pub clearcoat: f32,
    /// The solid's absorption coefficient per unit length (zero: clear, or a thin wall).
    pub absorption: [f32; 3],
    pub clearcoat_roughness: f32,
    /// KHR_materials_specular's colour on `f0`, and its texture (sRGB-decoded) or `NO_TEXTURE`.
    pub specular_color: [f32; 3],
    pub specular_color_texture: u32,
    /// KHR_materials_clearcoat's textures: the factor in R, the roughness in G (`NO_TEXTURE`: none).
    pub clearcoat_texture: u32,
    pub clearcoat_roughness_texture: u32,
    pub _padding: [u32; 2],
}

pub const ALPHA_OPAQUE: u32 = 0;
pub const ALPHA_MASK: u32 = 1;
pub const ALPHA_BLEND: u32 = 2;

pub const LIGHT_TRIANGLE: u32 = 0;
pub const LIGHT_POINT: u32 = 1;
pub const LIGHT_SPOT: u32 = 2;
pub const LIGHT_DIRECTIONAL: u32 = 3;
pub const LIGHT_ENVIRONMENT: u32 = 4;

/// `shaders/lib/light.wgsl`: one light of any kind (`kind` is one of the `LIGHT_*` constants).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    pub position: [f32; 3],
    pub kind: u32,
    /// Radiance for triangles, intensity for point and spot lights, irradiance for directional.
    pub intensity: [f32; 3],
    pub triangle: u32,
    pub direction: [f32; 3],
    pub cos_outer: f32,
    pub cos_inner: f32,
    pub two_sided: u32,
    /// A triangle light's emissive texture (`NO_TEXTURE` if none).
    pub emissive_texture: u32,
    pub pad0: u32,
}

/// `shaders/lib/texture.wgsl`: where a texture's linear RGBA texels start, its size, its wrap modes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct TextureInfo {
    pub offset: u32,
    pub width: u32,
    pub height: u32,
    /// wrap_s | wrap_t << 8, each one of the `WRAP_*` constants.
    pub wrap: u32,
    /// The texture coordinates' transform (`scene::Texture::transform`), row by row.
    pub transform_u: [f32; 3],
    /// Mip levels stored from `offset` on, level 0 first (`device_data::scene_data::mip_chain`).
    pub levels: u32,
    pub transform_v: [f32; 3],
    /// The triangle's coordinate set it reads (`scene::Texture::uv_set`).
    pub uv_set: u32,
}

pub const WRAP_REPEAT: u32 = 0;
pub const WRAP_CLAMP: u32 = 1;
pub const WRAP_MIRROR: u32 = 2;

/// `shaders/lib/scene.wgsl`: scene-wide constants (uniform): camera, lens, filter, lights.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct SceneParams {
    pub camera_position: [f32; 3],
    pub light_count: u32,
    /// Unit vector along the view axis.
    pub camera_forward: [f32; 3],
    pub triangle_count: u32,
    /// Camera right vector scaled by `Projection::half_height` * aspect: x in [-1, 1] maps across
    /// the image (directions at distance 1, or an orthographic camera's world units).
    pub camera_horizontal: [f32; 3],
    /// Thin lens radius (0: a pinhole).
    pub lens_radius: f32,
    /// Camera up vector scaled by `Projection::half_height`.
    pub camera_vertical: [f32; 3],
    /// Distance along the view axis of the plane in focus.
    pub focus_distance: f32,
    pub environment: [f32; 3],
    /// Radius of a sphere about the world origin holding the whole scene: a shadow ray toward a
    /// directional light ends twice this far away, outside it.
    pub scene_radius: f32,
    /// Unit right and up vectors of the camera (the lens plane).
    pub camera_right: [f32; 3],
    /// Word offset of the pixel filter's table in the distribution tables.
    pub filter_table: u32,
    pub camera_up: [f32; 3],
    /// LIGHT_SELECTION_POWER, LIGHT_SELECTION_UNIFORM or LIGHT_SELECTION_POWER_CDF.
    pub light_selection: u32,
    /// The environment map's texture (NO_TEXTURE: the environment is uniform); its radiance is
    /// scaled by `environment`.
    pub environment_texture: u32,
    /// The environment map's entry in the light list (NO_LIGHT: not light-sampled).
    pub environment_light: u32,
    /// Word offset of the environment map's 2D sampling table in the distribution tables.
    pub environment_table: u32,
    /// MATERIAL_ENERGY_PRESERVING or MATERIAL_GLTF_SPEC.
    pub material_model: u32,
    /// Each kind of triangle's tree (`bvh::SplitBvh`, by `TREE_*` bits), `NO_NODE` if none.
    pub tree_roots: [u32; 4],
    /// Word offset of the GGX albedo table (`device_data::albedo_tables`) in the distribution tables.
    pub albedo_table: u32,
    /// PROJECTION_PERSPECTIVE or PROJECTION_ORTHOGRAPHIC.
    pub projection: u32,
    pub pad1: u32,
    pub pad2: u32,
}

/// Rays from the camera's position (`shaders/lib/camera.wgsl`).
pub const PROJECTION_PERSPECTIVE: u32 = 0;
/// Parallel rays along the view axis from the plane through the camera's position.
pub const PROJECTION_ORTHOGRAPHIC: u32 = 1;

/// The materials keep their energy: albedo scaling under the coat and multiple scattering for
/// the GGX lobes (Kulla and Conty 2017; `cpu::bsdf`).
pub const MATERIAL_ENERGY_PRESERVING: u32 = 0;
/// glTF's appendix B as written (the Khronos sample viewer's): the coat's Fresnel at the half
/// vector mixes it with the base, and GGX scatters once.
pub const MATERIAL_GLTF_SPEC: u32 = 1;

/// By power through an alias table (`device_data::distributions::alias_table_words`).
pub const LIGHT_SELECTION_POWER: u32 = 0;
pub const LIGHT_SELECTION_UNIFORM: u32 = 1;
/// By power through a discrete CDF (`device_data::distributions::discrete_cdf_words`).
pub const LIGHT_SELECTION_POWER_CDF: u32 = 2;

/// `shaders/wavefront/state.wgsl`: what one batch of paths does (uniform). A progressive pass adds
/// `samples_per_pixel` samples to every pixel, in one batch or, for large images, in several
/// batches over ranges of pixels.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PassParams {
    pub width: u32,
    pub height: u32,
    pub max_depth: u32,
    pub seed: u32,
    /// Sample index of this pass's first sample in every pixel.
    pub first_sample: u32,
    pub samples_per_pixel: u32,
    /// The batch covers pixels first_pixel .. first_pixel + pixel_count (row-major indices).
    pub first_pixel: u32,
    pub pixel_count: u32,
    /// pixel_count * samples_per_pixel; path i is pixel first_pixel + i % pixel_count, sample
    /// first_sample + i / pixel_count.
    pub path_count: u32,
    /// Capacity of each queue (the path slots `Wavefront::submit_batch` has allocated, which
    /// sets it); the two ray queues sit back to back in `rays`.
    pub queue_capacity: u32,
    /// The angle a sample's footprint subtends at the camera (`SceneData::footprint_spread`).
    pub footprint_spread: f32,
    /// 1 (`LIST_PIXELS`): the batch's pixels are entries first_pixel .. of the pixel list, each
    /// (pixel, first sample); 2 (`LIST_SAMPLES`): its paths are the `ListedSample`s first_pixel
    /// .. of the list, traced but not accumulated; 0: pixels first_pixel .. from sample
    /// first_sample on.
    pub listed_pixels: u32,
    /// The first pixel of the film tile the GPU holds: `film[i]` is pixel tile_first_pixel + i
    /// (`render::tiles`; 0 where the whole film is one tile).
    pub tile_first_pixel: u32,
}

pub const LIST_PIXELS: u32 = 1;
pub const LIST_SAMPLES: u32 = 2;

/// One path of a `LIST_SAMPLES` batch (`shaders/wavefront/state.wgsl`'s `listed_sample`): a
/// pixel's sample of the given index, its position uniform in a region of the pixel's square
/// (the sampler's pixel dimensions mapped into it; a point where the region is empty), with no
/// reconstruction filter. The region's corners are in 1/REGION_UNITS of a pixel, packed
/// x | y << 16, and may reach the far edge (REGION_UNITS).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Pod, Zeroable)]
pub struct ListedSample {
    pub pixel: u32,
    pub index: u32,
    pub lo: u32,
    pub hi: u32,
}

pub const REGION_UNITS: u32 = 1 << 15;

impl ListedSample {
    pub fn new(pixel: u32, index: u32, lo: [u32; 2], hi: [u32; 2]) -> ListedSample {
        debug_assert!(lo[0] <= hi[0] && lo[1] <= hi[1] && hi[0] <= REGION_UNITS && hi[1] <= REGION_UNITS);
        ListedSample { pixel, index, lo: lo[0] | lo[1] << 16, hi: hi[0] | hi[1] << 16 }
    }

    /// The region's corners in pixels, relative to the pixel's lower corner.
    pub fn region(&self) -> (glam::Vec2, glam::Vec2) {
        let unpack = |v: u32| glam::Vec2::new((v & 0xffff) as f32, (v >> 16) as f32) / REGION_UNITS as f32;
        (unpack(self.lo), unpack(self.hi))
    }
}

/// `shaders/wavefront/state.wgsl`: a ray to trace for a path (camera ray or BSDF continuation).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct RayWorkItem {
    pub origin: [f32; 3],
    pub path: u32,
    pub direction: [f32; 3],
    /// Solid-angle pdf of the BSDF sample that made this ray; 0 for camera rays (no MIS).
    pub bsdf_pdf: f32,
}

/// `shaders/wavefront/state.wgsl`: the closest hit of a ray (triangle in BVH order, barycentrics).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Hit {
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
    pub triangle: u32,
}

/// `shaders/wavefront/state.wgsl`: a shadow ray with the contribution it adds if unoccluded.
/// The direction is unnormalized; the segment is origin + t * direction for t in [0, t_max).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct ShadowRayWorkItem {
    pub origin: [f32; 3],
    pub path: u32,
    pub direction: [f32; 3],
    pub t_max: f32,
    pub contribution: [f32; 3],
    pub pad0: u32,
}

/// `shaders/wavefront/state.wgsl`: one path's state between stages. The pixel filter's weight
/// (negative in a filter's negative lobes) multiplies the radiance only when it reaches the film,
/// so Russian roulette sees the throughput alone.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PathState {
    pub throughput: [f32; 3],
    pub filter_weight: f32,
    pub radiance: [f32; 3],
    pub time: f32,
}

/// `shaders/lib/film.wgsl`: a pixel's running mean, sum of squared deviations (M2), the samples
/// it holds and those it left out.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct FilmPixel {
    pub mean: [f32; 3],
    pub sample_count: u32,
    pub m2: [f32; 3],
    pub dropped: u32,
    /// The same statistics of the samples of even index alone (a half chosen before sampling).
    pub even_mean: [f32; 3],
    pub even_count: u32,
    pub even_m2: [f32; 3],
    /// M2 of the luminance, of all samples and of the even half.
    pub luminance_m2: f32,
    pub even_luminance_m2: f32,
    pub _padding: [u32; 3],
}

/// `shaders/wavefront/state.wgsl`: queue counters and the running ray statistics (storage).
/// Counters are atomics in WGSL; 64-bit statistics are (low, high) pairs of u32.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct QueueCounters {
    pub depth: u32,
    pub ray_count: [u32; 2],
    pub hit_count: u32,
    pub escaped_count: u32,
    pub shadow_count: u32,
    pub extension_rays: [u32; 2],
    pub shadow_rays: [u32; 2],
}

/// Byte offsets into the indirect dispatch buffer (`shaders/wavefront/dispatch.wgsl`), three u32
/// (x, y, z) per queue-driven stage.
pub const DISPATCH_INTERSECT: u64 = 0;
pub const DISPATCH_ESCAPED: u64 = 12;
pub const DISPATCH_SHADE: u64 = 24;
pub const DISPATCH_SHADOW: u64 = 36;
pub const DISPATCH_ARGS_SIZE: u64 = 48;

/// Threads per workgroup of every wavefront stage (`WORKGROUP_SIZE` in `shaders/lib/workgroup.wgsl`).
pub const WORKGROUP_SIZE: u32 = 64;
