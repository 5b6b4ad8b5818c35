//! GPU and CPU compute the same thing: bit-identical sample streams, per-path radiance within a
//! relative tolerance, images equal in mean within a statistical bound.

use strata::render::settings::{FilmSettings, Settings};
use crate::common::*;
use crate::context;
use glam::Vec3;
use strata::cpu::rng::pcg4d;
use strata::device_data::layouts::PassParams;
use strata::cpu::sampler::{SampleKey, sample_1d, sample_2d};
use strata::device_data::sampler_data::{SamplerData, SamplerKind};
use strata::gpu::harness::{KernelData, run_test_kernel};
use strata::device_data::scene_data::{DeviceScene, RenderChoices, SceneData};
use strata::render::wavefront::{Integrator, Wavefront};
use strata::render::{Device, RenderSettings, render};

#[test]
fn sample_streams_are_bit_identical_on_gpu_and_cpu() {
    // Every sampler: only integer arithmetic, the exact u32 -> float conversion, and divisions and
    // additions of exactly representable values, so the bits must agree.
    let Some(gpu) = context() else { return };
    let mut inputs: Vec<[u32; 4]> = Vec::new();
    for pixel in [0u32, 1, 255, 65535, 1 << 20, u32::MAX] {
        for index in [0u32, 1, 2, 15, 16, 17, 1000, u32::MAX - 1, u32::MAX] {
            for dimension in [0u32, 1, 5, 13, 77, u32::MAX - 1] {
                for seed in [0u32, 1, 0xdeadbeef] {
                    inputs.push([pixel, index, dimension, seed]);
                }
            }
        }
    }
    // And a dense block of consecutive values, as a render consumes them.
    inputs.extend((0..4096u32).map(|i| [i % 64, i / 64, 5 + i % 13, 7]));
    for kind in [SamplerKind::Independent, SamplerKind::Stratified, SamplerKind::Poisson, SamplerKind::Sobol] {
        for spp in [16u32, 27] {
            let (mut sampler, _) = SamplerData::new(kind, spp, 3);
            if kind == SamplerKind::Poisson && spp == 27 {
                sampler = SamplerData::two_level_poisson(5, 27, 3).0; // Mitchell's two levels
            }
            let data = KernelData { sampler: sampler.clone(), ..Default::default() };
            let outputs: Vec<[u32; 4]> =
                run_test_kernel(&gpu, "test/sampler_test.wgsl", "sampler_test", &inputs, inputs.len(), [u32::MAX; 4], &data).unwrap();
            for (i, o) in inputs.iter().zip(&outputs) {
                let key = SampleKey { pixel: i[0], index: i[1], seed: i[3] };
                let pair = sample_2d(&sampler, key, i[2]);
                let expected = [pcg4d(*i)[0], sample_1d(&sampler, key, i[2]).to_bits(), pair[0].to_bits(), pair[1].to_bits()];
                assert_eq!(*o, expected, "{kind:?} with {spp} spp, input {i:?}");
            }
        }
    }
}

/// Radiance of every path of one batch on the GPU, in path order.
pub fn gpu_path_radiance(gpu: &strata::gpu::GpuContext, data: &SceneData, pass: &strata::device_data::layouts::PassParams) -> Vec<Vec3> {
    gpu_path_radiance_by(gpu, data, pass, Integrator::Wavefront)
}

/// The same, traced by `integrator`.
pub fn gpu_path_radiance_by(gpu: &strata::gpu::GpuContext, data: &SceneData, pass: &strata::device_data::layouts::PassParams, integrator: Integrator) -> Vec<Vec3> {
    let shaders = strata::gpu::shader::ShaderFiles::Embedded;
    let mut wavefront = Wavefront::new(gpu, data, &shaders, pass.width * pass.height, pass.path_count, integrator).unwrap();
    wavefront.submit_batch(gpu, pass).unwrap();
    gpu.wait().unwrap();
    wavefront.read_paths(gpu, pass.path_count).unwrap().iter().map(|p| Vec3::from(p.radiance)).collect()
}

