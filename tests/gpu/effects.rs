//! Cameras, lights and effects against their answers on the WGSL wavefront (the cpu binary runs
//! the same checks on the reference), and every effect together, path by path, against the CPU.

use strata::render::settings::{FilmSettings, Settings, ShutterSettings};
use crate::common::effects::*;
use crate::common::whole_image_pass;
use crate::context;
use crate::equivalence::assert_paths_match_cpu;
use strata::gpu::GpuContext;
use strata::device_data::layouts::FilmPixel;
use strata::device_data::filters::FilterKind;
use strata::device_data::sampler_data::{SamplerData, SamplerKind};
use strata::device_data::scene_data::SceneData;
use strata::render::{Device, RenderSettings, render};
use strata::device_data::scene_data::LightSelection;

fn on(gpu: &GpuContext) -> impl Fn(&SceneData, &RenderSettings) -> Vec<FilmPixel> + '_ {
    move |data, settings| render(data, settings, Device::Gpu, Some(gpu), |_| {}).unwrap().film
}

#[test]
fn each_filter_renders_the_edge_convolved_with_it() {
    let Some(gpu) = context() else { return };
    check_filtered_edge(&on(&gpu));
}

#[test]
fn mitchell_aliases_less_than_the_box_on_the_slanted_edge() {
    let Some(gpu) = context() else { return };
    check_slanted_edge_aliasing(&on(&gpu));
}

#[test]
fn depth_of_field_keeps_focus_and_blurs_as_predicted() {
    let Some(gpu) = context() else { return };
    check_depth_of_field(&on(&gpu));
}

#[test]
fn an_orthographic_camera_sees_parallel_rays_and_a_footprint_of_one_pixel() {
    let Some(gpu) = context() else { return };
    check_orthographic_camera(&on(&gpu));
}

#[test]
fn the_specular_and_clearcoat_textures_scale_as_their_factors_do() {
    let Some(gpu) = context() else { return };
    check_specular_texture(&on(&gpu));
}

#[test]
fn each_bounce_adds_its_term_of_the_furnace_series() {
    let Some(gpu) = context() else { return };
    check_transport_series(&on(&gpu));
}

#[test]
fn a_rectangle_light_gives_its_closed_form_irradiance() {
    let Some(gpu) = context() else { return };
    check_rectangle_light_irradiance(&on(&gpu));
}

#[test]
fn uniform_and_power_light_selections_agree() {
    let Some(gpu) = context() else { return };
    check_light_selection_is_unbiased(&on(&gpu));
}

#[test]
fn every_effect_together_matches_the_cpu_reference_path_by_path() {
    // The pipelines specialized for a tabulated filter, a thin lens, Sobol points, uniform light
    // selection and no Russian roulette, against the CPU twin, path by path.
    let Some(gpu) = context() else { return };
    let scene = strata::scene::load_default(None).unwrap().scene;
    let (width, height, spp) = (32, 32, 8);
    for (filter, roulette) in [(FilterKind::Mitchell, false), (FilterKind::Lanczos, true)] {
        let mut data = SceneData::new(&scene, width, height);
        let focus = strata::cpu::camera::autofocus_distance(&data).unwrap();
        data.choose(|c| {
            c.sampler = SamplerData::new(SamplerKind::Sobol, spp, 5).0;
            (c.filter, c.filter_radius) = (filter, filter.default_radius());
            (c.lens_radius, c.focus_distance) = (0.2, focus);
            c.light_selection = LightSelection::Uniform;
            c.russian_roulette = roulette;
        });
        let pass = whole_image_pass(width, height, spp, 0, 8, 5);
        assert_paths_match_cpu(&gpu, &data, &pass, &format!("{filter:?}"));
    }
}

#[test]
fn an_environment_map_matches_the_cpu_reference_path_by_path() {
    // The Cornell box opened to a sky (its camera sees out of the front; light comes in there)
    // and a textured box under the same sky: light samples of the map, escaping rays with MIS.
    let Some(gpu) = context() else { return };
    let textured = strata::scene::load(&crate::common::repo_path("tests/data/gltf-samples/BoxTextured/BoxTextured.gltf"), None, None).unwrap().scene;
    let cornell = strata::scene::load_default(None).unwrap().scene;
    let (width, height, spp) = (32, 32, 8);
    for mut scene in [cornell, textured] {
        scene.set_environment_map(std::sync::Arc::new(sky_map(64, 32)), glam::Vec3::splat(0.7));
        let data = SceneData::new(&scene, width, height);
        let pass = whole_image_pass(width, height, spp, 0, 6, 13);
        assert_paths_match_cpu(&gpu, &data, &pass, &scene.name);
    }
}

