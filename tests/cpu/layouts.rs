//! Every `#[repr(C)]` mirror in `device_data::layouts`, and `bvh::wide::ChildQuad`, has the size
//! and member offsets that naga's reflection gives for the WGSL struct of the same name.

use std::mem::{offset_of, size_of};
use strata::bvh::wide::ChildQuad;
use strata::device_data::layouts::*;
use strata::gpu::shader::{ShaderFiles, compose};

macro_rules! layout {
    ($ty:ident { $($field:ident),* $(,)? }) => {
        (stringify!($ty), size_of::<$ty>(), vec![$((stringify!($field), offset_of!($ty, $field))),*])
    };
}

/// Members named in Rust and WGSL alike; Rust-only pad fields are left out.
fn rust_layouts() -> Vec<(&'static str, usize, Vec<(&'static str, usize)>)> {
    vec![
        layout!(ChildQuad { min_x, max_x, min_y, max_y, min_z, max_z, children }),
        layout!(TriangleShading { normal0, material, normal1, light, normal2, tangents, uv0, uv1, uv2, colors, second_uvs }),
        layout!(Material { base_color, base_color_texture, emission, double_sided, metallic, roughness, specular, metallic_roughness_texture, normal_texture, normal_scale, emissive_texture, alpha_mode, alpha, alpha_cutoff, f0, transmission, transmission_texture, volume_ior, specular_texture, clearcoat, absorption, clearcoat_roughness, specular_color, specular_color_texture, clearcoat_texture, clearcoat_roughness_texture }),
        layout!(Light { position, kind, intensity, triangle, direction, cos_outer, cos_inner, two_sided, emissive_texture }),
        layout!(TextureInfo { offset, width, height, wrap, transform_u, levels, transform_v, uv_set }),
        layout!(SceneParams { camera_position, light_count, camera_forward, triangle_count, camera_horizontal, lens_radius, camera_vertical, focus_distance, environment, scene_radius, camera_right, filter_table, camera_up, light_selection, environment_texture, environment_light, environment_table, material_model, tree_roots, albedo_table, projection, pad1, pad2 }),
        layout!(PassParams { width, height, max_depth, seed, first_sample, samples_per_pixel, first_pixel, pixel_count, path_count, queue_capacity, footprint_spread, listed_pixels, tile_first_pixel }),
        layout!(RayWorkItem { origin, path, direction, bsdf_pdf }),
        layout!(Hit { t, b1, b2, triangle }),
        layout!(ShadowRayWorkItem { origin, path, direction, t_max, contribution }),
        layout!(PathState { throughput, filter_weight, radiance, time }),
        layout!(FilmPixel { mean, sample_count, m2, dropped, even_mean, even_count, even_m2, luminance_m2, even_luminance_m2 }),
        layout!(QueueCounters { depth, ray_count, hit_count, escaped_count, shadow_count, extension_rays, shadow_rays }),
    ]
}

#[test]
fn host_structs_match_naga_reflection_of_the_wgsl() {
    // The shade stage imports every struct but the queue counters' users; take the union.
    let files = ShaderFiles::Embedded;
    let mut structs = std::collections::HashMap::new();
    for entry in ["wavefront/shade.wgsl", "wavefront/accumulate.wgsl"] {
        let module = compose(&files, entry).unwrap().validate().unwrap();
        for (_, ty) in module.types.iter() {
            if let (Some(name), naga::TypeInner::Struct { members, span }) = (&ty.name, &ty.inner) {
                let members: Vec<(String, u32)> = members.iter().map(|m| (m.name.clone().unwrap(), m.offset)).collect();
                structs.insert(name.clone(), (*span, members));
            }
        }
    }
    for (name, size, fields) in rust_layouts() {
        let (span, members) = structs.get(name).unwrap_or_else(|| panic!("WGSL has no struct {name}"));
        assert_eq!(*span as usize, size, "size of {name}: WGSL {span}, Rust {size}");
        let wgsl: Vec<(&str, usize)> = members.iter().map(|(n, o)| (n.as_str(), *o as usize)).collect();
        assert_eq!(wgsl, fields, "members and offsets of {name} (WGSL left, Rust right)");
    }
    // The buffers hold the wavefront's records as vec4 words (state.wgsl): the same bytes.
    for (record, size) in [("RayRecord", size_of::<RayWorkItem>()), ("ShadowRayRecord", size_of::<ShadowRayWorkItem>()), ("PathRecord", size_of::<PathState>())] {
        let (span, _) = structs.get(record).unwrap_or_else(|| panic!("WGSL has no struct {record}"));
        assert_eq!(*span as usize, size, "size of {record}: WGSL {span}, its Rust struct {size}");
    }
    assert_eq!(size_of::<Hit>(), 16, "a hit is one vec4 word in state.wgsl");
}

