//! The effect checks of the effects tests (docs/hard-cases.md has the numerics), written once
//! against a `Renderer` so both binaries run them: the cpu binary on the CPU reference, the gpu
//! binary on the WGSL wavefront.

use strata::render::settings::{FilmSettings, Settings};
use glam::Vec3;
use std::sync::Arc;
use strata::device_data::layouts::FilmPixel;
use strata::render::RenderSettings;
use strata::device_data::scene_data::SceneData;
use strata::scene::environment::EnvironmentMap;
use strata::device_data::scene_data::MaterialModel;
use strata::scene::{Camera, Material, Scene, Triangle};

/// Renders a scene's data with the given settings, returning the film.
pub type Renderer<'a> = &'a dyn Fn(&SceneData, &RenderSettings) -> Vec<FilmPixel>;

pub fn quad(centre: Vec3, u: Vec3, v: Vec3, material: u32) -> [Triangle; 2] {
    let n = u.cross(v).normalize();
    let p = [centre - u - v, centre + u - v, centre + u + v, centre - u + v];
    let t = |a: usize, b: usize, c: usize| Triangle { positions: [p[a], p[b], p[c]], normals: [n; 3], uvs: Default::default(), material, motion: Vec::new(), tangents: None, colors: None, second_uvs: None };
    [t(0, 1, 2), t(0, 2, 3)]
}

/// A small emitting square (half-size `half`, radiance 1, facing the camera) on the view axis at
/// distance `distance`, seen from the origin looking along +z with a vertical field of `yfov`.
pub fn point_emitter(distance: f32, half: f32, yfov: f32) -> Scene {
    Scene {
        environment_map: None,
        name: "point".into(),
        triangles: quad(Vec3::new(0.0, 0.0, distance), Vec3::X * half, Vec3::Y * half, 0).to_vec(),
        materials: vec![Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() }],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("axis", Vec3::ZERO, Vec3::Z, Vec3::Y, yfov),
        environment: Vec3::ZERO,
    }
}

/// The light's second moment about its centroid, E[r^2] in pixels^2, with its standard error
/// from each pixel's sample variance (the delta method; the film's Welford sums give it).
pub fn second_moment(film: &[FilmPixel], width: u32) -> (f64, f64) {
    let position = |i: usize| ((i as u32 % width) as f64 + 0.5, (i as u32 / width) as f64 + 0.5);
    let mass = |p: &FilmPixel| p.mean[0] as f64;
    let sum: f64 = film.iter().map(mass).sum();
    let (cx, cy) = film.iter().enumerate().fold((0.0, 0.0), |(x, y), (i, p)| (x + mass(p) * position(i).0, y + mass(p) * position(i).1));
    let (cx, cy) = (cx / sum, cy / sum);
    let q = |i: usize| (position(i).0 - cx).powi(2) + (position(i).1 - cy).powi(2);
    let r2 = film.iter().enumerate().map(|(i, p)| mass(p) * q(i)).sum::<f64>() / sum;
    let variance = film
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let n = p.sample_count as f64;
            p.m2[0] as f64 / (n * (n - 1.0)) * ((q(i) - r2) / sum).powi(2)
        })
        .sum::<f64>();
    (r2, variance.sqrt())
}

/// Depth of field, by the thin lens: every ray through a film point meets the focus plane where
/// the pinhole ray does, so a flat emitter in that plane renders as through a pinhole; one at
/// distance d blurs into a uniform disc of radius R |F - d| / d on the focus plane (the rays from
/// all lens points through one point), whose image has E[r^2] = rho^2 / 2 plus the emitter's own
/// s^2 / 6 (a square of side s pixels; variances of a convolution add).
pub fn check_depth_of_field(render: Renderer) {
    use strata::device_data::sampler_data::{SamplerData, SamplerKind};
    let (size, yfov, lens, focus) = (129u32, 0.5f32, 1.2f32, 10.0f32);
    let spp = 256;
    let settings = RenderSettings { width: size, height: size, spp, max_depth: 0, ..Default::default() };
    let pixels_per_unit_at = |d: f32| size as f64 / (2.0 * d as f64 * (yfov as f64 / 2.0).tan());
    let side = 4.0; // pixels: large enough for thousands of rays to find it through the lens
    let scene = |d: f32| {
        let mut data = SceneData::new(&point_emitter(d, (side / 2.0 / pixels_per_unit_at(d)) as f32, yfov), size, size);
        data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Sobol, spp, 0).0);
        data
    };
    // In focus: the pinhole's image. Only samples within rounding of the square's edge may differ.
    let pinhole = render(&scene(focus), &settings);
    let mut in_focus = scene(focus);
    in_focus.choose(|c| (c.lens_radius, c.focus_distance) = (lens, focus));
    let lens_film = render(&in_focus, &settings);
    let total: f64 = pinhole.iter().map(|p| p.mean[0] as f64).sum();
    let difference: f64 = pinhole.iter().zip(&lens_film).map(|(a, b)| (a.mean[0] as f64 - b.mean[0] as f64).abs()).sum();
    assert!(difference < 1e-3 * total, "in focus, the lens image differs from the pinhole's by {:.4} of the light", difference / total);
    for distance in [5.0f32, 20.0] {
        let mut data = scene(distance);
        data.choose(|c| (c.lens_radius, c.focus_distance) = (lens, focus));
        let (r2, error) = second_moment(&render(&data, &settings), size);
        let rho = lens as f64 * (focus - distance).abs() as f64 / distance as f64 * pixels_per_unit_at(focus);
        // Pixels place light at their centres: +-1/12 px^2 per axis at most, by how the disc's
        // edge crosses them (Sheppard's correction for smooth edges, minus it for sharp ones).
        let predicted = rho * rho / 2.0 + side * side / 6.0;
        let bound = 5.0 * error + 2.0 / 12.0;
        assert!((r2 - predicted).abs() < bound, "at distance {distance}: E[r^2] = {r2:.3} px^2 (+- {error:.3}), predicted {predicted:.3} for a blur radius of {rho:.2} px");
    }
}

/// Each pixel filter renders a slanted edge as the edge convolved with the filter, at pixel
/// centres: a half-plane of radiance 1 (its edge 5 degrees off the vertical) on the plane z = 10,
/// which the camera maps to the film affinely, so inside(p) is a . p + c >= 0 and the convolution
/// is a 1D integral of f(dx) times the filter's tail beyond the edge in dy. Every pixel must
/// agree within its standard error, chi-squared over all pixels. The variance is the exact one,
/// not the sample's (which is zero where all 1024 samples happened to land inside): a sample
/// weighs +-s^2 (s the integral of |f| over that of f, per axis) where it lands inside, and
/// lands by |f|, so E[X^2] = s^4 (|f| * coverage) / (integral of |f|)^2.
pub fn check_filtered_edge(render: Renderer) {
    use strata::device_data::filters::FilterKind;
    use strata::device_data::sampler_data::{SamplerData, SamplerKind};
    let (size, spp) = (24u32, 1024u32);
    let angle = 5f32.to_radians();
    let across = Vec3::new(angle.cos(), angle.sin(), 0.0); // the edge's normal
    let along = Vec3::new(-angle.sin(), angle.cos(), 0.0);
    let offset = 0.03; // of the edge from the view axis, in plane units (the film sees [-1, 1]^2)
    let (far, centre) = (100.0, Vec3::new(0.0, 0.0, 10.0));
    let scene = Scene {
        environment_map: None,
        name: "slanted edge".into(),
        triangles: quad(centre + across * (offset + far / 2.0), along * far, across * (far / 2.0), 0).to_vec(),
        materials: vec![Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() }],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * 0.1f32.atan()),
        environment: Vec3::ZERO,
    };
    // The affine edge function on the film, from the camera's own rays.
    let probe = SceneData::new(&scene, size, size);
    let edge = |x: f32, y: f32| {
        let ray = strata::cpu::camera::generate_camera_ray(&probe, glam::Vec2::new(x, y), size, size, [0.5, 0.5]);
        ((ray.origin + ray.direction * (10.0 / ray.direction.z)).dot(across) - offset) as f64
    };
    let (c, ax, ay) = (edge(0.0, 0.0), edge(1.0, 0.0) - edge(0.0, 0.0), edge(0.0, 1.0) - edge(0.0, 0.0));
    for kind in [FilterKind::Box, FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::Lanczos] {
        let r = kind.default_radius() as f64;
        let (signed, absolute) = (|x: f64| kind.evaluate(x, r), |x: f64| kind.evaluate(x, r).abs());
        let (signed, absolute) = (EdgeConvolution::new(&signed, r), EdgeConvolution::new(&absolute, r));
        let (integral, absolute_integral) = (kind.integral(r), kind.absolute_integral(r));
        let mut data = SceneData::new(&scene, size, size);
        data.choose(|c| (c.filter, c.filter_radius) = (kind, r as f32));
        data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Independent, spp, 0).0);
        let film = render(&data, &RenderSettings { width: size, height: size, spp, max_depth: 0, seed: 11, ..Default::default() });
        let (mut chi2, mut dof) = (0.0, 0usize);
        for (i, p) in film.iter().enumerate() {
            let (px, py) = ((i as u32 % size) as f64 + 0.5, (i as u32 / size) as f64 + 0.5);
            let mean = signed.at([ax, ay, c], [px, py]) / (integral * integral);
            let square = absolute.at([ax, ay, c], [px, py]) * absolute_integral.powi(2) / integral.powi(4);
            let variance = (square - mean * mean).max(0.0) / p.sample_count as f64;
            let difference = p.mean[0] as f64 - mean;
            if variance > 1e-9 {
                chi2 += difference * difference / variance;
                dof += 1;
            } else {
                assert!(difference.abs() < 1e-4, "{kind:?}: pixel {i} is {}, the convolution {mean}, and can be nothing else", p.mean[0]);
            }
        }
        // Chi-squared with one degree of freedom per pixel that can vary: mean k, deviation sqrt(2 k).
        let k = dof as f64;
        let limit = k + 5.0 * (2.0 * k).sqrt();
        assert!(dof > 0 && chi2 < limit, "{kind:?}: chi-squared {chi2:.1} over {dof} pixels (limit {limit:.1})");
    }
}

