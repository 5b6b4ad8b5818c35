//! What both devices read, built on the host: the scene flattened into arrays (`scene_data`),
//! the distribution, filter, sampler and albedo tables, the feature set that specializes the
//! shaders, and the host mirrors of the WGSL structs (`layouts`). The CPU reference kernel
//! (`cpu`) reads these arrays directly; the GPU (`gpu`, `render`) uploads them.

pub mod albedo_tables;
pub mod distributions;
pub mod features;
pub mod film;
pub mod filters;
pub mod layouts;
pub mod sampler_data;
pub mod scene_data;
