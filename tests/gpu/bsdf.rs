//! glTF's metallic-roughness BSDF on the GPU (`shaders/test/bsdf_test.wgsl`): its sampling
//! against the density, and the white furnace, as the cpu binary checks its twin; and every
//! sample against the CPU twin's.

use crate::common::bsdf::*;
use crate::context;
use glam::Vec3;
use strata::cpu::bsdf::{Bsdf, bsdf_f, bsdf_pdf, sample_bsdf};
use strata::gpu::GpuContext;
use strata::device_data::layouts::PassParams;
use strata::gpu::harness::run_scene_kernel;
use strata::device_data::scene_data::SceneData;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct BsdfQuery {
    base_color: [f32; 3],
    metallic: f32,
    wo: [f32; 3],
    roughness: f32,
    u: [f32; 3],
    specular: f32,
    f0: [f32; 3],
    transmission: f32,
    eta: f32,
    clearcoat: f32,
    clearcoat_roughness: f32,
    pad: f32,
}

#[allow(clippy::type_complexity)]
fn on(gpu: &GpuContext) -> impl Fn(&SceneData, &Bsdf, Vec3, &[[f32; 3]]) -> Vec<[[f32; 4]; 2]> + '_ {
    move |scene, m, wo, inputs| {
        let queries: Vec<BsdfQuery> = inputs
            .iter()
            .map(|&u| BsdfQuery { base_color: m.base_color.to_array(), metallic: m.metallic, wo: wo.to_array(), roughness: m.roughness, u, specular: m.specular, f0: m.f0.to_array(), transmission: m.transmission, eta: m.eta, clearcoat: m.clearcoat, clearcoat_roughness: m.clearcoat_roughness, pad: 0.0 })
            .collect();
        let out: Vec<[f32; 4]> = run_scene_kernel(gpu, scene, "test/bsdf_test.wgsl", "bsdf_test", &queries, 2 * queries.len(), [f32::NAN; 4]).unwrap();
        out.chunks(2).map(|c| [c[0], c[1]]).collect()
    }
}

#[test]
fn sampling_follows_the_pdf_for_every_lobe_mix() {
    let Some(gpu) = context() else { return };
    check_sampling_follows_the_pdf(&on(&gpu));
}

#[test]
fn a_white_material_returns_what_it_receives() {
    let Some(gpu) = context() else { return };
    check_white_furnace(&on(&gpu));
}

#[test]
fn a_tinted_coat_over_white_returns_everything_in_each_channel_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_tinted_coat_furnace(&on(&gpu));
}

#[test]
fn a_clearcoat_over_white_returns_everything_in_a_furnace_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_clearcoat_furnace(&on(&gpu));
}

#[test]
fn every_sample_matches_the_cpu_twin() {
    // Directions, densities and values of the same samples, to within f32 rounding of the
    // operations (sqrt, trigonometry and normalize round differently on the two devices).
    let Some(gpu) = context() else { return };
    let sample = on(&gpu);
    for (scene, (name, m, wo)) in MODELS.map(bsdf_scene).iter().flat_map(|scene| cases().into_iter().map(move |case| (scene, case))) {
        let inputs = uniform_inputs(2000, 11);
        let name = format!("model {}, {name}", scene.params.material_model);
        for (u, [s, f]) in inputs.iter().zip(sample(scene, &m, wo, &inputs)) {
            let wi = sample_bsdf(scene, &m, Vec3::Z, wo, u[0], [u[1], u[2]]);
            let gpu_wi = Vec3::new(s[0], s[1], s[2]);
            assert!((gpu_wi - wi).abs().max_element() < 1e-4 || (wi == Vec3::ZERO) == (gpu_wi == Vec3::ZERO) && wi.z.abs() < 1e-3, "{name}, u {u:?}: gpu {gpu_wi}, cpu {wi}");
            if wi != Vec3::ZERO && gpu_wi != Vec3::ZERO {
                let (pdf, value) = (bsdf_pdf(scene, &m, Vec3::Z, wo, gpu_wi), bsdf_f(scene, &m, Vec3::Z, wo, gpu_wi));
                assert!((s[3] - pdf).abs() <= 1e-3 * pdf.max(1.0), "{name}: pdf gpu {} cpu {pdf}", s[3]);
                assert!((Vec3::new(f[0], f[1], f[2]) - value).abs().max_element() <= 1e-3 * value.max_element().max(1.0), "{name}: f gpu {f:?} cpu {value}");
            }
        }
    }
}