/// Aliasing on the shipped slanted edge (`scenes/slanted-edge.toml`), measured as ISO 12233
/// does: the share of the edge's modulation transfer above the pixel grid's Nyquist frequency
/// (0.5 cycles per pixel), which the grid folds back as jaggies. The filters' own transforms
/// predict it (the projection of f(x) f(y) across the 5 degree edge, times the quarter-pixel
/// bins' sinc, |MTF|^2 up to 2 cycles per pixel): box 15.9%, tent 4.5%, Gaussian 2.5%, Mitchell
/// 3.0%, Lanczos 2.7% (measured at 1024 spp: 14.4, 5.2, 3.0, 3.7, 4.2; the window lowers the
/// box's share, noise raises the others'). Mitchell must alias less than half as much as the box
/// (the prediction is a fifth).
pub fn check_slanted_edge_aliasing(render: Renderer) {
    use strata::device_data::filters::FilterKind;
    use strata::render::job::Job;
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/slanted-edge.toml");
    let mut report = Vec::new();
    for kind in [FilterKind::Box, FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::Lanczos] {
        let job = Job::prepare(Some(&path), &Settings { film: FilmSettings { filter: Some(kind), ..Default::default() }, ..Default::default() }).unwrap();
        let film = render(&job.data, &job.settings);
        let (width, height) = (job.settings.width as usize, job.settings.height as usize);
        let values: Vec<f64> = film.iter().map(|p| p.mean[0] as f64).collect();
        report.push((kind, aliased_energy(&values, width, height)));
    }
    eprintln!("energy above Nyquist on the slanted edge: {}", report.iter().map(|(k, e)| format!("{k:?} {:.1}%", e * 100.0)).collect::<Vec<_>>().join(", "));
    let of = |kind: FilterKind| report.iter().find(|(k, _)| *k == kind).unwrap().1;
    assert!(of(FilterKind::Mitchell) < 0.5 * of(FilterKind::Box), "Mitchell aliases {:.3}, the box {:.3}", of(FilterKind::Mitchell), of(FilterKind::Box));
    assert!((0.12..0.20).contains(&of(FilterKind::Box)), "the box's super-Nyquist energy {:.3}, predicted 0.16", of(FilterKind::Box));
}

/// The slanted-edge measurement: the edge located in the image itself (each row's centroid of
/// its differences, a least-squares line through the rows), every pixel binned by its distance
/// from that line into an edge profile at a quarter pixel, the profile's derivative (the line
/// spread function) Hann-windowed and transformed; the share of its |DFT|^2 above 0.5 cycles
/// per pixel (of all up to the bins' own Nyquist, 2 cycles per pixel).
pub fn aliased_energy(values: &[f64], width: usize, height: usize) -> f64 {
    let (mut sy, mut sx, mut syy, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for y in 0..height {
        let row = &values[y * width..(y + 1) * width];
        let steps: Vec<f64> = row.windows(2).map(|w| w[1] - w[0]).collect();
        let total: f64 = steps.iter().sum();
        // Between the centres of pixels i and i + 1 (at i + 0.5 and i + 1.5).
        let x = steps.iter().enumerate().map(|(i, d)| (i as f64 + 1.0) * d).sum::<f64>() / total;
        let yc = y as f64 + 0.5;
        (sy, sx, syy, sxy) = (sy + yc, sx + x, syy + yc * yc, sxy + x * yc);
    }
    let n = height as f64;
    let slope = (n * sxy - sx * sy) / (n * syy - sy * sy);
    let intercept = (sx - slope * sy) / n;
    let (bin, half_span) = (0.25, 8.0);
    let bins = (2.0 * half_span / bin) as usize;
    let (mut sums, mut counts) = (vec![0.0; bins], vec![0usize; bins]);
    for (i, v) in values.iter().enumerate() {
        let (px, py) = ((i % width) as f64 + 0.5, (i / width) as f64 + 0.5);
        let distance = (px - (intercept + slope * py)) / (1.0 + slope * slope).sqrt();
        let k = ((distance + half_span) / bin).floor();
        if (0.0..bins as f64).contains(&k) {
            sums[k as usize] += v;
            counts[k as usize] += 1;
        }
    }
    assert!(counts.iter().all(|&c| c > 0), "every quarter-pixel bin of the edge profile holds pixels: {counts:?}");
    let profile: Vec<f64> = sums.iter().zip(&counts).map(|(s, &c)| s / c as f64).collect();
    let spread: Vec<f64> = profile.windows(2).map(|w| w[1] - w[0]).collect();
    let m = spread.len();
    let windowed: Vec<f64> = spread.iter().enumerate().map(|(k, v)| v * (0.5 - 0.5 * (std::f64::consts::TAU * k as f64 / (m - 1) as f64).cos())).collect();
    let (mut above, mut all) = (0.0, 0.0);
    for j in 0..=m / 2 {
        let (re, im) = windowed.iter().enumerate().fold((0.0, 0.0), |(re, im), (k, v)| {
            let phase = std::f64::consts::TAU * (j * k) as f64 / m as f64;
            (re + v * phase.cos(), im - v * phase.sin())
        });
        let power = re * re + im * im;
        all += power;
        if j as f64 / (m as f64 * bin) > 0.5 {
            above += power;
        }
    }
    above / all
}

/// Sample dimensions stay fixed: a thin lens (of a radius too small to move a hit, 1e-7 of the
/// box) takes its own dimensions, so every other dimension of every path (pixel position, light
/// choice, BSDF directions, roulette) receives the values it received without it, and a 1-spp
/// image with the lens is the pinhole image pixel for pixel, where any shift of dimensions
/// would change nearly every pixel's path. (Rounding may move a handful of hits: at most 1 in 1000
/// pixels may differ, as for GPU against CPU.)
pub fn check_dimensions_stay_fixed_under_depth_of_field(render: Renderer) {
    use strata::device_data::sampler_data::{SamplerData, SamplerKind};
    let size = 64;
    let scene = super::load_scene("scenes/cornell-box.gltf");
    for kind in [SamplerKind::Independent, SamplerKind::Sobol] {
        let mut data = SceneData::new(&scene, size, size);
        data.choose(|c| c.sampler = SamplerData::new(kind, 1, 0).0);
        let settings = RenderSettings { width: size, height: size, spp: 1, seed: 3, ..Default::default() };
        let pinhole = render(&data, &settings);
        data.choose(|c| (c.lens_radius, c.focus_distance) = (1e-7, 3.0));
        let lens = render(&data, &settings);
        let differing = pinhole.iter().zip(&lens).filter(|(a, b)| (0..3).any(|c| (a.mean[c] - b.mean[c]).abs() > 1e-4 * a.mean[c].abs().max(1.0))).count();
        eprintln!("{kind:?}: {differing} of {} pixels differ with the lens", pinhole.len());
        assert!(differing * 1000 <= pinhole.len(), "{kind:?}: {differing} of {} pixels changed when the lens took its dimensions", pinhole.len());
    }
}

/// The furnace for solids: a clear, smooth glass cube (turned off the axes) in a uniform white
/// environment is invisible. Every path through it is reflected or refracted without loss (the
/// exact Fresnel splits energy, total internal reflection keeps it inside, and the radiance
/// compressed by eta^2 on the way in is released on the way out), so every pixel converges to
/// the environment's radiance 1, on the cube as beside it; a missing Jacobian, eta^2 or Fresnel
/// term would show as a shape brighter or darker than 1. Seen from inside a glass ball, the same
/// furnace is eta^2 = 2.25 everywhere: radiance in equilibrium is n^2 times brighter in a medium
/// of index n (L / n^2 is invariant along a ray, Veach 1997, 5.2), which only the eta^2 of the
/// BTDF gives. (From a point within 0.3 of the ball's radius of its centre, every ray meets the
/// surface at less than asin 0.3, short of the critical angle asin(1 / 1.5), and keeps that angle
/// from chord to chord, so every path leaves in the end; in the cube, rays near its diagonals
/// would be trapped for ever.) Flat faces in both: interpolated normals on a
/// tessellated sphere lose a little (0.2% at 2000 triangles, 0.07% at 50000), as shading
/// normals do. Paths of up to 64 bounces (with roulette) leave a remainder far below the
/// statistical bound. Frosted balls (roughness 0.5 and 1) vanish too in the energy-preserving
/// model, whose multiple-scattering lobe returns what the rough interface's single scattering
/// loses on either side (within what the glass table misses of it, 3e-3 per crossing at most).
pub fn check_glass_is_invisible_in_a_furnace(render: Renderer) {
    let glass = Material { base_color: Vec3::ONE, roughness: 0.0, specular: 1.0, ior: 1.5, transmission: 1.0, thin_walled: false, ..Default::default() };
    let (centre, half) = (Vec3::new(0.0, 0.0, 4.0), 0.8);
    let turn = glam::Quat::from_euler(glam::EulerRot::XYZ, 0.4, 0.7, 0.1);
    let mut cube = cuboid(centre, Vec3::splat(half), 0);
    for t in &mut cube {
        t.positions = t.positions.map(|p| centre + turn * (p - centre));
        t.normals = t.normals.map(|n| turn * n);
    }
    let scene = Scene {
        environment_map: None,
        name: "glass furnace".into(),
        triangles: cube,
        materials: vec![glass.clone()],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 0.6),
        environment: Vec3::ONE,
    };
    let size = 16;
    let settings = RenderSettings { width: size, height: size, spp: 2048, max_depth: 64, seed: 5, ..Default::default() };
    let film = render(&SceneData::new(&scene, size, size), &settings);
    let (mean, error) = film_mean_and_error(&film, 1);
    let on_glass = film.iter().filter(|p| p.m2[1] > 0.0).count();
    eprintln!("glass furnace: mean {mean:.5} +- {error:.5}; {on_glass} of {} pixels see the cube (a noisy estimate of 1)", film.len());
    assert!(on_glass > film.len() / 3, "the cube must fill much of the view: {on_glass} pixels");
    // Beside the statistical bound, f32's rounding of the pixels' means (1e-5 of them).
    assert!((mean - 1.0).abs() < 5.0 * error + 1e-5 && error < 5e-3, "the glass furnace renders {mean} +- {error}, not 1");
    let mut ball = strata::lab::effects::uv_sphere(centre, 1.0, 20_000, 0);
    for t in &mut ball {
        t.normals = [(t.positions[1] - t.positions[0]).cross(t.positions[2] - t.positions[0]).normalize(); 3];
    }
    let eye = centre + Vec3::new(0.3, 0.0, 0.0);
    let inside = Scene { triangles: ball, camera: Camera::look_at("inside", eye, eye + Vec3::new(0.3, 0.2, 1.0), Vec3::Y, 1.2), ..scene };
    let film = render(&SceneData::new(&inside, size, size), &settings);
    let (mean, error) = film_mean_and_error(&film, 1);
    eprintln!("glass furnace seen from inside: mean {mean:.5} +- {error:.5} (eta^2 = 2.25)");
    assert!((mean - 2.25).abs() < 5.0 * error + 2.25e-5 && error < 1e-2, "the glass furnace seen from inside renders {mean} +- {error}, not 2.25");
    for roughness in [0.5, 1.0] {
        let frosted = Scene { materials: vec![Material { roughness, ..glass.clone() }], camera: scene.camera.clone(), ..inside.clone() };
        let film = render(&SceneData::new(&frosted, size, size), &RenderSettings { spp: 4096, ..settings.clone() });
        let (mean, error) = film_mean_and_error(&film, 1);
        eprintln!("frosted glass ball (roughness {roughness}) in the furnace: mean {mean:.5} +- {error:.5}");
        assert!((mean - 1.0).abs() < 5.0 * error + 3e-3, "a frosted glass ball, roughness {roughness}, renders {mean} +- {error} in the furnace, not 1");
    }
}