/// One batch's paths on both devices: fewer than one in a thousand may diverge, and more than
/// half must carry light (so the comparison is not of black against black).
pub fn assert_paths_match_cpu(gpu: &strata::gpu::GpuContext, data: &SceneData, pass: &strata::device_data::layouts::PassParams, what: &str) {
    let (gpu_paths, cpu_paths) = (gpu_path_radiance(gpu, data, pass), crate::common::cpu_path_radiance(data, pass));
    let divergent = count_divergent(&gpu_paths, &cpu_paths);
    assert!(divergent * 1000 < cpu_paths.len(), "{what}: {divergent} of {} paths diverge", cpu_paths.len());
    let lit = cpu_paths.iter().filter(|c| c.max_element() > 0.0).count();
    assert!(lit > cpu_paths.len() / 2, "{what}: only {lit} lit paths");
}

/// Paths whose radiance differs by more than 1e-3 relative (with a floor of 1e-3, so near-black
/// paths compare absolutely).
pub fn count_divergent(gpu: &[Vec3], cpu: &[Vec3]) -> usize {
    let relative_difference = |a: Vec3, b: Vec3| ((a - b).abs() / (a.abs().max(b.abs()).max(Vec3::splat(1e-3)))).max_element();
    gpu.iter().zip(cpu).filter(|(g, c)| relative_difference(**g, **c) > 1e-3).count()
}

#[test]
fn per_path_radiance_matches_the_cpu_reference() {
    let Some(gpu) = context() else { return };
    let scene = strata::scene::load_default(None).unwrap().scene;
    let (width, height, spp) = (64, 64, 8);
    let data = SceneData::new(&scene, width, height);
    let pass = whole_image_pass(width, height, spp, 0, 8, 3);
    let gpu_paths = gpu_path_radiance(&gpu, &data, &pass);
    let cpu_paths = cpu_path_radiance(&data, &pass);
    // The same samples drive the same decisions; f32 rounding differs between devices (and
    // transcendentals), so a path may rarely take another branch (a roulette threshold, a grazing
    // hit) and diverge altogether. Close paths agree to 1e-3; divergent ones must be rare.
    let divergent = count_divergent(&gpu_paths, &cpu_paths);
    let fraction = divergent as f64 / cpu_paths.len() as f64;
    eprintln!("{divergent} of {} paths diverge ({:.4}%)", cpu_paths.len(), 100.0 * fraction);
    assert!(fraction < 1e-3, "{divergent} of {} paths diverge", cpu_paths.len());
    let lit = cpu_paths.iter().filter(|c| c.max_element() > 0.0).count();
    assert!(lit > cpu_paths.len() / 2, "the comparison must see light ({lit} lit paths)");
}

#[test]
fn every_sampler_drives_the_same_paths_on_gpu_and_cpu() {
    // The pipelines specialized for each sampler (override constants) against the CPU twin.
    let Some(gpu) = context() else { return };
    let scene = strata::scene::load_default(None).unwrap().scene;
    let (width, height, spp) = (32, 32, 8);
    for kind in [SamplerKind::Stratified, SamplerKind::Poisson, SamplerKind::Sobol] {
        let mut data = SceneData::new(&scene, width, height);
        data.choose(|c| c.sampler = SamplerData::new(kind, spp, 2).0);
        let pass = whole_image_pass(width, height, spp, 0, 8, 2);
        let (gpu_paths, cpu_paths) = (gpu_path_radiance(&gpu, &data, &pass), cpu_path_radiance(&data, &pass));
        let divergent = count_divergent(&gpu_paths, &cpu_paths);
        assert!(divergent * 1000 < cpu_paths.len(), "{kind:?}: {divergent} of {} paths diverge", cpu_paths.len());
    }
}