#[test]
fn dispatch_offsets_match_the_wgsl_constants() {
    let source = compose(&ShaderFiles::Embedded, "wavefront/dispatch.wgsl").unwrap().source;
    for (name, bytes) in [
        ("DISPATCH_INTERSECT", DISPATCH_INTERSECT),
        ("DISPATCH_ESCAPED", DISPATCH_ESCAPED),
        ("DISPATCH_SHADE", DISPATCH_SHADE),
        ("DISPATCH_SHADOW", DISPATCH_SHADOW),
    ] {
        let declaration = format!("const {name}: u32 = {}u;", bytes / 4);
        assert!(source.contains(&declaration), "expected `{declaration}` in shaders/wavefront/dispatch.wgsl");
    }
    let workgroup = format!("const WORKGROUP_SIZE: u32 = {WORKGROUP_SIZE}u;");
    assert!(source.contains(&workgroup), "expected `{workgroup}` in shaders/lib/workgroup.wgsl");
}

#[test]
fn the_projections_and_light_selections_match_the_wgsl_constants() {
    use strata::device_data::layouts::{LIGHT_SELECTION_POWER_CDF, LIGHT_SELECTION_UNIFORM, PROJECTION_ORTHOGRAPHIC, PROJECTION_PERSPECTIVE};
    for (file, declarations) in [
        ("lib/scene.wgsl", [format!("const PROJECTION_PERSPECTIVE: u32 = {PROJECTION_PERSPECTIVE}u;"), format!("const PROJECTION_ORTHOGRAPHIC: u32 = {PROJECTION_ORTHOGRAPHIC}u;")]),
        ("lib/light.wgsl", [format!("const LIGHT_SELECTION_UNIFORM: u32 = {LIGHT_SELECTION_UNIFORM}u;"), format!("const LIGHT_SELECTION_POWER_CDF: u32 = {LIGHT_SELECTION_POWER_CDF}u;")]),
    ] {
        let source = compose(&ShaderFiles::Embedded, file).unwrap().source;
        for declaration in declarations {
            assert!(source.contains(&declaration), "expected `{declaration}` in shaders/{file}");
        }
    }
}

#[test]
fn the_albedo_table_and_material_models_match_the_wgsl_constants() {
    use strata::device_data::layouts::{MATERIAL_ENERGY_PRESERVING, MATERIAL_GLTF_SPEC};
    use strata::device_data::albedo_tables::{COSINE_STEPS, GLASS_COSINE_STEPS, GLASS_IOR_STEPS, GLASS_ROUGHNESS_STEPS, ROUGHNESS_STEPS};
    let source = compose(&ShaderFiles::Embedded, "lib/bsdf.wgsl").unwrap().source;
    for declaration in [
        format!("const ALBEDO_ROUGHNESS_STEPS: u32 = {ROUGHNESS_STEPS}u;"),
        format!("const ALBEDO_COSINE_STEPS: u32 = {COSINE_STEPS}u;"),
        format!("const GLASS_IOR_STEPS: u32 = {GLASS_IOR_STEPS}u;"),
        format!("const GLASS_ROUGHNESS_STEPS: u32 = {GLASS_ROUGHNESS_STEPS}u;"),
        format!("const GLASS_COSINE_STEPS: u32 = {GLASS_COSINE_STEPS}u;"),
        format!("const MATERIAL_ENERGY_PRESERVING: u32 = {MATERIAL_ENERGY_PRESERVING}u;"),
        format!("const MATERIAL_GLTF_SPEC: u32 = {MATERIAL_GLTF_SPEC}u;"),
    ] {
        assert!(source.contains(&declaration), "expected `{declaration}` in shaders/lib/bsdf.wgsl");
    }
}