/// The white furnace, rendered: a white sphere of each core-glTF kind (a dielectric, the coat over
/// the diffuse base; a metal) at roughness 0.2, 0.5 and 1, in a uniform environment of radiance
/// 1, seen whole (every angle of view from 0 to 90 degrees on its silhouette). In the
/// energy-preserving model it vanishes: the image's mean is 1 within its confidence interval, up
/// to the albedo table's interpolation (within 5e-4, and 2e-3 at grazing angles on nearly smooth
/// surfaces, a thin ring of the image here). Flat facets, as in the glass furnace, so that shading normals
/// lose nothing. glTF's own model loses light: returns the means in both models, (model,
/// metallic, roughness, mean).
pub fn check_white_materials_vanish_in_a_furnace(render: Renderer) -> Vec<(MaterialModel, f32, f32, f64)> {
    let centre = Vec3::new(0.0, 0.0, 4.0);
    let mut ball = strata::lab::effects::uv_sphere(centre, 1.0, 20_000, 0);
    for t in &mut ball {
        t.normals = [(t.positions[1] - t.positions[0]).cross(t.positions[2] - t.positions[0]).normalize(); 3];
    }
    let mut means = Vec::new();
    for model in [MaterialModel::EnergyPreserving, MaterialModel::GltfSpec] {
        for metallic in [0.0f32, 1.0] {
            for roughness in [0.2f32, 0.5, 1.0] {
                let white = Material { base_color: Vec3::ONE, metallic, roughness, specular: 1.0, ior: 1.5, ..Default::default() };
                let scene = Scene {
                    environment_map: None,
                    name: "white furnace".into(),
                    triangles: ball.clone(),
                    materials: vec![white],
                    textures: vec![],
                    lights: vec![],
                    camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 0.55),
                    environment: Vec3::ONE,
                };
                let size = 16;
                let settings = RenderSettings { width: size, height: size, spp: 256, max_depth: 8, seed: 11, ..Default::default() };
                let mut data = SceneData::new(&scene, size, size);
                data.choose(|c| c.material_model = model);
                let film = render(&data, &settings);
                let (mean, error) = film_mean_and_error(&film, 1);
                eprintln!("{model:?}: white metallic {metallic}, roughness {roughness}: mean {mean:.5} +- {error:.5}");
                if model == MaterialModel::EnergyPreserving {
                    assert!((mean - 1.0).abs() < 5.0 * error + 1e-3, "{model:?}: a white sphere, metallic {metallic}, roughness {roughness}, renders {mean} +- {error} in the furnace, not 1");
                }
                means.push((model, metallic, roughness, mean));
            }
        }
    }
    means
}

/// A box of half-extents `half` about `centre`, its faces' normals outward (glTF's front faces).
pub fn cuboid(centre: Vec3, half: Vec3, material: u32) -> Vec<Triangle> {
    let mut faces = Vec::new();
    for (n, u, v) in [(Vec3::X, Vec3::Y, Vec3::Z), (-Vec3::X, Vec3::Z, Vec3::Y), (Vec3::Y, Vec3::Z, Vec3::X), (-Vec3::Y, Vec3::X, Vec3::Z), (Vec3::Z, Vec3::X, Vec3::Y), (-Vec3::Z, Vec3::Y, Vec3::X)] {
        faces.extend(quad(centre + n * half, u * half, v * half, material));
    }
    faces
}

/// Beer-Lambert in a solid (KHR_materials_volume's attenuation): a slab of thickness d, index 1
/// (so it neither reflects nor bends), seen through head-on under a white environment. A camera
/// ray at (u, v) on the tangent plane crosses it along d sqrt(1 + u^2 + v^2), so the image's mean
/// is the mean over the plane of c^(d sqrt(1 + u^2 + v^2) / distance) per channel, c the
/// attenuation colour after the attenuation distance (quadrature in f64), within the statistical
/// bound of the samples' spread over the pixels. A segment not charged, or charged on entering
/// instead of leaving, or twice, would miss it by far more.
pub fn check_absorption_follows_beer_lambert(render: Renderer) {
    let (colour, distance, thickness) = (Vec3::new(0.8, 0.5, 0.2), 0.7f32, 0.5f32);
    let absorbing = Material {
        roughness: 0.0,
        specular: 1.0,
        ior: 1.0,
        transmission: 1.0,
        thin_walled: false,
        absorption: -Vec3::new(colour.x.ln(), colour.y.ln(), colour.z.ln()) / distance,
        ..Default::default()
    };
    let (width, height, yfov) = (16u32, 12u32, 0.8f32);
    let scene = Scene {
        environment_map: None,
        name: "absorbing slab".into(),
        // Wide enough that every camera ray leaves through the back face.
        triangles: cuboid(Vec3::new(0.0, 0.0, 2.0), Vec3::new(3.0, 3.0, 0.5 * thickness), 0),
        materials: vec![absorbing],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, yfov),
        environment: Vec3::ONE,
    };
    let settings = RenderSettings { width, height, spp: 256, max_depth: 8, seed: 3, ..Default::default() };
    let film = render(&SceneData::new(&scene, width, height), &settings);
    let (tv, tu) = ((0.5 * yfov as f64).tan(), (0.5 * yfov as f64).tan() * width as f64 / height as f64);
    let steps = 1000;
    for (channel, c) in colour.to_array().into_iter().enumerate() {
        let mut expected = 0.0;
        for i in 0..steps {
            for j in 0..steps {
                let u = tu * (2.0 * (i as f64 + 0.5) / steps as f64 - 1.0);
                let v = tv * (2.0 * (j as f64 + 0.5) / steps as f64 - 1.0);
                expected += (c as f64).powf(thickness as f64 * (1.0 + u * u + v * v).sqrt() / distance as f64);
            }
        }
        expected /= (steps * steps) as f64;
        let (mean, error) = film_mean_and_error(&film, channel);
        eprintln!("absorbing slab, channel {channel}: {mean:.5} +- {error:.5}, Beer-Lambert {expected:.5}");
        // Beside the statistical bound, f32's rounding (1e-5 relative).
        assert!((mean - expected).abs() < 5.0 * error + 1e-5 && error < 1e-2, "channel {channel}: {mean} +- {error}, not {expected}");
    }
}

/// The integral of f(dx) f(dy) over the offsets d in [-r, r]^2 with a . (p + d) + c >= 0: for
/// each dx (midpoint rule), the tail of f beyond the edge in dy.
struct EdgeConvolution<'a> {
    f: &'a dyn Fn(f64) -> f64,
    r: f64,
    /// f's running integral from -r at 2^14 equal steps (trapezoids), interpolated between.
    running: Vec<f64>,
}

impl<'a> EdgeConvolution<'a> {
    fn new(f: &'a dyn Fn(f64) -> f64, r: f64) -> Self {
        let steps = 1 << 14;
        let h = 2.0 * r / steps as f64;
        let mut running = vec![0.0; steps + 1];
        for i in 0..steps {
            let x = -r + h * i as f64;
            running[i + 1] = running[i] + 0.5 * h * (f(x) + f(x + h));
        }
        EdgeConvolution { f, r, running }
    }

    fn below(&self, t: f64) -> f64 {
        let steps = self.running.len() - 1;
        let u = ((t + self.r) / (2.0 * self.r) * steps as f64).clamp(0.0, steps as f64);
        let i = (u as usize).min(steps - 1);
        self.running[i] + (self.running[i + 1] - self.running[i]) * (u - i as f64)
    }

    fn at(&self, [ax, ay, c]: [f64; 3], [px, py]: [f64; 2]) -> f64 {
        let (steps, r) = (2048, self.r);
        let h = 2.0 * r / steps as f64;
        let total = *self.running.last().unwrap();
        (0..steps)
            .map(|k| {
                let dx = -r + h * (k as f64 + 0.5);
                let t = -(ax * (px + dx) + ay * py + c) / ay; // the edge crosses dy = t
                (self.f)(dx) * if ay > 0.0 { total - self.below(t) } else { self.below(t) }
            })
            .sum::<f64>()
            * h
    }
}

/// Light transport by bounce: in the furnace (albedo a = 1/2, emission 1/2, L = 1), paths of at
/// most k bounces see L_k = sum_{j <= k} a^j Le = 1 - 2^-(k+1), with next-event estimation, MIS
/// and Russian roulette all in play.
pub fn check_transport_series(render: Renderer) {
    use super::{estimate, film_mean, furnace};
    let (size, spp) = (16u32, 256u32);
    let data = SceneData::new(&furnace(), size, size);
    for k in 0..=5u32 {
        let settings = RenderSettings { width: size, height: size, spp, max_depth: k, seed: 3 + k, ..Default::default() };
        let mean = film_mean(&render(&data, &settings))[0];
        let expected = 1.0 - 0.5f64.powi(k as i32 + 1);
        // The spread of single samples, from the CPU reference (same estimator).
        let spread = estimate(&super::cpu_path_radiance(&data, &super::whole_image_pass(size, size, spp, 0, k, 100 + k)));
        let z = (mean - expected) / spread.standard_error[0].max(1e-9);
        assert!(z.abs() < 5.0 || (mean - expected).abs() < 1e-6, "max depth {k}: mean {mean}, expected {expected} (z = {z:.2})");
    }
}

/// The irradiance at the origin of a floor under a parallel rectangle of radiance 1 spanning
/// [x0, x1] x [y0, y1] at height h: (H(x1, y1) - H(x0, y1) - H(x1, y0) + H(x0, y0)) / 2 over the
/// extents divided by h, with H(x, y) = x / sqrt(1 + x^2) atan(y / sqrt(1 + x^2)) + (x <-> y),
/// pi times the view factor of a rectangle with a corner above the point, superposed.
pub fn rectangle_irradiance(x0: f64, x1: f64, y0: f64, y1: f64, h: f64) -> f64 {
    let big_h = |x: f64, y: f64| x / (1.0 + x * x).sqrt() * (y / (1.0 + x * x).sqrt()).atan() + y / (1.0 + y * y).sqrt() * (x / (1.0 + y * y).sqrt()).atan();
    let (x0, x1, y0, y1) = (x0 / h, x1 / h, y0 / h, y1 / h);
    0.5 * (big_h(x1, y1) - big_h(x0, y1) - big_h(x1, y0) + big_h(x0, y0))
}