#[test]
fn cornell_box_images_agree_in_mean_between_devices() {
    // Different seeds, so the two images are independent estimates; their channel means must
    // differ by less than 5 standard errors. The standard error uses the variance of single
    // samples across the whole image, which bounds the per-pixel variances from above.
    let Some(gpu) = context() else { return };
    let scene = strata::scene::load_default(None).unwrap().scene;
    let (width, height, spp) = (48, 48, 16);
    let data = SceneData::new(&scene, width, height);
    let settings = RenderSettings { width, height, spp, seed: 11, ..Default::default() };
    let on_gpu = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap();
    let on_cpu = render(&data, &RenderSettings { seed: 12, ..settings.clone() }, Device::Cpu, None, |_| {}).unwrap();
    let spread = estimate(&cpu_path_radiance(&data, &whole_image_pass(width, height, spp, 0, 8, 12)));
    let (g, c) = (film_mean(&on_gpu.film), film_mean(&on_cpu.film));
    for ch in 0..3 {
        let z = (g[ch] - c[ch]) / (spread.standard_error[ch] * 2f64.sqrt());
        assert!(z.abs() < 5.0, "channel {ch}: gpu {} cpu {} (z = {z:.2})", g[ch], c[ch]);
    }
}

#[test]
fn lights_textures_and_glass_match_the_cpu_reference_path_by_path() {
    // Point, spot and directional lights, and a textured model lit by the white environment
    // (BoxTextured, VertexColorTest, MultiUVTest, the glass balls): every path on both devices, as in the Cornell box test.
    use strata::scene::PunctualLightKind::*;
    let Some(gpu) = context() else { return };
    let sample = |name: &str| {
        let path = repo_path(&format!("tests/data/gltf-samples/{name}/{name}.gltf"));
        strata::scene::load(&path, None, None).unwrap().scene
    };
    let textured = sample("BoxTextured");
    assert!(!textured.textures.is_empty() && textured.environment == Vec3::ONE);
    // Vertex colours over a texture, and the file's tangents.
    let coloured = sample("VertexColorTest");
    assert!(coloured.triangles.iter().any(|t| t.colors.is_some() && t.tangents.is_some()));
    // Two texture coordinate sets (its emissive texture reads TEXCOORD_1), under a white sky.
    let two_sets = strata::scene::Scene { environment: Vec3::ONE, ..sample("MultiUVTest") };
    assert!(two_sets.triangles.iter().all(|t| t.second_uvs.is_some()));
    // Thin and solid glass, rough and smooth, one absorbing.
    let glass = strata::scene::load(&repo_path("scenes/glass.gltf"), None, None).unwrap().scene;
    assert!(glass.materials.iter().any(|m| !m.thin_walled && m.absorption != Vec3::ZERO));
    // A clearcoat (KHR_materials_clearcoat) over the plane's plastic.
    let mut coated = lit_plane(Point, 2.0, 8.0);
    for m in &mut coated.materials {
        (m.clearcoat, m.clearcoat_roughness) = (1.0, 0.3);
    }
    // KHR_materials_specular's colour on a plastic, and on the textured box by its own texture.
    let mut tinted = lit_plane(Point, 2.0, 8.0);
    for m in &mut tinted.materials {
        m.specular_color = Vec3::new(3.0, 1.0, 0.2);
    }
    let mut tinted_by_texture = sample("BoxTextured");
    for m in &mut tinted_by_texture.materials {
        (m.specular_color, m.specular_color_texture) = (Vec3::splat(5.0), Some(0));
    }
    let scenes = [
        lit_plane(Point, 2.0, 8.0),
        coated,
        tinted,
        tinted_by_texture,
        lit_plane(Spot { inner_cone_angle: 0.3, outer_cone_angle: 1.1 }, 3.0, 9.0),
        lit_plane(Directional, 1.0, 2.0),
        textured,
        coloured,
        two_sets,
        glass,
    ];
    for mut scene in scenes {
        if let Some(light) = scene.lights.first() {
            scene.name = format!("{:?}", light.kind);
            // A wide view over the plane, so the spot's cone edge is in the picture.
            scene.camera = strata::scene::Camera::look_at("wide", Vec3::new(0.0, -6.0, 6.0), Vec3::ZERO, Vec3::Z, 1.2);
        }
        let (width, height, spp) = (32, 32, 4);
        let data = SceneData::new(&scene, width, height);
        let pass = PassParams { footprint_spread: data.footprint_spread(height, spp), ..whole_image_pass(width, height, spp, 0, 4, 9) };
        let gpu_paths = gpu_path_radiance(&gpu, &data, &pass);
        let cpu_paths = cpu_path_radiance(&data, &pass);
        let divergent = count_divergent(&gpu_paths, &cpu_paths);
        assert!(divergent * 1000 < cpu_paths.len(), "{}: {divergent} of {} paths diverge", scene.name, cpu_paths.len());
        let lit = cpu_paths.iter().filter(|c| c.max_element() > 0.0).count();
        assert!(lit > cpu_paths.len() / 10, "{}: only {lit} lit paths", scene.name);
    }
}