#[test]
fn glossy_and_textured_scenes_match_the_cpu_reference_path_by_path() {
    // The Cornell box with its white a glossy plastic, its red wall a rough metal and its green
    // wall a nearly smooth one; BoxTextured as a textured half-metal, its texture transformed; Cube as its file has it
    // (metalness and roughness from a texture): light sampling, BSDF sampling of both lobes and
    // MIS between them, path by path against the CPU twin.
    use crate::common::whole_image_pass;
    use crate::equivalence::assert_paths_match_cpu;
    use strata::device_data::features::Features;
    use strata::device_data::scene_data::SceneData;
    let Some(gpu) = context() else { return };
    let mut cornell = strata::scene::load_default(None).unwrap().scene;
    for m in &mut cornell.materials {
        (m.metallic, m.roughness, m.specular) = match m.name.as_str() {
            "white" => (0.0, 0.4, 1.0),
            "red" => (1.0, 0.3, 1.0),
            "green" => (1.0, 0.05, 1.0),
            _ => (m.metallic, m.roughness, m.specular),
        };
    }
    let mut textured = strata::scene::load(&crate::common::repo_path("tests/data/gltf-samples/BoxTextured/BoxTextured.gltf"), None, None).unwrap().scene;
    for m in &mut textured.materials {
        (m.metallic, m.roughness, m.specular) = (0.5, 0.5, 1.0);
    }
    // Read through a KHR_texture_transform (rotated, scaled, offset).
    for t in &mut textured.textures {
        t.transform = [[0.8, -1.1, 0.3], [1.1, 0.8, -0.2]];
    }
    // Cube's own material: textured base colour and metallic-roughness texture.
    let cube = strata::scene::load(&crate::common::repo_path("tests/data/gltf-samples/Cube/Cube.gltf"), None, None).unwrap().scene;
    assert!(cube.materials[0].metallic_roughness_texture.is_some());
    let (width, height, spp) = (32, 32, 8);
    for scene in [cornell, textured, cube] {
        let data = SceneData::new(&scene, width, height);
        assert!(Features::of(&data).glossy, "{}", scene.name);
        // Footprints as a render of this many samples takes them: mip levels chosen and blended.
        let pass = PassParams { footprint_spread: data.footprint_spread(height, spp), ..whole_image_pass(width, height, spp, 0, 6, 17) };
        assert_paths_match_cpu(&gpu, &data, &pass, &scene.name);
    }
}

#[test]
fn the_coat_reflects_what_its_index_of_refraction_says() {
    let Some(gpu) = context() else { return };
    check_reflectance_follows_the_index_of_refraction(&on(&gpu));
}

#[test]
fn texel_indices_wrap_as_the_cpu_reference_wraps_them() {
    // Every wrap mode, for sizes from one texel to 4096 and indices around and far past the
    // edges, both signs: the GPU's division-free remainder against the CPU's integer one.
    use strata::device_data::layouts::{WRAP_CLAMP, WRAP_MIRROR, WRAP_REPEAT};
    let Some(gpu) = context() else { return };
    let data = strata::device_data::scene_data::SceneData::new(&strata::scene::load_default(None).unwrap().scene, 4, 4);
    let mut queries = Vec::new();
    for mode in [WRAP_REPEAT, WRAP_CLAMP, WRAP_MIRROR] {
        for n in [1, 2, 3, 7, 512, 4095, 4096] {
            let edges = [0, 1, n - 1, n, n + 1, 2 * n - 1, 2 * n, 2 * n + 1, 3 * n - 1, 100 * n + 3, 1 << 20];
            for i in edges.into_iter().flat_map(|i| [i, -i, -i - 1]) {
                queries.push([i, n, mode as i32, 0]);
            }
        }
    }
    let gpu_indices: Vec<i32> = strata::gpu::harness::run_scene_kernel(&gpu, &data, "test/texture_test.wgsl", "wrap_test", &queries, queries.len(), i32::MIN).unwrap();
    for (q, g) in queries.iter().zip(&gpu_indices) {
        let cpu = strata::cpu::texture::wrap_texel_index(q[0], q[1], q[2] as u32);
        assert_eq!(*g, cpu, "index {} of {} texels, mode {}", q[0], q[1], q[2]);
        assert!((0..q[1]).contains(g), "index {} of {} texels, mode {}: {g}", q[0], q[1], q[2]);
    }
}
