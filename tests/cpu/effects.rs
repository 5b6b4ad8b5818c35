//! Cameras, lights and effects against their answers, on the CPU reference (the gpu binary runs
//! the same checks on the wavefront), and the filters' own properties.

use crate::common::effects::*;
use strata::device_data::layouts::FilmPixel;
use strata::device_data::filters::FilterKind;
use strata::device_data::scene_data::SceneData;
use strata::render::{Device, RenderSettings, render};

fn cpu(data: &SceneData, settings: &RenderSettings) -> Vec<FilmPixel> {
    render(data, settings, Device::Cpu, None, |_| {}).unwrap().film
}

const FILTERS: [FilterKind; 5] = [FilterKind::Box, FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::Lanczos];

#[test]
fn filter_profiles_have_their_support_and_shape() {
    for kind in FILTERS {
        let r = kind.default_radius() as f64;
        assert_eq!(kind.evaluate(r * 1.0001, r), 0.0, "{kind:?} outside its support");
        assert!(kind.evaluate(0.0, r) > 0.0 && kind.integral(r) > 0.0, "{kind:?}");
        let negative = (0..1000).any(|i| kind.evaluate(r * i as f64 / 1000.0, r) < 0.0);
        assert_eq!(negative, matches!(kind, FilterKind::Mitchell | FilterKind::Lanczos), "{kind:?}: negative lobes");
    }
    // Each profile's integral at its default radius r against its closed form: box 2r, tent r,
    // the Gaussian (sigma = r/3, less its value at r) sigma sqrt(2 pi) erf(3/sqrt 2) - 2r e^-4.5,
    // Mitchell-Netravali (B = C = 1/3 over [-2, 2]) exactly 1, and Lanczos (a = 3): writing
    // sin(pi x) sin(pi x/3) as a difference of cosines and integrating by parts,
    // (4 Si(4 pi) - 2 Si(2 pi)) / pi.
    use std::f64::consts::PI;
    let sigma = 0.5;
    for (kind, exact) in [
        (FilterKind::Box, 1.0),
        (FilterKind::Tent, 1.0),
        (FilterKind::Gaussian, sigma * (2.0 * PI).sqrt() * erf(3.0 / 2f64.sqrt()) - 3.0 * (-4.5f64).exp()),
        (FilterKind::Mitchell, 1.0),
        (FilterKind::Lanczos, (4.0 * sine_integral(4.0 * PI) - 2.0 * sine_integral(2.0 * PI)) / PI),
    ] {
        let integral = kind.integral(kind.default_radius() as f64);
        assert!((integral - exact).abs() < 1e-9, "{kind:?} integrates to {integral}, not {exact}");
    }
}

/// Power series, in f64: Si(x) = sum (-1)^n x^(2n+1) / ((2n+1) (2n+1)!), erf(x) = 2/sqrt(pi) sum
/// (-1)^n x^(2n+1) / (n! (2n+1)); for the arguments here (at most 4 pi) the terms' cancellation
/// costs under 6 of f64's 16 digits.
fn sine_integral(x: f64) -> f64 {
    let (mut term, mut sum) = (x, 0.0);
    for n in 0..80 {
        let k = (2 * n + 1) as f64;
        sum += term / k;
        term *= -x * x / ((k + 1.0) * (k + 2.0));
    }
    sum
}

fn erf(x: f64) -> f64 {
    let (mut term, mut sum) = (x, 0.0);
    for n in 0..80 {
        sum += term / (2 * n + 1) as f64;
        term *= -x * x / (n + 1) as f64;
    }
    2.0 / std::f64::consts::PI.sqrt() * sum
}