#[test]
fn skinned_and_morphing_meshes_in_motion_match_the_cpu_reference_path_by_path() {
    // The strip's tip joint turning through the shutter, and the quad's weights keyed LINEAR:
    // keyed triangles posed on the host, traced by both devices with the motion-blur path.
    use crate::common::pose::{morphing_quad, skinned_strip};
    let Some(gpu) = context() else { return };
    let shutter = strata::scene::Shutter { open: 0.0, close: 1.0, segments: 4 };
    let load = |document: String| strata::scene::gltf::load_slice(document.as_bytes(), std::path::Path::new("posed.gltf"), None, Some(shutter)).unwrap().scene;
    let skinned = load(skinned_strip(0.0, true));
    let morphing = load(morphing_quad("", Some(("LINEAR", &[0.0, 1.0], &[0.0, 0.0, 1.0, 0.0]))));
    for scene in [skinned, morphing] {
        assert!(scene.triangles.iter().all(|t| t.motion.len() == 5), "the posed triangles are keyed");
        let (width, height, spp) = (32, 32, 4);
        let data = SceneData::new(&scene, width, height);
        let pass = whole_image_pass(width, height, spp, 0, 3, 5);
        let (gpu_paths, cpu_paths) = (gpu_path_radiance(&gpu, &data, &pass), cpu_path_radiance(&data, &pass));
        let divergent = count_divergent(&gpu_paths, &cpu_paths);
        assert!(divergent * 1000 < cpu_paths.len(), "{}: {divergent} of {} paths diverge", scene.name, cpu_paths.len());
        let seen = cpu_paths.iter().filter(|c| c.max_element() > 0.0).count();
        assert!(seen > cpu_paths.len() / 10, "{}: only {seen} paths carry light", scene.name);
    }
}

/// Grey Lambertian triangles with their face normals under a white sky, no lights.
fn under_the_sky(triangles: Vec<[Vec3; 3]>) -> strata::scene::Scene {
    let mut scene = lit_plane(strata::scene::PunctualLightKind::Point, 1.0, 1.0);
    scene.lights.clear();
    scene.environment = Vec3::ONE;
    let plane = scene.triangles[0].clone();
    scene.triangles = triangles
        .into_iter()
        .map(|positions| {
            let n = (positions[1] - positions[0]).cross(positions[2] - positions[0]).normalize();
            strata::scene::Triangle { positions, normals: [n; 3], ..plane.clone() }
        })
        .collect();
    scene
}