/// A floor of albedo 1/2 (material 0, 40 units across at z = 0) under `emitter` (material 1, its
/// triangles `light`), seen from below the light through a tiny field around the origin, with
/// nothing else around: what the floor there reflects of the light alone.
pub fn floor_under(name: &str, light: impl IntoIterator<Item = Triangle>, emitter: Material) -> Scene {
    let mut triangles = quad(Vec3::ZERO, Vec3::X * 20.0, Vec3::Y * 20.0, 0).to_vec();
    triangles.extend(light);
    Scene {
        environment_map: None,
        name: name.into(),
        triangles,
        materials: vec![Material { base_color: Vec3::splat(0.5), ..Default::default() }, emitter],
        textures: vec![],
        lights: vec![],
        // Looking straight down through a gap beside the light would hide nothing: the camera
        // sits below the light's plane.
        camera: Camera::look_at("down", Vec3::new(0.0, 0.0, 0.5), Vec3::ZERO, Vec3::Y, 1e-4),
        environment: Vec3::ZERO,
    }
}

/// A rectangle light of radiance 1 (2a x 2b, at height h, facing down) above a Lambertian floor
/// of albedo 1/2: directly below its centre the irradiance is the closed form
/// E = 4 [x / sqrt(1 + x^2) atan(y / sqrt(1 + x^2)) + y / sqrt(1 + y^2) atan(x / sqrt(1 + y^2))] / 2
/// with x = a / h, y = b / h (the view factor of a parallel rectangle, times pi), and the floor
/// there has radiance E / (2 pi). Direct lighting only, seen through a narrow camera.
pub fn check_rectangle_light_irradiance(render: Renderer) {
    let (a, b, h) = (0.5f32, 1.2f32, 0.8f32);
    let light = quad(Vec3::new(0.0, 0.0, h), Vec3::Y * b, Vec3::X * a, 1); // normal -z
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, ..Default::default() };
    let scene = floor_under("rectangle light", light, emitter);
    let data = SceneData::new(&scene, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 4096, max_depth: 1, ..Default::default() });
    let (a, b, h) = (a as f64, b as f64, h as f64);
    let expected = rectangle_irradiance(-a, a, -b, b, h) * 0.5 / std::f64::consts::PI;
    let mean = super::film_mean(&film)[0];
    assert!((mean - expected).abs() < 0.01 * expected, "radiance under the rectangle light {mean}, closed form {expected}");
}

/// A point light's inverse-square law, with the cosine at the receiver: a Lambertian floor of
/// albedo 1/2 under a light of intensity I at height h has radiance I cos(theta) / d^2 / (2 pi)
/// at horizontal offset x (d^2 = h^2 + x^2, cos(theta) = h / d). Direct light only; one delta
/// light, so every sample is the same: the answer to 1e-5.
pub fn check_inverse_square_falloff(render: Renderer) {
    use strata::scene::PunctualLightKind;
    for (h, x) in [(1.0f32, 0.0f32), (2.0, 0.0), (4.0, 0.0), (8.0, 0.0), (2.0, 2.0), (2.0, 6.0)] {
        let intensity = 10.0;
        let mut scene = super::lit_plane(PunctualLightKind::Point, h, intensity);
        scene.camera = Camera::look_at("above", Vec3::new(x, 0.0, 0.5), Vec3::new(x, 0.0, 0.0), Vec3::Y, 1e-4);
        let data = SceneData::new(&scene, 4, 4);
        let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 4, max_depth: 1, ..Default::default() });
        let d2 = (h * h + x * x) as f64;
        let expected = intensity as f64 * (h as f64 / d2.sqrt()) / d2 * 0.5 / std::f64::consts::PI;
        let mean = super::film_mean(&film)[0];
        assert!((mean - expected).abs() < 1e-5 * expected, "light at height {h}, offset {x}: {mean}, expected {expected}");
    }
}

/// Soft shadows: a square light (side 2a, at height H, facing down) over a floor, and an opaque
/// plate at height h covering x < e. A floor point at x sees all of the light for
/// x >= (e H + a h) / (H - h), none of it for x < (e H - a h) / (H - h): a penumbra 2 a h / (H - h)
/// wide. Direct light only. Pixels safely in the umbra are exactly black; in the lit region they
/// equal the render without the plate (the same samples, nothing blocked); inside the penumbra
/// they lie strictly between.
pub fn check_penumbra_width(render: Renderer) {
    let (a, big_h, h, e) = (0.5f32, 4.0f32, 1.0f32, 0.0f32);
    let (umbra_end, lit_start) = ((e * big_h - a * h) / (big_h - h), (e * big_h + a * h) / (big_h - h));
    let width = lit_start - umbra_end;
    let mut triangles = quad(Vec3::ZERO, Vec3::X * 20.0, Vec3::Y * 20.0, 0).to_vec();
    triangles.extend(quad(Vec3::new(0.0, 0.0, big_h), Vec3::Y * a, Vec3::X * a, 1)); // normal -z
    let open = Scene {
        environment_map: None,
        name: "penumbra".into(),
        triangles,
        materials: vec![
            Material { base_color: Vec3::splat(0.5), ..Default::default() },
            Material { base_color: Vec3::ZERO, emission: Vec3::splat(4.0), ..Default::default() },
            Material { base_color: Vec3::ZERO, double_sided: true, ..Default::default() },
        ],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("placeholder", Vec3::Z, Vec3::ZERO, Vec3::Y, 1.0),
        environment: Vec3::ZERO,
    };
    let mut shadowed = open.clone();
    shadowed.triangles.extend(quad(Vec3::new(e - 10.0, 0.0, h), Vec3::X * 10.0, Vec3::Y * 10.0, 2));
    let (width_px, height_px) = (256u32, 2u32);
    let span = 3.0 * width; // of floor the image covers across x, centred on the penumbra
    let centre = (umbra_end + lit_start) / 2.0;
    let camera_height = 0.5;
    let yfov = 2.0 * (span / 2.0 * height_px as f32 / width_px as f32 / camera_height).atan();
    let settings = RenderSettings { width: width_px, height: height_px, spp: 2048, max_depth: 1, seed: 5, ..Default::default() };
    // Below the plate, looking down on the strip around the penumbra.
    let [open, shadowed] = [open, shadowed].map(|mut scene| {
        scene.camera = Camera::look_at("down", Vec3::new(centre, 0.0, camera_height), Vec3::new(centre, 0.0, 0.0), Vec3::Y, yfov);
        SceneData::new(&scene, width_px, height_px)
    });
    let films = [render(&open, &settings), render(&shadowed, &settings)];
    // The floor x of each pixel column, from the camera's own rays; a pixel's filter footprint
    // spans one column.
    let probe = &open;
    let floor_x = |column: f32| {
        let ray = strata::cpu::camera::generate_camera_ray(probe, glam::Vec2::new(column, height_px as f32 / 2.0), width_px, height_px, [0.5, 0.5]);
        (ray.origin + ray.direction * (-ray.origin.z / ray.direction.z)).x
    };
    // Within 1% of the penumbra's edges, 1% of the light is seen (or hidden): 2048 samples miss
    // that with probability 0.99^2048 < 1e-8. So the edges are checked to 1% of the width, plus
    // a pixel (a width predicted 8% too wide or 5% too narrow fails).
    let margin = 0.01 * width;
    let mut seen = [0usize; 3];
    for column in 0..width_px {
        let (x0, x1) = (floor_x(column as f32).min(floor_x(column as f32 + 1.0)), floor_x(column as f32).max(floor_x(column as f32 + 1.0)));
        for row in 0..height_px {
            let i = (row * width_px + column) as usize;
            let (lit, shadow) = (films[0][i].mean[0] as f64, films[1][i].mean[0] as f64);
            assert!(lit > 0.0, "column {column}: the open floor must be lit");
            if x1 < umbra_end - margin {
                assert_eq!(shadow, 0.0, "column {column} (x in [{x0:.3}, {x1:.3}]) is in the umbra, which ends at {umbra_end:.3}");
                seen[0] += 1;
            } else if x0 > lit_start + margin {
                assert!((shadow - lit).abs() <= 1e-5 * lit, "column {column} (x in [{x0:.3}, {x1:.3}]) sees all the light from {lit_start:.3}: {shadow} vs {lit}");
                seen[2] += 1;
            } else if x0 > umbra_end + margin && x1 < lit_start - margin {
                assert!(shadow > 0.0 && shadow < lit, "column {column} (x in [{x0:.3}, {x1:.3}]) is in the penumbra [{umbra_end:.3}, {lit_start:.3}]: {shadow} of {lit}");
                seen[1] += 1;
            }
        }
    }
    assert!(seen.iter().all(|&n| n >= 4 * height_px as usize), "umbra, penumbra and lit pixels checked: {seen:?}");
}

/// A sky for the environment tests: w x h texels, a colour gradient over the upper hemisphere, a
/// dim ground, and a sun of 2 x 2 texels 500 times brighter than the sky, at an elevation of
/// about 35 degrees toward -z+x; every texel distinct, so a wrong orientation shows.
pub fn sky_map(width: u32, height: u32) -> EnvironmentMap {
    let texels = (0..width * height)
        .map(|i| {
            let (x, y) = (i % width, i / width);
            let v = (y as f32 + 0.5) / height as f32;
            let u = (x as f32 + 0.5) / width as f32;
            let sun = (y == height / 5 || y == height / 5 + 1) && (x == width * 5 / 8 || x == width * 5 / 8 + 1);
            let sky = if v < 0.5 { [0.3 + 0.5 * v, 0.5 + 0.3 * u, 1.0 - v] } else { [0.05, 0.04 + 0.02 * u, 0.03] };
            let scale = if sun { 500.0 } else { 1.0 };
            [sky[0] * scale, sky[1] * scale, sky[2] * scale, 0.0]
        })
        .collect();
    EnvironmentMap { source: "sky (generated)".into(), width, height, texels }
}

fn floor_under_the_sky() -> Scene {
    let floor = |p: [f32; 2]| Vec3::new(p[0], 0.0, p[1]);
    let corners = [floor([-20.0, -20.0]), floor([20.0, -20.0]), floor([20.0, 20.0]), floor([-20.0, 20.0])];
    let n = Vec3::Y;
    let t = |a: usize, b: usize, c: usize| Triangle { positions: [corners[a], corners[b], corners[c]], normals: [n; 3], uvs: Default::default(), material: 0, motion: Vec::new(), tangents: None, colors: None, second_uvs: None };
    Scene {
        environment_map: None,
        name: "floor under the sky".into(),
        triangles: vec![t(0, 2, 1), t(0, 3, 2)],
        materials: vec![Material { base_color: Vec3::splat(0.5), ..Default::default() }],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("down", Vec3::new(0.0, 0.5, 0.0), Vec3::ZERO, Vec3::Z, 1e-4),
        environment: Vec3::ZERO,
    }
}