#[test]
fn motion_blur_matches_the_cpu_reference_path_by_path() {
    // scenes/motion-blur.toml: glTF animations keyed through the shutter (a linear slide, a
    // rotation in eight segments), moving shadows and moving geometry seen by bounce rays, every
    // path against the CPU twin at its own instant; and the same scene with the shutter closed
    // at its opening instant, which must take the static fast path.
    use strata::render::job::Job;
    let Some(gpu) = context() else { return };
    let settings = crate::common::repo_path("scenes/motion-blur.toml");
    let job = Job::prepare(Some(&settings), &Settings { film: FilmSettings { width: Some(48), height: Some(36), ..Default::default() }, ..Default::default() }).unwrap();
    assert!(job.data.scene.has_motion() && strata::device_data::features::Features::of(&job.data).motion);
    let pass = whole_image_pass(48, 36, 8, 0, 6, 29);
    assert_paths_match_cpu(&gpu, &job.data, &pass, "motion-blur.toml");
    let closed = Job::prepare(Some(&settings), &Settings { shutter: ShutterSettings { close: Some(0.0), ..Default::default() }, film: FilmSettings { width: Some(48), ..Default::default() }, ..Default::default() }).unwrap();
    assert!(!closed.data.scene.has_motion());
}

#[test]
fn plain_scenes_render_bit_identically_with_every_effect_compiled_in() {
    // A static pinhole scene on pipelines specialized for it, and on pipelines with the lens,
    // textures, punctual lights, motion, shadow and environment stages all compiled and dispatched: every
    // path's radiance, and the film, bit for bit. The Cornell box (emitting triangles, black
    // environment) and BoxTextured (a texture under the white environment, no lights).
    use strata::device_data::features::Features;
    use strata::render::wavefront::Wavefront;
    let Some(gpu) = context() else { return };
    let textured = strata::scene::load(&crate::common::repo_path("tests/data/gltf-samples/BoxTextured/BoxTextured.gltf"), None, None).unwrap().scene;
    let cornell = strata::scene::load_default(None).unwrap().scene;
    let (width, height, spp) = (32, 32, 4);
    for scene in [cornell, textured] {
        let data = SceneData::new(&scene, width, height);
        assert_ne!(Features::of(&data), Features::ALL, "{}: the comparison needs effects the scene lacks", scene.name);
        let pass = whole_image_pass(width, height, spp, 0, 4, 21);
        let run = |features: Features| {
            let mut wavefront = Wavefront::with_features(&gpu, &data, features, &strata::gpu::shader::ShaderFiles::Embedded, width * height, pass.path_count, strata::render::wavefront::Integrator::Wavefront).unwrap();
            wavefront.submit_batch(&gpu, &pass).unwrap();
            gpu.wait().unwrap();
            let paths: Vec<[u32; 3]> = wavefront.read_paths(&gpu, pass.path_count).unwrap().iter().map(|p| p.radiance.map(f32::to_bits)).collect();
            let film: Vec<[u32; 3]> = wavefront.read_film(&gpu).unwrap().iter().map(|p| p.mean.map(f32::to_bits)).collect();
            (paths, film)
        };
        let (specialized, everything) = (run(Features::of(&data)), run(Features::ALL));
        let lit = specialized.0.iter().filter(|r| r.iter().any(|&b| f32::from_bits(b) > 0.0)).count();
        assert!(lit > specialized.0.len() / 2, "{}: only {lit} lit paths", scene.name);
        let differing = specialized.0.iter().zip(&everything.0).filter(|(a, b)| a != b).count();
        assert_eq!(differing, 0, "{}: {differing} paths differ", scene.name);
        assert!(specialized.1 == everything.1, "{}: the films differ", scene.name);
    }
}

#[test]
fn a_square_moving_sideways_blurs_into_the_linear_ramp_of_its_coverage() {
    let Some(gpu) = context() else { return };
    check_motion_blur_ramp(&on(&gpu));
}

#[test]
fn a_moving_light_gives_the_time_average_of_its_closed_form() {
    let Some(gpu) = context() else { return };
    check_moving_light_irradiance(&on(&gpu));
}

#[test]
fn a_normal_map_tilts_the_shading_normal_as_gltf_defines() {
    let Some(gpu) = context() else { return };
    check_normal_map(&on(&gpu));
}

#[test]
fn textures_are_filtered_over_each_sample_footprint() {
    let Some(gpu) = context() else { return };
    check_texture_footprint(&on(&gpu));
}

#[test]
fn an_emissive_texture_shapes_what_a_light_emits() {
    let Some(gpu) = context() else { return };
    check_emissive_texture(&on(&gpu));
}

#[test]
fn every_texture_reads_the_coordinate_set_it_names() {
    let Some(gpu) = context() else { return };
    check_texture_coordinate_sets(&on(&gpu));
}

#[test]
fn alpha_masks_and_blends_let_rays_through_as_gltf_defines() {
    let Some(gpu) = context() else { return };
    check_alpha_modes(&on(&gpu));
}