#[test]
fn a_traversal_that_fills_the_whole_stack_matches_the_cpu_reference() {
    // The spine of pairs nested in corner boxes (`common::bvh`), from inside the smallest box,
    // looking along the diagonal: every box holds the camera, so every child is hit and the
    // stack reaches its bound, MAX_DEPTH entries (all but eight of them in workgroup memory). The
    // only triangle the camera rays hit is in pair 53, whose node is the stack's 55th entry,
    // spilled only while it holds more than 62: a stack even one entry short (BVH_STACK_SIZE 63,
    // whose spill row is clamped at its end) loses it, and fails this. Every path must match the
    // CPU reference.
    use crate::common::bvh::{NESTED_PAIRS_EYE, deepest_stack, nested_pairs, spine_tree};
    let Some(gpu) = context() else { return };
    let (levels, hit) = (62, 53);
    let mut scene = under_the_sky(nested_pairs(levels, hit));
    scene.camera = strata::scene::Camera::look_at("along the diagonal", NESTED_PAIRS_EYE, NESTED_PAIRS_EYE + Vec3::ONE, Vec3::Z, 1e-6);
    let (width, height, spp) = (8, 8, 4);
    let data = SceneData::with_choices(DeviceScene::with_bvh_builder(&scene, width, height, &spine_tree), RenderChoices::default());
    assert_eq!(deepest_stack(&data), strata::bvh::MAX_DEPTH);
    let closest = strata::cpu::bvh::trace_closest(&data, NESTED_PAIRS_EYE, Vec3::ONE.normalize(), 0.0);
    assert_eq!(closest.triangle as usize, 2 * hit + 1, "{closest:?}");
    let pass = whole_image_pass(width, height, spp, 0, 2, 5);
    let gpu_paths = gpu_path_radiance(&gpu, &data, &pass);
    let cpu_paths = cpu_path_radiance(&data, &pass);
    let divergent = count_divergent(&gpu_paths, &cpu_paths);
    assert_eq!(divergent, 0, "{divergent} of {} paths diverge", cpu_paths.len());
}

#[test]
fn deep_traversal_stacks_match_the_cpu_reference() {
    // A row of 16384 tilted triangles along x whose boxes all contain the x axis but which the
    // axis never crosses (each lies in a plane y - z = 0.5), then a wall at the far end. A ray
    // along the axis descends the whole tree pushing every farther child, so the traversal stack
    // grows past the eight entries kept in registers and spills to workgroup memory; the only hit
    // is in the last node popped. Every path must match the CPU reference.
    let Some(gpu) = context() else { return };
    let count = 16384;
    let far = count as f32 + 1.0;
    let row = (0..count).map(|i| {
        let x = i as f32;
        [Vec3::new(x, 1.5, 1.0), Vec3::new(x + 0.5, -0.5, -1.0), Vec3::new(x, -0.5, -1.0)]
    });
    let wall = [Vec3::new(far, -5.0, -5.0), Vec3::new(far, 5.0, -5.0), Vec3::new(far, 0.0, 5.0)];
    let mut scene = under_the_sky(row.chain([wall]).collect());
    scene.camera = strata::scene::Camera::look_at("along the row", Vec3::new(-1.0, 0.0, 0.0), Vec3::new(far, 0.0, 0.0), Vec3::Z, 1e-6);
    let (width, height, spp) = (8, 8, 4);
    let data = SceneData::new(&scene, width, height);
    // Every child's box holds the axis: the ray fills the stack as far as the tree allows.
    let deepest = crate::common::bvh::deepest_stack(&data);
    assert!(deepest > 8, "the stack should outgrow its eight registers ({deepest} entries)");
    let pass = whole_image_pass(width, height, spp, 0, 1, 4);
    let gpu_paths = gpu_path_radiance(&gpu, &data, &pass);
    let cpu_paths = cpu_path_radiance(&data, &pass);
    // Camera rays reach the wall (whose lighting is the environment seen over the hemisphere,
    // albedo 0.5, below 1), never the environment directly.
    assert!(cpu_paths.iter().all(|c| c.max_element() < 0.9), "the camera rays must hit the far wall");
    let divergent = count_divergent(&gpu_paths, &cpu_paths);
    assert_eq!(divergent, 0, "{divergent} of {} paths diverge", cpu_paths.len());
}