/// The environment map seen directly: a camera ray along d sees the texel the latitude-longitude
/// convention puts there (+y up, the centre along -z, u toward +x), times the scale, exactly.
pub fn check_environment_map_seen_directly(render: Renderer) {
    let map = sky_map(64, 32);
    let scale = 1.5;
    // Directions at texel centres: the zenith row, the sun, the horizon along +x and -x, the ground.
    for (x, y) in [(0u32, 0u32), (40, 6), (40, 7), (48, 15), (16, 15), (32, 20), (63, 31)] {
        let (u, v) = ((x as f32 + 0.5) / 64.0, (y as f32 + 0.5) / 32.0);
        let (theta, phi) = (std::f32::consts::PI * v, 2.0 * std::f32::consts::PI * (u - 0.5));
        let d = Vec3::new(theta.sin() * phi.sin(), theta.cos(), -theta.sin() * phi.cos());
        let up = if d.y.abs() > 0.9 { Vec3::X } else { Vec3::Y };
        let mut scene = floor_under_the_sky();
        scene.triangles.clear();
        scene.camera = Camera::look_at("along d", Vec3::ZERO, d, up, 1e-5);
        scene.set_environment_map(Arc::new(map.clone()), Vec3::splat(scale));
        let data = SceneData::new(&scene, 2, 2);
        let film = render(&data, &RenderSettings { width: 2, height: 2, spp: 4, max_depth: 2, ..Default::default() });
        let texel = map.texels[(y * 64 + x) as usize];
        for p in &film {
            for c in 0..3 {
                let expected = scale * texel[c];
                assert!((p.mean[c] - expected).abs() <= 1e-6 * expected, "texel ({x}, {y}), channel {c}: {} seen, {expected} expected", p.mean[c]);
            }
        }
    }
}

/// A Lambertian floor of albedo 1/2 under the sky map, direct light only: its radiance is
/// albedo / pi times the irradiance, which for a map constant over each texel is exactly
/// sum over texels above the horizon of L (2 pi / w) (sin^2 theta1 - sin^2 theta0) / 2.
/// Light samples of the map and BSDF rays escaping to it, weighted by MIS, must add up to it.
pub fn check_environment_map_irradiance(render: Renderer) {
    let (w, h) = (64u32, 32u32);
    let map = sky_map(w, h);
    let mut scene = floor_under_the_sky();
    scene.set_environment_map(Arc::new(map.clone()), Vec3::ONE);
    let data = SceneData::new(&scene, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 1024, max_depth: 1, seed: 9, ..Default::default() });
    for c in 0..3 {
        let mut irradiance = 0.0f64;
        for y in 0..h / 2 {
            let (t0, t1) = (std::f64::consts::PI * y as f64 / h as f64, std::f64::consts::PI * (y + 1) as f64 / h as f64);
            for x in 0..w {
                let l = map.texels[(y * w + x) as usize][c] as f64;
                irradiance += l * 2.0 * std::f64::consts::PI / w as f64 * (t1.sin().powi(2) - t0.sin().powi(2)) / 2.0;
            }
        }
        let expected = 0.5 / std::f64::consts::PI * irradiance;
        let (mean, error) = film_mean_and_error(&film, c);
        assert!((mean - expected).abs() < 5.0 * error + 1e-5 * expected, "channel {c}: floor radiance {mean} +- {error}, expected {expected}");
    }
}

/// The image's mean in one channel and its standard error, from each pixel's sample variance.
pub fn film_mean_and_error(film: &[FilmPixel], channel: usize) -> (f64, f64) {
    let n = film.len() as f64;
    let mean = film.iter().map(|p| p.mean[channel] as f64).sum::<f64>() / n;
    let variance = film.iter().map(|p| p.m2[channel] as f64 / (p.sample_count as f64 * (p.sample_count as f64 - 1.0))).sum::<f64>() / (n * n);
    (mean, variance.sqrt())
}

/// Choosing lights by power (the alias table or the CDF) or uniformly estimates the same image:
/// two lights, one 20 times the other's power, seen on a floor; image means agree within the
/// statistical bound.
pub fn check_light_selection_is_unbiased(render: Renderer) {
    use strata::device_data::scene_data::LightSelection;
    let mut triangles = quad(Vec3::ZERO, Vec3::X * 3.0, Vec3::Y * 3.0, 0).to_vec();
    triangles.extend(quad(Vec3::new(-1.0, 0.0, 1.0), Vec3::Y * 0.3, Vec3::X * 0.3, 1));
    triangles.extend(quad(Vec3::new(1.5, 0.5, 1.5), Vec3::Y * 0.2, Vec3::X * 0.2, 2));
    let scene = Scene {
        environment_map: None,
        name: "two lights".into(),
        triangles,
        materials: vec![
            Material { base_color: Vec3::splat(0.6), ..Default::default() },
            Material { base_color: Vec3::ZERO, emission: Vec3::splat(20.0), ..Default::default() },
            Material { base_color: Vec3::ZERO, emission: Vec3::splat(2.0), ..Default::default() },
        ],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("above", Vec3::new(0.0, -4.0, 3.0), Vec3::ZERO, Vec3::Z, 1.0),
        environment: Vec3::ZERO,
    };
    let (size, spp) = (24u32, 64u32);
    let settings = RenderSettings { width: size, height: size, spp, max_depth: 3, ..Default::default() };
    let mut means = Vec::new();
    for selection in [LightSelection::Power, LightSelection::PowerCdf, LightSelection::Uniform] {
        let mut data = SceneData::new(&scene, size, size);
        data.choose(|c| c.light_selection = selection);
        let mut spread_data = SceneData::new(&scene, size, size);
        spread_data.choose(|c| c.light_selection = selection);
        let spread = super::estimate(&super::cpu_path_radiance(&spread_data, &super::whole_image_pass(size, size, spp, 0, 3, 77)));
        means.push((super::film_mean(&render(&data, &settings))[0], spread.standard_error[0]));
    }
    let (a, sa) = means[0];
    for ((b, sb), other) in means[1..].iter().zip(["by the power CDF", "uniform"]) {
        let z = (a - b) / (sa * sa + sb * sb).sqrt();
        assert!(z.abs() < 5.0, "selection by the power alias table {a}, {other} {b} (z = {z:.2})");
    }
}

/// `t` with its corners moved by `offset(corner position)` at shutter close: keyed linearly from
/// where it is at shutter open.
pub fn moving(t: Triangle, offset: impl Fn(Vec3) -> Vec3) -> Triangle {
    use strata::scene::TriangleKey;
    let open = TriangleKey { positions: t.positions, normals: t.normals };
    let close = TriangleKey { positions: t.positions.map(|p| p + offset(p)), normals: t.normals };
    Triangle { motion: vec![open, close], ..t }
}

/// Motion blur, seen directly: an emitting strip W wide (radiance 1, on the plane z = 10, the
/// film seeing x in [-1, 1] across 64 columns) moves D > W along +x while the shutter is open.
/// A film point x is covered for the part of the shutter that its edges take to pass it: the
/// coverage ramps linearly from 0 to W / D over W, holds, and ramps down, a trapezoid. A sample
/// is 1 where the strip covers its (pixel position, instant) and 0 elsewhere, so each pixel is
/// Bernoulli with p its trapezoid averaged over the pixel, variance p (1 - p) exactly:
/// chi-squared over every pixel that can vary; the others must be exact.
pub fn check_motion_blur_ramp(render: Renderer) {
    use strata::device_data::sampler_data::{SamplerData, SamplerKind};
    let (width, height, spp) = (64u32, 4u32, 1024u32);
    let (left, strip, travel) = (-0.6f64, 0.25f64, 1.0f64);
    let centre = Vec3::new((left + strip / 2.0) as f32, 0.0, 10.0);
    let square = quad(centre, Vec3::X * (strip / 2.0) as f32, Vec3::Y * 2.0, 0).map(|t| moving(t, |_| Vec3::X * travel as f32));
    let scene = Scene {
        environment_map: None,
        name: "moving strip".into(),
        triangles: square.to_vec(),
        materials: vec![Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() }],
        textures: vec![],
        lights: vec![],
        // The film sees x in [-1, 1] at z = 10: tan(yfov / 2) * aspect (16) = 1 / 10.
        camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * (0.1f32 / 16.0).atan()),
        environment: Vec3::ZERO,
    };
    let mut data = SceneData::new(&scene, width, height);
    assert!(data.scene.has_motion());
    data.choose(|c| c.sampler = SamplerData::new(SamplerKind::Independent, spp, 0).0);
    let film = render(&data, &RenderSettings { width, height, spp, max_depth: 0, seed: 7, ..Default::default() });
    // The plane x of a film column, from the camera's own rays.
    let plane_x = |column: f64| {
        let ray = strata::cpu::camera::generate_camera_ray(&data, glam::Vec2::new(column as f32, height as f32 / 2.0), width, height, [0.5, 0.5]);
        (ray.origin + ray.direction * (10.0 / ray.direction.z)).x as f64
    };
    // The fraction of the shutter that covers x: the instants in [0, 1] with the strip's left
    // edge, left + travel * t, within [x - strip, x].
    let coverage = |x: f64| (((x - left) / travel).min(1.0) - ((x - left - strip) / travel).max(0.0)).max(0.0);
    let (mut chi2, mut dof, mut ramp) = (0.0, 0usize, 0usize);
    for column in 0..width {
        let (x0, x1) = (plane_x(column as f64), plane_x(column as f64 + 1.0));
        // Piecewise linear: the midpoint rule is exact but for the steps that hold a kink.
        let steps = 4096;
        let p = (0..steps).map(|k| coverage(x0 + (x1 - x0) * (k as f64 + 0.5) / steps as f64)).sum::<f64>() / steps as f64;
        if p > 0.0 && p < 0.999 * strip / travel {
            ramp += 1;
        }
        for row in 0..height {
            let pixel = &film[(row * width + column) as usize];
            let difference = pixel.mean[0] as f64 - p;
            let variance = p * (1.0 - p) / pixel.sample_count as f64;
            if variance > 0.0 {
                chi2 += difference * difference / variance;
                dof += 1;
            } else {
                assert_eq!(pixel.mean[0] as f64, p, "column {column} (x in [{x0:.4}, {x1:.4}]) is never covered");
            }
        }
    }
    let k = dof as f64;
    let limit = k + 5.0 * (2.0 * k).sqrt();
    assert!(ramp >= 12, "the ramps span {ramp} columns");
    assert!(chi2 < limit, "chi-squared {chi2:.1} over {dof} pixels (limit {limit:.1})");
}