#[test]
fn a_thin_pane_transmits_what_its_coat_does_not_reflect() {
    let Some(gpu) = context() else { return };
    check_thin_transmission(&on(&gpu));
}

#[test]
fn a_point_light_falls_off_as_the_inverse_square() {
    let Some(gpu) = context() else { return };
    check_inverse_square_falloff(&on(&gpu));
}

#[test]
fn an_area_light_casts_the_penumbra_geometry_predicts() {
    let Some(gpu) = context() else { return };
    check_penumbra_width(&on(&gpu));
}

#[test]
fn the_environment_map_is_seen_where_its_convention_puts_it() {
    let Some(gpu) = context() else { return };
    check_environment_map_seen_directly(&on(&gpu));
}

#[test]
fn the_environment_map_lights_a_floor_with_its_exact_irradiance() {
    let Some(gpu) = context() else { return };
    check_environment_map_irradiance(&on(&gpu));
}

#[test]
fn the_error_estimate_is_calibrated_and_the_stopping_rule_nearly_unbiased() {
    let Some(gpu) = context() else { return };
    crate::common::adaptive::check_error_is_calibrated(&on(&gpu));
}

#[test]
fn adaptive_pixels_continue_their_own_sample_streams() {
    let Some(gpu) = context() else { return };
    crate::common::adaptive::check_adaptive_pixels_continue_their_streams(&on(&gpu));
}

#[test]
fn adaptive_sampling_gives_each_pixel_the_samples_the_cpu_gives_it() {
    // The decisions are made on the host from films that agree to f32 rounding: the sample
    // counts agree for nearly every pixel, and the images where they agree.
    use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings};
    let Some(gpu) = context() else { return };
    let scene = crate::common::load_scene("scenes/cornell-box.gltf");
    let data = SceneData::new(&scene, 24, 24);
    let adaptive = AdaptiveSettings { mode: AdaptiveMode::Confidence, target_error: 0.25, ..Default::default() };
    let settings = RenderSettings { width: 24, height: 24, spp: 512, max_depth: 4, seed: 6, adaptive, ..Default::default() };
    let on_gpu = render(&data, &settings, Device::Gpu, Some(&gpu), |_| {}).unwrap().film;
    let on_cpu = render(&data, &settings, Device::Cpu, None, |_| {}).unwrap().film;
    let same = on_gpu.iter().zip(&on_cpu).filter(|(g, c)| g.sample_count == c.sample_count).count();
    let counts = |film: &[strata::device_data::layouts::FilmPixel]| film.iter().map(|p| p.sample_count as u64).sum::<u64>();
    eprintln!("{same} of {} pixels took as many samples on both devices ({} and {} in all)", on_gpu.len(), counts(&on_gpu), counts(&on_cpu));
    assert!(same * 100 >= on_gpu.len() * 98, "only {same} of {} pixels took the same samples", on_gpu.len());
    assert!(counts(&on_gpu) < 512 * on_gpu.len() as u64 * 3 / 4, "adaptive sampling should stop many pixels early here");
    for (i, (g, c)) in on_gpu.iter().zip(&on_cpu).enumerate().filter(|(_, (g, c))| g.sample_count == c.sample_count) {
        for k in 0..3 {
            assert!((g.mean[k] - c.mean[k]).abs() <= 1e-3 * c.mean[k].abs().max(1e-2), "pixel {i}: gpu {g:?} cpu {c:?}");
        }
    }
}

#[test]
fn contrast_samples_on_at_two_levels_and_halves_stop_by_cycles_error() {
    let Some(gpu) = context() else { return };
    crate::common::adaptive::check_contrast_and_halves_modes(&on(&gpu));
}

#[test]
fn the_rmse_mode_reaches_its_target() {
    let Some(gpu) = context() else { return };
    crate::common::adaptive::check_rmse_mode_reaches_its_target(&on(&gpu));
}

#[test]
fn depth_of_field_leaves_the_other_dimensions_their_samples() {
    let Some(gpu) = context() else { return };
    check_dimensions_stay_fixed_under_depth_of_field(&on(&gpu));
}

#[test]
fn clear_glass_is_invisible_in_a_white_furnace() {
    let Some(gpu) = context() else { return };
    check_glass_is_invisible_in_a_furnace(&on(&gpu));
}

#[test]
fn a_solid_absorbs_as_beer_lambert_says() {
    let Some(gpu) = context() else { return };
    check_absorption_follows_beer_lambert(&on(&gpu));
}

#[test]
fn white_core_gltf_materials_vanish_in_a_white_furnace() {
    let Some(gpu) = context() else { return };
    check_white_materials_vanish_in_a_furnace(&on(&gpu));
}

#[test]
fn a_quantized_copy_of_the_duck_renders_as_the_original() {
    let Some(gpu) = context() else { return };
    crate::common::quantization::check_quantized_duck_renders_as_the_original(&on(&gpu));
}