#[test]
fn the_megakernel_traces_the_same_paths_as_the_wavefront_and_the_cpu() {
    // The megakernel calls the stages' functions in the stages' order, so each path must come out
    // as the wavefront computes it (fewer than one in a thousand may differ by more than 1e-3),
    // and as close to the CPU reference as the wavefront's, over the effects that change a path:
    // lights of every kind and emissive triangles, textures, thin and solid glass, an
    // environment map, depth of field, motion blur, and two samplers; and a whole render must
    // count the same rays.
    use strata::render::job::Job;
    let Some(gpu) = context() else { return };
    let settings_file = |name: &str| Job::prepare(Some(&repo_path(&format!("scenes/{name}"))), &Settings { film: FilmSettings { width: Some(32), height: Some(32), ..Default::default() }, ..Default::default() }).unwrap().data;
    // Each scene at 32x32 and 4 spp; the Cornell box at 64x64 and 8 spp, 32768 paths, twice the
    // megakernel's threads, so that they take paths from its pool.
    let mut scenes: Vec<(String, SceneData, u32, u32)> = ["environment.toml", "cornell-dof.toml", "motion-blur.toml", "glass.toml", "punctual-lights.toml"]
        .iter()
        .map(|name| (name.to_string(), settings_file(name), 32, 4))
        .collect();
    let textured = strata::scene::load(&repo_path("tests/data/gltf-samples/BoxTextured/BoxTextured.gltf"), None, None).unwrap().scene;
    scenes.push(("BoxTextured".into(), SceneData::new(&textured, 32, 32), 32, 4));
    let cornell = strata::scene::load_default(None).unwrap().scene;
    for kind in [SamplerKind::Independent, SamplerKind::Sobol] {
        let mut data = SceneData::new(&cornell, 64, 64);
        data.choose(|c| c.sampler = SamplerData::new(kind, 8, 2).0);
        scenes.push((format!("the Cornell box, {kind:?} samples"), data, 64, 8));
    }
    for (name, data, size, spp) in &scenes {
        let pass = PassParams { footprint_spread: data.footprint_spread(*size, *spp), ..whole_image_pass(*size, *size, *spp, 0, 6, 5) };
        let megakernel = gpu_path_radiance_by(&gpu, data, &pass, Integrator::Megakernel);
        let wavefront = gpu_path_radiance_by(&gpu, data, &pass, Integrator::Wavefront);
        let cpu_paths = cpu_path_radiance(data, &pass);
        let identical = megakernel.iter().zip(&wavefront).filter(|(m, w)| m == w).count();
        let against_wavefront = count_divergent(&megakernel, &wavefront);
        let (against_cpu, wavefront_against_cpu) = (count_divergent(&megakernel, &cpu_paths), count_divergent(&wavefront, &cpu_paths));
        eprintln!(
            "{name}: {identical} of {} paths bit for bit the wavefront's, {against_wavefront} diverge from them; {against_cpu} from the CPU's (the wavefront's: {wavefront_against_cpu})",
            megakernel.len()
        );
        assert!(against_wavefront * 1000 < cpu_paths.len(), "{name}: {against_wavefront} of {} paths diverge from the wavefront's", cpu_paths.len());
        assert!(against_cpu * 1000 <= wavefront_against_cpu * 1000 + cpu_paths.len(), "{name}: {against_cpu} of {} paths diverge from the CPU's, the wavefront's {wavefront_against_cpu}", cpu_paths.len());
        let lit = cpu_paths.iter().filter(|c| c.max_element() > 0.0).count();
        assert!(lit > cpu_paths.len() / 10, "{name}: only {lit} lit paths");
    }
    // Whole renders, uniform and adaptive (which feeds listed pixels), in film tiles: the same
    // film, bit for bit, and the same rays counted.
    use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings};
    let data = SceneData::new(&cornell, 32, 32);
    let adaptive = AdaptiveSettings { mode: AdaptiveMode::Rmse, target_error: 0.1, ..AdaptiveSettings::default() };
    for settings in [RenderSettings { width: 32, height: 32, spp: 8, tile_pixels: Some(256), ..Default::default() }, RenderSettings { width: 32, height: 32, spp: 64, adaptive, ..Default::default() }] {
        let by = |integrator| render(&data, &RenderSettings { integrator, ..settings.clone() }, Device::Gpu, Some(&gpu), |_| {}).unwrap();
        let (megakernel, wavefront) = (by(Integrator::Megakernel), by(Integrator::Wavefront));
        assert!(bytemuck::cast_slice::<_, u8>(&megakernel.film) == bytemuck::cast_slice::<_, u8>(&wavefront.film), "{settings:?}: the films differ");
        assert_eq!((megakernel.rays.extension, megakernel.rays.shadow), (wavefront.rays.extension, wavefront.rays.shadow), "{settings:?}: the rays counted");
    }
}