/// A moving light: a rectangle light of radiance 1 at height h, its centre sliding from x = -s
/// to +s and its half-width growing from a0 to a1 while the shutter is open (its corners move
/// linearly: one segment is exact), over a floor of albedo 1/2. The floor's radiance under the
/// origin is the time average of the closed form (`rectangle_irradiance`) for the rectangle at
/// each instant. The light's area changes, so light sampling and the MIS
/// weight of emission hit by BSDF rays must both take the area at the path's instant.
pub fn check_moving_light_irradiance(render: Renderer) {
    let (a0, a1, b, h, s) = (0.3f64, 0.6f64, 0.5f64, 0.8f64, 0.7f64);
    let light = quad(Vec3::new(-s as f32, 0.0, h as f32), Vec3::Y * b as f32, Vec3::X * a0 as f32, 1); // normal -z
    let light = light.map(|t| {
        moving(t, |p| {
            let across = (p.x as f64 + s) / a0; // -1 or +1: which side of the rectangle
            Vec3::X * (2.0 * s + across * (a1 - a0)) as f32
        })
    });
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, ..Default::default() };
    let scene = floor_under("moving rectangle light", light, emitter);
    let data = SceneData::new(&scene, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 4096, max_depth: 1, seed: 2, ..Default::default() });
    let steps = 20000;
    let irradiance = (0..steps)
        .map(|k| {
            let t = (k as f64 + 0.5) / steps as f64;
            let (c, a) = (-s + 2.0 * s * t, a0 + (a1 - a0) * t);
            rectangle_irradiance(c - a, c + a, -b, b, h)
        })
        .sum::<f64>()
        / steps as f64;
    let expected = irradiance * 0.5 / std::f64::consts::PI;
    let (mean, error) = film_mean_and_error(&film, 0);
    let z = (mean - expected) / error;
    assert!(z.abs() < 5.0, "radiance under the moving light {mean} +- {error}, the time-averaged closed form {expected} (z = {z:.2})");
}

/// A textured quad: `texture` (linear texels, w x h, clamped at its edges) mapped with u along
/// +x and v along -y (glTF's convention: v runs down the image), centred at `centre` in a plane
/// facing +z, half-size `half`.
fn textured_quad(centre: Vec3, half: f32, material: u32) -> [Triangle; 2] {
    let p = [centre + Vec3::new(-half, -half, 0.0), centre + Vec3::new(half, -half, 0.0), centre + Vec3::new(half, half, 0.0), centre + Vec3::new(-half, half, 0.0)];
    let uv = [glam::Vec2::new(0.0, 1.0), glam::Vec2::new(1.0, 1.0), glam::Vec2::new(1.0, 0.0), glam::Vec2::new(0.0, 0.0)];
    let t = |a: usize, b: usize, c: usize| Triangle { positions: [p[a], p[b], p[c]], normals: [Vec3::Z; 3], uvs: [uv[a], uv[b], uv[c]], material, motion: Vec::new(), tangents: None, colors: None, second_uvs: None };
    [t(0, 1, 2), t(0, 2, 3)]
}

fn texture(width: u32, height: u32, texels: Vec<[f32; 4]>) -> strata::scene::Texture {
    use strata::scene::Wrap;
    let transform = strata::scene::IDENTITY_TRANSFORM;
    strata::scene::Texture { name: "test".into(), width, height, texels, wrap_s: Wrap::ClampToEdge, wrap_t: Wrap::ClampToEdge, transform, uv_set: 0 }
}

/// Normal maps, lit by a directional light of irradiance E = 1 arriving from wi (off the vertical
/// toward +x and +y): a Lambertian floor of albedo a whose map gives the tangent-space normal m
/// (x along the tangent, +u; y up the image, glTF's +y, which is -v) has radiance
/// a E (n . wi) / pi with n = (s m.x, s m.y, m.z) normalized (s the normal scale), exactly (a
/// delta light: every sample is the same).
pub fn check_normal_map(render: Renderer) {
    use strata::scene::{PunctualLight, PunctualLightKind};
    let wi = Vec3::new(0.48, 0.36, 0.8);
    // The last cases take the file's tangent, +y (so the map's +x is world +y, its +y world -x),
    // with w = 1 and -1 (the bitangent's sign).
    let cases = [(0.6f32, 0.0f32, 1.0f32, None), (-0.6, 0.0, 1.0, None), (0.0, 0.6, 1.0, None), (0.0, -0.6, 1.0, None), (0.3, 0.4, 0.5, None), (0.6, 0.0, 1.0, Some(1.0f32)), (0.0, 0.6, 1.0, Some(1.0)), (0.0, 0.6, 1.0, Some(-1.0))];
    for (x, y, scale, tangent_sign) in cases {
        let z = (1.0 - x * x - y * y).sqrt();
        let encoded = [(x + 1.0) / 2.0, (y + 1.0) / 2.0, (z + 1.0) / 2.0, 1.0];
        let mut triangles = textured_quad(Vec3::ZERO, 10.0, 0).to_vec();
        if let Some(w) = tangent_sign {
            triangles.iter_mut().for_each(|t| t.tangents = Some([glam::Vec4::new(0.0, 1.0, 0.0, w); 3]));
        }
        let scene = Scene {
            environment_map: None,
            name: "normal map".into(),
            triangles,
            materials: vec![Material { base_color: Vec3::splat(0.5), normal_texture: Some(0), normal_scale: scale, ..Default::default() }],
            textures: vec![texture(1, 1, vec![encoded])],
            lights: vec![PunctualLight { name: "sun".into(), kind: PunctualLightKind::Directional, position: Vec3::ZERO, direction: -wi, intensity: Vec3::ONE }],
            camera: Camera::look_at("down", Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO, Vec3::Y, 1e-3),
            environment: Vec3::ZERO,
        };
        let data = SceneData::new(&scene, 4, 4);
        let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 4, max_depth: 1, ..Default::default() });
        // The normal the texel encodes (decoding is exact for these values), scaled in x and y.
        let n = Vec3::new(2.0 * encoded[0] - 1.0, 2.0 * encoded[1] - 1.0, 2.0 * encoded[2] - 1.0);
        let n = Vec3::new(n.x * scale, n.y * scale, n.z).normalize();
        // In the file's frame: x along the tangent (+y), y along w n x t (-x for w = 1).
        let n = match tangent_sign {
            Some(w) => Vec3::new(-w * n.y, n.x, n.z),
            None => n,
        };
        let expected = 0.5 * n.dot(wi) as f64 / std::f64::consts::PI;
        let mean = super::film_mean(&film)[0];
        assert!((mean - expected).abs() < 1e-5, "map ({x}, {y}) scale {scale}, file tangent {tangent_sign:?}: {mean}, expected {expected}");
    }
}

/// Mip selection by footprint, under a head-on directional light of irradiance 1 (every sample
/// of a pixel sees albedo a exactly, radiance a / pi). A 64 x 64 checker of period two texels,
/// 16 texels to a pixel: every footprint spans two texels or more (at most 1 / 8 of a pixel
/// at the sample counts here), where every level past the first is uniformly 0.5, so every pixel
/// is exactly 0.5 / pi even from one sample; without mipmaps single texels show. A
/// 2 x 1 texture magnified to two pixels a texel keeps its finest level: the outer columns show
/// the texel values themselves.
pub fn check_texture_footprint(render: Renderer) {
    use strata::scene::{PunctualLight, PunctualLightKind};
    let checker = (0..64 * 64).map(|i| if (i % 64 + i / 64) % 2 == 0 { [1.0; 4] } else { [0.0, 0.0, 0.0, 1.0] }).collect();
    let scene = Scene {
        environment_map: None,
        name: "checker".into(),
        triangles: textured_quad(Vec3::new(0.0, 0.0, 10.0), 1.0, 0).to_vec(),
        materials: vec![Material { base_color_texture: Some(0), ..Default::default() }],
        textures: vec![texture(64, 64, checker)],
        lights: vec![PunctualLight { name: "sun".into(), kind: PunctualLightKind::Directional, position: Vec3::ZERO, direction: Vec3::Z, intensity: Vec3::ONE }],
        camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * 0.1f32.atan()),
        environment: Vec3::ZERO,
    };
    let expected = |albedo: f32| albedo / std::f32::consts::PI;
    let settings = |spp| RenderSettings { width: 4, height: 4, spp, max_depth: 1, seed: 5, ..Default::default() };
    for spp in [1, 16, 256] {
        let film = render(&SceneData::new(&scene, 4, 4), &settings(spp));
        for (i, pixel) in film.iter().enumerate() {
            assert!((pixel.mean[0] - expected(0.5)).abs() < 1e-6, "{spp} spp, pixel {i}: {}, expected {}", pixel.mean[0], expected(0.5));
        }
    }
    let mut finest = SceneData::new(&scene, 4, 4);
    finest.choose(|c| c.mipmaps = false);
    let film = render(&finest, &settings(1));
    let off = film.iter().filter(|p| (p.mean[0] - expected(0.5)).abs() > 0.1 * expected(0.5)).count();
    assert!(off >= 8, "without mipmaps only {off} of 16 pixels show texels rather than the mean");
    let mut magnified = scene.clone();
    magnified.textures = vec![texture(2, 1, vec![[1.0; 4], [0.2, 0.2, 0.2, 1.0]])];
    let data = SceneData::new(&magnified, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 1, max_depth: 1, ..Default::default() });
    for row in 0..4usize {
        let (left, right) = (film[row * 4].mean[0], film[row * 4 + 3].mean[0]);
        assert!((left - expected(0.2)).abs() < 1e-6 && (right - expected(1.0)).abs() < 1e-6, "row {row}: {left} and {right}");
    }
}