#[test]
fn filter_importance_sampling_reproduces_each_filter() {
    // The weighted offsets must have the filter as their density: per 1D bin, the mean weight of
    // the samples falling there equals the filter's integral over the bin over its total integral
    // (the 256-piece table differs from the profile by its midpoint averaging only, and the bins
    // hold whole pieces). Offsets stay within the support. The inputs are an n x n grid, so the
    // only error is the grid's: per axis, the count of points in a run of pieces of one sign is
    // within 1 of n times its probability, so the mean weight is off by at most scale * runs / n.
    use strata::cpu::filter::sample_filter;
    for kind in FILTERS {
        let radius = kind.default_radius();
        let r = radius as f64;
        let mut data = SceneData::new(&crate::common::load_scene("scenes/cornell-box.gltf"), 4, 4);
        data.choose(|c| (c.filter, c.filter_radius) = (kind, radius));
        let bins = 16usize;
        let mut weight_per_bin = vec![0.0f64; bins];
        let n = 1024usize;
        for i in 0..n {
            for j in 0..n {
                let s = sample_filter(&data, [(i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32]);
                assert!(s.offset.abs().max_element() <= radius * (1.0 + 1e-6), "{kind:?}: offset {}", s.offset);
                let bin = (((s.offset.x + radius) / (2.0 * radius) * bins as f32) as usize).min(bins - 1);
                weight_per_bin[bin] += s.weight as f64 / (n * n) as f64;
            }
        }
        let profile = |x: f64| kind.evaluate(x, r);
        let signs: Vec<bool> = (0..4096).map(|k| profile(-r + 2.0 * r * (k as f64 + 0.5) / 4096.0) >= 0.0).collect();
        let runs = 1 + signs.windows(2).filter(|w| w[0] != w[1]).count();
        let scale = kind.absolute_integral(r) / kind.integral(r);
        let per_axis = scale * runs as f64 / n as f64;
        let total: f64 = weight_per_bin.iter().sum();
        assert!((total - 1.0).abs() < 2.0 * per_axis + per_axis * per_axis, "{kind:?}: the mean weight is {total}, not 1 (+- {per_axis:.1e} per axis)");
        for (b, w) in weight_per_bin.iter().enumerate() {
            let (x0, x1) = (-r + 2.0 * r * b as f64 / bins as f64, -r + 2.0 * r * (b + 1) as f64 / bins as f64);
            let expected = (0..400).map(|k| profile(x0 + (x1 - x0) * (k as f64 + 0.5) / 400.0)).sum::<f64>() / 400.0 * (x1 - x0) / kind.integral(r);
            // The bin's own edges and sign changes, each within one grid point, and the other axis.
            let bound = scale * scale * (2.0 + runs as f64) / n as f64 + expected.abs() * per_axis;
            assert!((w - expected).abs() < bound, "{kind:?}: bin {b} holds {w:.5}, the filter {expected:.5} (+- {bound:.1e})");
        }
    }
}

#[test]
fn each_filter_renders_the_edge_convolved_with_it() {
    check_filtered_edge(&cpu);
}

#[test]
fn mitchell_aliases_less_than_the_box_on_the_slanted_edge() {
    check_slanted_edge_aliasing(&cpu);
}

#[test]
fn depth_of_field_keeps_focus_and_blurs_as_predicted() {
    check_depth_of_field(&cpu);
}

#[test]
fn an_orthographic_camera_sees_parallel_rays_and_a_footprint_of_one_pixel() {
    check_orthographic_camera(&cpu);
}

#[test]
fn the_specular_and_clearcoat_textures_scale_as_their_factors_do() {
    check_specular_texture(&cpu);
}

#[test]
fn each_bounce_adds_its_term_of_the_furnace_series() {
    check_transport_series(&cpu);
}

#[test]
fn a_rectangle_light_gives_its_closed_form_irradiance() {
    check_rectangle_light_irradiance(&cpu);
}

#[test]
fn uniform_and_power_light_selections_agree() {
    check_light_selection_is_unbiased(&cpu);
}

#[test]
fn a_square_moving_sideways_blurs_into_the_linear_ramp_of_its_coverage() {
    check_motion_blur_ramp(&cpu);
}

#[test]
fn a_moving_light_gives_the_time_average_of_its_closed_form() {
    check_moving_light_irradiance(&cpu);
}

#[test]
fn a_normal_map_tilts_the_shading_normal_as_gltf_defines() {
    check_normal_map(&cpu);
}

#[test]
fn textures_are_filtered_over_each_sample_footprint() {
    check_texture_footprint(&cpu);
}

#[test]
fn an_emissive_texture_shapes_what_a_light_emits() {
    check_emissive_texture(&cpu);
}

#[test]
fn every_texture_reads_the_coordinate_set_it_names() {
    check_texture_coordinate_sets(&cpu);
}

#[test]
fn alpha_masks_and_blends_let_rays_through_as_gltf_defines() {
    check_alpha_modes(&cpu);
}

#[test]
fn a_thin_pane_transmits_what_its_coat_does_not_reflect() {
    check_thin_transmission(&cpu);
}

#[test]
fn a_point_light_falls_off_as_the_inverse_square() {
    check_inverse_square_falloff(&cpu);
}

#[test]
fn an_area_light_casts_the_penumbra_geometry_predicts() {
    check_penumbra_width(&cpu);
}

#[test]
fn the_environment_map_is_seen_where_its_convention_puts_it() {
    check_environment_map_seen_directly(&cpu);
}

#[test]
fn the_environment_map_lights_a_floor_with_its_exact_irradiance() {
    check_environment_map_irradiance(&cpu);
}

#[test]
fn environment_sampling_follows_its_density() {
    // Directions from sample_environment, binned by the texel they fall in, against the texels'
    // probabilities (luminance times sin(theta) of the row, normalized): chi-squared. And each
    // sample's density equals environment_pdf of its direction, which integrates to 1 over the
    // sphere (texel by texel: the pdf times the texel's solid angle summed).
    use strata::cpu::environment::{environment_pdf, environment_uv, sample_environment};
    let (w, h) = (32u32, 16u32);
    let map = sky_map(w, h);
    let mut scene = crate::common::furnace();
    scene.set_environment_map(std::sync::Arc::new(map.clone()), glam::Vec3::ONE);
    let data = SceneData::new(&scene, 4, 4);
    let weights: Vec<f64> = map
        .texels
        .iter()
        .enumerate()
        .map(|(i, t)| (t[0] + t[1] + t[2]) as f64 / 3.0 * (std::f64::consts::PI * ((i as u32 / w) as f64 + 0.5) / h as f64).sin())
        .collect();
    let total: f64 = weights.iter().sum();
    let probabilities: Vec<f64> = weights.iter().map(|x| x / total).collect();
    let n = 1u32 << 20;
    let mut counts = vec![0.0f64; (w * h) as usize];
    for i in 0..n {
        let u = strata::cpu::rng::pcg4d([i, 7, 0, 0]);
        let s = sample_environment(&data, [strata::cpu::rng::u32_to_unit_float(u[0]), strata::cpu::rng::u32_to_unit_float(u[1])]);
        assert!(s.pdf > 0.0 && (s.wi.length() - 1.0).abs() < 1e-5, "sample {i}: {s:?}");
        let uv = environment_uv(s.wi);
        let (x, y) = (((uv.x * w as f32) as u32).min(w - 1), ((uv.y * h as f32) as u32).min(h - 1));
        counts[(y * w + x) as usize] += 1.0;
        // Away from texel edges (where rounding of uv -> direction -> uv may cross into the
        // neighbour, whose density differs), the evaluated density is the sampled one.
        let edge = |x: f32, n: u32| ((x * n as f32).fract() - 0.5).abs() > 0.5 - 1e-3;
        let pdf = environment_pdf(&data, s.wi);
        assert!(edge(uv.x, w) || edge(uv.y, h) || (pdf - s.pdf).abs() <= 1e-3 * s.pdf, "sample {i}: density {} sampled, {pdf} evaluated", s.pdf);
    }
    crate::common::chi2::chi2_test("environment map", &counts, &probabilities, 1e-4).unwrap();
    // The density integrates to 1: per texel, by a 16 x 16 midpoint rule in (u, v).
    let mut integral = 0.0f64;
    for y in 0..h {
        for x in 0..w {
            for j in 0..16 {
                for k in 0..16 {
                    let uv = glam::Vec2::new((x as f32 + (k as f32 + 0.5) / 16.0) / w as f32, (y as f32 + (j as f32 + 0.5) / 16.0) / h as f32);
                    let d = strata::cpu::environment::environment_direction(uv);
                    let jacobian = 2.0 * std::f64::consts::PI.powi(2) * (std::f64::consts::PI * uv.y as f64).sin();
                    integral += environment_pdf(&data, d) as f64 * jacobian / (w * h * 256) as f64;
                }
            }
        }
    }
    assert!((integral - 1.0).abs() < 1e-3, "the environment density integrates to {integral}");
}

#[test]
fn the_error_estimate_is_calibrated_and_the_stopping_rule_nearly_unbiased() {
    crate::common::adaptive::check_error_is_calibrated(&cpu);
}

#[test]
fn adaptive_pixels_continue_their_own_sample_streams() {
    crate::common::adaptive::check_adaptive_pixels_continue_their_streams(&cpu);
}

#[test]
fn contrast_samples_on_at_two_levels_and_halves_stop_by_cycles_error() {
    crate::common::adaptive::check_contrast_and_halves_modes(&cpu);
}

#[test]
fn the_rmse_mode_reaches_its_target() {
    crate::common::adaptive::check_rmse_mode_reaches_its_target(&cpu);
}

#[test]
fn the_rmse_mode_allocates_samples_in_proportion_to_the_standard_deviation() {
    // Four grey pixels of mean 1 with 100 samples each, standard deviations 0.1, 0.1, 0.1 and 3:
    // Neyman's count n_p = g sigma_p g sum(sigma) / (P M), g the chi-squared guard at 100 samples
    // and M = (0.05 x 1)^2, is below 100 for the quiet three and far above for the loud one.
    use strata::render::adaptive::{AdaptiveMode, AdaptiveSettings, Controller};
    use strata::render::confidence::interval_factors;
    let sigmas = [0.1f64, 0.1, 0.1, 3.0];
    let film: Vec<FilmPixel> = sigmas
        .iter()
        .map(|s| FilmPixel { mean: [1.0; 3], sample_count: 100, luminance_m2: (s * s * 99.0) as f32, ..Default::default() })
        .collect();
    let adaptive = AdaptiveSettings { mode: AdaptiveMode::Rmse, target_error: 0.05, ..Default::default() };
    let decision = Controller::new(adaptive).decide(&film, 4, 1, 4096);
    let g = interval_factors(0.95, 100).unwrap().sigma_upper;
    let neyman = |s: f64| g * s * g * sigmas.iter().sum::<f64>() / (4.0 * 0.05f64.powi(2));
    assert!(neyman(0.1) < 100.0 && neyman(3.0) > 100.0);
    assert_eq!(decision.converged, 3, "{decision:?}");
    assert!((decision.worst - neyman(3.0) / 100.0).abs() < 1e-3 * decision.worst, "{decision:?}, expected {}", neyman(3.0) / 100.0);
}

#[test]
fn depth_of_field_leaves_the_other_dimensions_their_samples() {
    check_dimensions_stay_fixed_under_depth_of_field(&cpu);
}

#[test]
fn clear_glass_is_invisible_in_a_white_furnace() {
    check_glass_is_invisible_in_a_furnace(&cpu);
}

#[test]
fn a_solid_absorbs_as_beer_lambert_says() {
    check_absorption_follows_beer_lambert(&cpu);
}

#[test]
fn white_core_gltf_materials_vanish_in_a_white_furnace() {
    check_white_materials_vanish_in_a_furnace(&cpu);
}

#[test]
fn a_quantized_copy_of_the_duck_renders_as_the_original() {
    crate::common::quantization::check_quantized_duck_renders_as_the_original(&cpu);
}