/// Emissive textures, seen and sampled: a light of emissiveFactor 1 whose texture is a uniform
/// grey g lights a floor with g times the closed form of the untextured light (light sampling
/// and emission seen by BSDF rays both read the texture); a 2 x 1 texture, white and dark,
/// seen head-on, shows each texel's value beyond the texel centres.
pub fn check_emissive_texture(render: Renderer) {
    let (half, h, grey) = (0.5f32, 0.8f32, 0.3f32);
    let mut light = textured_quad(Vec3::new(0.0, 0.0, h), half, 1);
    for t in &mut light {
        t.positions.swap(1, 2); // face down
        t.uvs.swap(1, 2);
        t.normals = [-Vec3::Z; 3];
    }
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, emissive_texture: Some(0), ..Default::default() };
    let scene = Scene { textures: vec![texture(1, 1, vec![[grey, grey, grey, 1.0]])], ..floor_under("textured light", light, emitter) };
    let data = SceneData::new(&scene, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 4096, max_depth: 1, seed: 4, ..Default::default() });
    let (half, h) = (half as f64, h as f64);
    let expected = grey as f64 * rectangle_irradiance(-half, half, -half, half, h) * 0.5 / std::f64::consts::PI;
    let (mean, error) = film_mean_and_error(&film, 0);
    let z = (mean - expected) / error;
    assert!(z.abs() < 5.0, "under the textured light: {mean} +- {error}, expected {expected} (z = {z:.2})");
    // Seen directly: the left half white, the right half 0.2 (texel centres at u = 1/4 and 3/4;
    // bilinear filtering blends only between them).
    let mut seen = scene.clone();
    seen.triangles = textured_quad(Vec3::new(0.0, 0.0, 10.0), 1.0, 0).to_vec();
    seen.materials = vec![Material { base_color: Vec3::ZERO, emission: Vec3::ONE, emissive_texture: Some(0), double_sided: true, ..Default::default() }];
    seen.textures = vec![texture(2, 1, vec![[1.0; 4], [0.2, 0.2, 0.2, 1.0]])];
    seen.camera = Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * 0.1f32.atan());
    let data = SceneData::new(&seen, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 16, max_depth: 0, ..Default::default() });
    // Looking along +z with +y up, +x (u = 1, the dark texel) is on the left of the image; the
    // outer columns see u in [0.75, 1] and [0, 0.25], beyond the texel centres.
    for row in 0..4usize {
        let (left, right) = (film[row * 4].mean[0], film[row * 4 + 3].mean[0]);
        assert!((left - 0.2).abs() < 1e-5 && (right - 1.0).abs() < 1e-5, "row {row}: {left} and {right}");
    }
}

/// A second set of texture coordinates (TEXCOORD_1), read wherever a texture is: on each quad
/// here set 0 runs the other way from set 1 (u -> 1 - u), so a texture that reads set 1 must show
/// what `check_emissive_texture`, `check_alpha_modes` and `check_normal_map` see with set 0, and
/// one that reads set 0 its mirror image. Light sampling too: a light whose set 1 lies in the grey
/// texel of its emissive texture and whose set 0 lies in the black one lights the floor with grey
/// times the closed form, or not at all.
pub fn check_texture_coordinate_sets(render: Renderer) {
    use glam::Vec2;
    use strata::scene::{AlphaMode, PunctualLight, PunctualLightKind};
    let mirrored = |quad: [Triangle; 2]| -> Vec<Triangle> {
        quad.map(|t| Triangle { second_uvs: Some(t.uvs), uvs: t.uvs.map(|uv| Vec2::new(1.0 - uv.x, uv.y)), ..t }).to_vec()
    };
    let reading = |scene: &Scene, set: u32| {
        let mut scene = scene.clone();
        scene.textures.iter_mut().for_each(|t| t.uv_set = set);
        scene
    };
    let head_on = Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * 0.1f32.atan());
    let columns = |scene: &Scene, max_depth: u32| {
        let film = render(&SceneData::new(scene, 4, 4), &RenderSettings { width: 4, height: 4, spp: 16, max_depth, ..Default::default() });
        (0..4).map(|row| (film[row * 4].mean[0], film[row * 4 + 3].mean[0])).collect::<Vec<_>>()
    };
    // Emission seen directly: +x (u = 1 in set 1, the dark texel) on the image's left.
    let emitter = Scene {
        environment_map: None,
        name: "emitter in set 1".into(),
        triangles: mirrored(textured_quad(Vec3::new(0.0, 0.0, 10.0), 1.0, 0)),
        materials: vec![Material { base_color: Vec3::ZERO, emission: Vec3::ONE, emissive_texture: Some(0), double_sided: true, ..Default::default() }],
        textures: vec![texture(2, 1, vec![[1.0; 4], [0.2, 0.2, 0.2, 1.0]])],
        lights: vec![],
        camera: head_on.clone(),
        environment: Vec3::ZERO,
    };
    for (set, expected) in [(1, (0.2, 1.0)), (0, (1.0, 0.2))] {
        for (row, (left, right)) in columns(&reading(&emitter, set), 0).into_iter().enumerate() {
            assert!((left - expected.0).abs() < 1e-5 && (right - expected.1).abs() < 1e-5, "emission from set {set}, row {row}: {left} and {right}, expected {expected:?}");
        }
    }
    // The alpha test reads the base colour's set: the clear texel (u = 1 in set 1) shows the
    // emitter behind on the left.
    let mut plate = emitter.clone();
    plate.name = "masked plate in set 1".into();
    plate.triangles.extend(quad(Vec3::new(0.0, 0.0, 20.0), Vec3::X * 10.0, Vec3::Y * 10.0, 1));
    plate.materials = vec![
        Material { base_color: Vec3::ZERO, alpha_mode: AlphaMode::Mask { cutoff: 0.5 }, base_color_texture: Some(0), double_sided: true, ..Default::default() },
        Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() },
    ];
    plate.textures = vec![texture(2, 1, vec![[1.0; 4], [1.0, 1.0, 1.0, 0.0]])];
    for (set, expected) in [(1, (1.0, 0.0)), (0, (0.0, 1.0))] {
        for (row, (left, right)) in columns(&reading(&plate, set), 0).into_iter().enumerate() {
            assert!((left, right) == expected, "MASK from set {set}, row {row}: {left} and {right}, expected {expected:?}");
        }
    }
    // A normal map's frame (no file tangents) follows its set: the map's +x is +u, world +x in
    // set 1 and -x in set 0.
    let wi = Vec3::new(0.48, 0.36, 0.8);
    let bumped = Scene {
        environment_map: None,
        name: "normal map in set 1".into(),
        triangles: mirrored(textured_quad(Vec3::ZERO, 10.0, 0)),
        materials: vec![Material { base_color: Vec3::splat(0.5), normal_texture: Some(0), ..Default::default() }],
        textures: vec![texture(1, 1, vec![[0.8, 0.5, 0.9, 1.0]])],
        lights: vec![PunctualLight { name: "sun".into(), kind: PunctualLightKind::Directional, position: Vec3::ZERO, direction: -wi, intensity: Vec3::ONE }],
        camera: Camera::look_at("down", Vec3::new(0.0, 0.0, 1.0), Vec3::ZERO, Vec3::Y, 1e-3),
        environment: Vec3::ZERO,
    };
    for (set, x) in [(1, 0.6f32), (0, -0.6)] {
        let film = render(&SceneData::new(&reading(&bumped, set), 4, 4), &RenderSettings { width: 4, height: 4, spp: 4, max_depth: 1, ..Default::default() });
        let expected = 0.5 * Vec3::new(x, 0.0, 0.8).dot(wi) as f64 / std::f64::consts::PI;
        let mean = super::film_mean(&film)[0];
        assert!((mean - expected).abs() < 1e-5, "normal map from set {set}: {mean}, expected {expected}");
    }
    // Light sampling (and BSDF rays that meet the light) read the light's set.
    let (half, h, grey) = (0.5f32, 0.8f32, 0.3f32);
    let mut light = textured_quad(Vec3::new(0.0, 0.0, h), half, 1);
    for t in &mut light {
        t.positions.swap(1, 2); // face down
        t.normals = [-Vec3::Z; 3];
        t.uvs = [Vec2::new(0.9, 0.5); 3]; // the black texel
        t.second_uvs = Some([Vec2::new(0.1, 0.5); 3]); // the grey one
    }
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, emissive_texture: Some(0), ..Default::default() };
    let lit = Scene { textures: vec![texture(2, 1, vec![[grey, grey, grey, 1.0], [0.0, 0.0, 0.0, 1.0]])], ..floor_under("textured light in set 1", light, emitter) };
    let settings = RenderSettings { width: 4, height: 4, spp: 4096, max_depth: 1, seed: 4, ..Default::default() };
    let (mean, error) = film_mean_and_error(&render(&SceneData::new(&reading(&lit, 1), 4, 4), &settings), 0);
    let (half, h) = (half as f64, h as f64);
    let expected = grey as f64 * rectangle_irradiance(-half, half, -half, half, h) * 0.5 / std::f64::consts::PI;
    let z = (mean - expected) / error;
    assert!(z.abs() < 5.0, "under the light read in set 1: {mean} +- {error}, expected {expected} (z = {z:.2})");
    let (dark, _) = film_mean_and_error(&render(&SceneData::new(&reading(&lit, 0), 4, 4), &settings), 0);
    assert_eq!(dark, 0.0, "under the light read in set 0 (its black texel)");
}

/// Alpha modes. MASK: a black plate whose 2 x 1 texture is opaque on one half and clear on the
/// other, in front of an emitter of radiance 1, shows the emitter exactly where the alpha is
/// below the cutoff and nothing elsewhere; over a floor under a directional light it casts a
/// shadow exactly where it is opaque (shadow rays run the same test), the rest of the floor lit
/// as if it were not there. BLEND: a black plate of alpha 0.3 lets 70% of the camera rays
/// through: each pixel is Bernoulli with p = 0.7, within its standard error.
pub fn check_alpha_modes(render: Renderer) {
    use strata::scene::{AlphaMode, PunctualLight, PunctualLightKind};
    let plate = |alpha_mode, alpha| Material { base_color: Vec3::ZERO, alpha_mode, alpha, base_color_texture: Some(0), double_sided: true, ..Default::default() };
    let halves = texture(2, 1, vec![[1.0, 1.0, 1.0, 1.0], [1.0, 1.0, 1.0, 0.0]]);
    let mut triangles = textured_quad(Vec3::new(0.0, 0.0, 10.0), 1.0, 0).to_vec();
    triangles.extend(quad(Vec3::new(0.0, 0.0, 20.0), Vec3::X * 10.0, Vec3::Y * 10.0, 1));
    let seen = Scene {
        environment_map: None,
        name: "masked plate".into(),
        triangles,
        materials: vec![
            plate(AlphaMode::Mask { cutoff: 0.5 }, 1.0),
            Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() },
        ],
        textures: vec![halves.clone()],
        lights: vec![],
        camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * 0.1f32.atan()),
        environment: Vec3::ZERO,
    };
    let data = SceneData::new(&seen, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 16, max_depth: 0, ..Default::default() });
    // +x (u = 1, the clear texel) is on the image's left; the outer columns lie beyond the texel centres.
    for row in 0..4usize {
        let (left, right) = (film[row * 4].mean[0], film[row * 4 + 3].mean[0]);
        assert!(left == 1.0 && right == 0.0, "MASK, row {row}: {left} and {right}");
    }
    // Its shadow: the plate at height 1 over a floor, light straight down, the camera between.
    let mut shadow = seen.clone();
    shadow.triangles = textured_quad(Vec3::new(0.0, 0.0, 1.0), 1.0, 0).to_vec();
    shadow.triangles.extend(quad(Vec3::ZERO, Vec3::X * 10.0, Vec3::Y * 10.0, 1));
    shadow.materials[1] = Material { base_color: Vec3::splat(0.5), ..Default::default() };
    shadow.lights = vec![PunctualLight { name: "sun".into(), kind: PunctualLightKind::Directional, position: Vec3::ZERO, direction: -Vec3::Z, intensity: Vec3::ONE }];
    shadow.camera = Camera::look_at("down", Vec3::new(0.0, 0.0, 0.5), Vec3::ZERO, Vec3::Y, 2.0 * 1.0f32.atan());
    let data = SceneData::new(&shadow, 4, 4);
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 4, max_depth: 1, ..Default::default() });
    let lit = 0.5 / std::f32::consts::PI;
    // Looking down (-z) with +y up, +x is on the image's right: the clear half lights the right.
    for row in 0..4usize {
        let (left, right) = (film[row * 4].mean[0], film[row * 4 + 3].mean[0]);
        assert!(left == 0.0 && (right - lit).abs() < 1e-6, "MASK shadow, row {row}: {left} and {right} (lit: {lit})");
    }
    // BLEND.
    let mut blend = seen.clone();
    blend.materials[0] = Material { base_color_texture: None, ..plate(AlphaMode::Blend, 0.3) };
    let data = SceneData::new(&blend, 4, 4);
    let spp = 1024;
    let film = render(&data, &RenderSettings { width: 4, height: 4, spp, max_depth: 0, seed: 3, ..Default::default() });
    let (mean, error) = film_mean_and_error(&film, 0);
    let expected_error = (0.7f64 * 0.3 / (16.0 * spp as f64)).sqrt();
    let z = (mean - 0.7) / expected_error;
    assert!(z.abs() < 5.0, "BLEND: {mean} +- {error} of the light passes, expected 0.7 (z = {z:.2})");
}

/// Thin-walled transmission: a smooth white pane that transmits all of its base, between the
/// camera and an emitter of radiance 1 (nothing behind the camera), shows the emitter through
/// it dimmed by what its coat reflects: 1 - F0 = 0.96 head-on, within the pixels' standard
/// error (reflection and transmission are sampled lobes, so samples are 0 or about 1). A
/// transmission texture of 0.5 halves it (the rest of the base is diffuse, lit from behind the
/// camera by nothing).
pub fn check_thin_transmission(render: Renderer) {
    let mut triangles = textured_quad(Vec3::new(0.0, 0.0, 5.0), 1.5, 0).to_vec();
    triangles.extend(quad(Vec3::new(0.0, 0.0, 20.0), Vec3::Y * 30.0, Vec3::X * 30.0, 1)); // faces -z
    let pane = Material { base_color: Vec3::ONE, roughness: 0.0, specular: 1.0, transmission: 1.0, ..Default::default() };
    let scene = Scene {
        environment_map: None,
        name: "thin pane".into(),
        triangles,
        materials: vec![pane, Material { base_color: Vec3::ZERO, emission: Vec3::ONE, ..Default::default() }],
        textures: vec![],
        lights: vec![],
        camera: Camera::look_at("through", Vec3::ZERO, Vec3::Z, Vec3::Y, 0.05),
        environment: Vec3::ZERO,
    };
    let mut textured = scene.clone();
    textured.materials[0].transmission_texture = Some(0);
    textured.textures = vec![texture(1, 1, vec![[0.5, 0.0, 0.0, 1.0]])];
    for (scene, share) in [(scene, 1.0), (textured, 0.5)] {
        let data = SceneData::new(&scene, 4, 4);
        let film = render(&data, &RenderSettings { width: 4, height: 4, spp: 2048, max_depth: 2, seed: 9, ..Default::default() });
        let (mean, error) = film_mean_and_error(&film, 0);
        let expected = share * (1.0 - 0.04);
        let z = (mean - expected) / error.max(1e-6);
        assert!(z.abs() < 5.0, "through the pane, transmission {share}: {mean} +- {error}, expected {expected} (z = {z:.2})");
    }
}

/// An orthographic camera (ymag 1, looking along +z from the origin): parallel rays, so two
/// emitting squares of side 0.5, one at distance 5 and one at 50, cover 16 x 16 pixels each of
/// a 64 x 64 image, exactly where their world x and y put them (x in [-0.75, -0.25) maps to
/// pixels 8..24), radiance 1 inside and 0 outside. Its sample footprint is a pixel wide at any
/// distance: a 2 x 1 texture magnified to two pixels a texel at distance 100 keeps its finest
/// level (a footprint growing with distance would read the coarsest, their mean).
pub fn check_orthographic_camera(render: Renderer) {
    use strata::scene::{Projection, PunctualLight, PunctualLightKind};
    let mut camera = Camera::look_at("orthographic", Vec3::ZERO, Vec3::Z, Vec3::Y, 1.0);
    camera.projection = Projection::Orthographic { ymag: 1.0 };
    let emitter = Material { base_color: Vec3::ZERO, emission: Vec3::ONE, double_sided: true, ..Default::default() };
    let mut triangles = quad(Vec3::new(-0.5, 0.0, 5.0), Vec3::X * 0.25, Vec3::Y * 0.25, 0).to_vec();
    triangles.extend(quad(Vec3::new(0.5, 0.0, 50.0), Vec3::X * 0.25, Vec3::Y * 0.25, 0));
    let scene = Scene { environment_map: None, name: "two squares".into(), triangles, materials: vec![emitter], textures: vec![], lights: vec![], camera: camera.clone(), environment: Vec3::ZERO };
    let size = 64u32;
    let film = render(&SceneData::new(&scene, size, size), &RenderSettings { width: size, height: size, spp: 16, max_depth: 0, ..Default::default() });
    for (i, pixel) in film.iter().enumerate() {
        let (x, y) = (i as u32 % size, i as u32 / size);
        let inside = (24..40).contains(&y) && ((8..24).contains(&x) || (40..56).contains(&x));
        let expected = if inside { 1.0 } else { 0.0 };
        assert!((pixel.mean[0] - expected).abs() < 1e-6, "pixel ({x}, {y}): {}, expected {expected}", pixel.mean[0]);
    }
    let magnified = Scene {
        environment_map: None,
        name: "magnified".into(),
        triangles: textured_quad(Vec3::new(0.0, 0.0, 100.0), 1.0, 0).to_vec(),
        materials: vec![Material { base_color_texture: Some(0), ..Default::default() }],
        textures: vec![texture(2, 1, vec![[1.0; 4], [0.2, 0.2, 0.2, 1.0]])],
        lights: vec![PunctualLight { name: "sun".into(), kind: PunctualLightKind::Directional, position: Vec3::ZERO, direction: Vec3::Z, intensity: Vec3::ONE }],
        camera,
        environment: Vec3::ZERO,
    };
    let film = render(&SceneData::new(&magnified, 4, 4), &RenderSettings { width: 4, height: 4, spp: 1, max_depth: 1, ..Default::default() });
    let expected = |albedo: f32| albedo / std::f32::consts::PI;
    for row in 0..4usize {
        let (left, right) = (film[row * 4].mean[0], film[row * 4 + 3].mean[0]);
        assert!((left - expected(0.2)).abs() < 1e-6 && (right - expected(1.0)).abs() < 1e-6, "row {row}: {left} and {right}");
    }
}

/// Textures that scale a factor do so as the factor itself would: KHR_materials_specular's
/// texture (its alpha) on the coat, KHR_materials_clearcoat's (its red) on the clearcoat and (its
/// green) on the clearcoat's roughness. A grey quad with a rough coat, lit head-on by a sun: a
/// uniform texture of 0.5 renders as the factor 0.5, a texture of 0 as no coat at all, pixel for
/// pixel on the same sample stream; the full coat differs from the half one (the test sees it).
pub fn check_specular_texture(render: Renderer) {
    use strata::scene::{PunctualLight, PunctualLightKind};
    // `texel` is the texture's value where one is given; `coat` picks which factor it scales.
    #[derive(Clone, Copy, PartialEq)]
    enum Coat {
        Specular,
        Clearcoat,
        ClearcoatRoughness,
    }
    let scene = |coat: Coat, factor: f32, texel: Option<f32>| {
        let mut material = Material { base_color: Vec3::splat(0.5), roughness: 0.4, specular: 1.0, ..Default::default() };
        match coat {
            Coat::Specular => (material.specular, material.specular_texture) = (factor, texel.map(|_| 0)),
            Coat::Clearcoat => (material.clearcoat, material.clearcoat_roughness, material.clearcoat_texture) = (factor, 0.3, texel.map(|_| 0)),
            Coat::ClearcoatRoughness => (material.clearcoat, material.clearcoat_roughness, material.clearcoat_roughness_texture) = (1.0, factor, texel.map(|_| 0)),
        }
        Scene {
            environment_map: None,
            name: "coated quad".into(),
            triangles: textured_quad(Vec3::new(0.0, 0.0, 10.0), 1.0, 0).to_vec(),
            materials: vec![material],
            textures: texel.map(|t| vec![texture(2, 2, vec![[t, t, 0.9, t]; 4])]).unwrap_or_default(),
            lights: vec![PunctualLight { name: "sun".into(), kind: PunctualLightKind::Directional, position: Vec3::ZERO, direction: Vec3::Z, intensity: Vec3::ONE }],
            camera: Camera::look_at("head-on", Vec3::ZERO, Vec3::Z, Vec3::Y, 2.0 * 0.1f32.atan()),
            environment: Vec3::ZERO,
        }
    };
    let settings = RenderSettings { width: 8, height: 8, spp: 64, max_depth: 1, seed: 5, ..Default::default() };
    let film = |s: Scene| render(&SceneData::new(&s, 8, 8), &settings);
    let agree = |a: &[FilmPixel], b: &[FilmPixel], what: &str| {
        for (i, (x, y)) in a.iter().zip(b).enumerate() {
            for c in 0..3 {
                assert!((x.mean[c] - y.mean[c]).abs() <= 1e-5 * x.mean[c].abs().max(1e-3), "{what}, pixel {i}: {} against {}", x.mean[c], y.mean[c]);
            }
        }
    };
    for (coat, name) in [(Coat::Specular, "specular"), (Coat::Clearcoat, "clearcoat"), (Coat::ClearcoatRoughness, "clearcoat roughness")] {
        let half = film(scene(coat, 0.5, None));
        agree(&half, &film(scene(coat, 1.0, Some(0.5))), &format!("{name}: a texture of 0.5 against the factor 0.5"));
        if coat != Coat::ClearcoatRoughness {
            agree(&film(scene(coat, 0.0, None)), &film(scene(coat, 1.0, Some(0.0))), &format!("{name}: a texture of 0 against no coat"));
        }
        let full = film(scene(coat, 1.0, None));
        let seen = full.iter().zip(&half).filter(|(f, h)| (f.mean[0] - h.mean[0]).abs() > 0.01 * h.mean[0]).count();
        assert!(seen > 32, "{name}: the factor changes only {seen} of 64 pixels: the test would not see the texture");
    }
}
