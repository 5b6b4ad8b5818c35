//! Twin of `shaders/wavefront/*.wgsl`: each stage as a function of one work item, with the names
//! of the WGSL entry points. `trace_path` runs them in the order the GPU dispatches them, so a
//! path's radiance is summed in the same order on both devices.

use super::bsdf::{bsdf_f, bsdf_pdf, reflects, sample_bsdf};
use super::bvh::{trace_closest, trace_occluded};
use super::camera::generate_camera_ray;
use super::film::{SampleBatch, batch_add, film_merge, is_accumulable};
use super::filter::sample_filter;
use super::intersect::{NO_HIT, offset_ray_origin};
use super::environment::environment_radiance;
use super::light::{environment_light_pdf, sample_light, triangle_light_pdf};
use super::sampler::*;
use super::sampling::power_heuristic;
use super::surface::surface_at;
use crate::device_data::layouts::{FilmPixel, Hit, ListedSample, NO_LIGHT, PassParams, PathState, RayWorkItem, ShadowRayWorkItem};
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec3};

/// `shaders/wavefront/shade.wgsl`'s SHADOW_RAY_END.
pub const SHADOW_RAY_END: f32 = 0.9999;

pub fn path_sample_key(pass: &PassParams, path: u32) -> SampleKey {
    let pixel = pass.first_pixel + path % pass.pixel_count;
    SampleKey { pixel, index: pass.first_sample + path / pass.pixel_count, seed: pass.seed }
}

/// `listed` is the path's `ListedSample` in a `LIST_SAMPLES` batch (whose `pass` names it as
/// its one pixel and first sample).
pub fn generate_camera_rays(scene: &SceneData, pass: &PassParams, path: u32, listed: Option<&ListedSample>) -> (RayWorkItem, PathState) {
    let key = path_sample_key(pass, path);
    let pixel = Vec2::new((key.pixel % pass.width) as f32, (key.pixel / pass.width) as f32);
    let u_pixel = sample_2d(&scene.choices().sampler, key, DIM_PIXEL);
    let (film_position, filter_weight) = match listed {
        Some(sample) => {
            let (lo, hi) = sample.region();
            (pixel + (lo + Vec2::from(u_pixel) * (hi - lo)), 1.0)
        }
        None => {
            let filter = sample_filter(scene, u_pixel);
            (pixel + Vec2::splat(0.5) + filter.offset, filter.weight)
        }
    };
    let u_lens = if scene.choices().has_lens() { sample_2d(&scene.choices().sampler, key, DIM_LENS) } else { [0.5, 0.5] };
    let time = if scene.scene.has_motion() { sample_1d(&scene.choices().sampler, key, DIM_TIME) } else { 0.0 };
    let ray = generate_camera_ray(scene, film_position, pass.width, pass.height, u_lens);
    (
        RayWorkItem { origin: ray.origin.to_array(), path, direction: ray.direction.to_array(), bsdf_pdf: 0.0 },
        PathState { throughput: [1.0; 3], filter_weight, radiance: [0.0; 3], time },
    )
}

pub fn intersect_closest(scene: &SceneData, ray: &RayWorkItem, time: f32) -> Option<Hit> {
    let closest = trace_closest(scene, ray.origin.into(), ray.direction.into(), time);
    (closest.triangle != NO_HIT).then_some(Hit { t: closest.t, b1: closest.b1, b2: closest.b2, triangle: closest.triangle })
}

pub fn handle_escaped_rays(scene: &SceneData, ray: &RayWorkItem, path: &mut PathState) {
    let mut radiance = Vec3::from(scene.params.environment);
    if scene.scene.has_environment_map() {
        let direction = Vec3::from(ray.direction);
        radiance = environment_radiance(scene, direction);
        if ray.bsdf_pdf > 0.0 && scene.params.environment_light != NO_LIGHT {
            radiance *= power_heuristic(ray.bsdf_pdf, environment_light_pdf(scene, direction));
        }
    }
    path.radiance = (Vec3::from(path.radiance) + Vec3::from(path.throughput) * radiance).to_array();
}

/// What shading one hit produces besides the path update.
#[derive(Default)]
pub struct Shaded {
    pub shadow_ray: Option<ShadowRayWorkItem>,
    pub continuation: Option<RayWorkItem>,
}

pub fn shade(scene: &SceneData, pass: &PassParams, depth: u32, ray: &RayWorkItem, hit: &Hit, path: &mut PathState) -> Shaded {
    let mut out = Shaded::default();
    let direction = Vec3::from(ray.direction);
    let s = surface_at(scene, hit.triangle, hit.b1, hit.b2, direction, path.time, pass.footprint_spread);
    let mut throughput = Vec3::from(path.throughput);
    // Leaving a solid: what it absorbed along the segment inside (Beer-Lambert).
    if s.absorption != Vec3::ZERO {
        throughput *= (-s.absorption * hit.t).exp();
    }
    let mut radiance = Vec3::from(path.radiance);

    if s.emission != Vec3::ZERO {
        let mut weight = 1.0;
        if ray.bsdf_pdf > 0.0 && s.light != NO_LIGHT {
            let cos_light = s.geometric_normal.dot(direction);
            weight = power_heuristic(ray.bsdf_pdf, triangle_light_pdf(scene, s.light, hit.t, cos_light, s.area));
        }
        radiance += throughput * s.emission * weight;
    }
    path.radiance = radiance.to_array();
    if depth >= pass.max_depth || !reflects(&s.bsdf) {
        return out;
    }
    let key = path_sample_key(pass, ray.path);
    let wo = -direction;

    if scene.params.light_count > 0 {
        let ls = sample_light(
            scene,
            s.position,
            sample_1d(&scene.choices().sampler, key, bounce_dimension(depth, BOUNCE_LIGHT_CHOICE)),
            sample_2d(&scene.choices().sampler, key, bounce_dimension(depth, BOUNCE_LIGHT_POSITION)),
            path.time,
        );
        let cos_surface = ls.wi.dot(s.shading_normal);
        let cos_geometric = ls.wi.dot(s.geometric_normal);
        let reachable = (cos_surface > 0.0 && cos_geometric > 0.0) || (s.bsdf.transmission > 0.0 && cos_surface < 0.0 && cos_geometric < 0.0);
        if ls.pdf > 0.0 && reachable && ls.radiance != Vec3::ZERO {
            let f = bsdf_f(scene, &s.bsdf, s.shading_normal, wo, ls.wi);
            let weight = if ls.is_delta { 1.0 } else { power_heuristic(ls.pdf, bsdf_pdf(scene, &s.bsdf, s.shading_normal, wo, ls.wi)) };
            let contribution = throughput * f * ls.radiance * (cos_surface.abs() * weight / ls.pdf);
            let origin = offset_ray_origin(s.position, s.position_error, s.geometric_normal, ls.wi);
            let target = if ls.is_delta { ls.position } else { offset_ray_origin(ls.position, ls.position_error, ls.normal, -ls.wi) };
            out.shadow_ray = Some(ShadowRayWorkItem {
                origin: origin.to_array(),
                path: ray.path,
                direction: (target - origin).to_array(),
                t_max: SHADOW_RAY_END,
                contribution: contribution.to_array(),
                ..Default::default()
            });
        }
    }

    let wi = sample_bsdf(
        scene,
        &s.bsdf,
        s.shading_normal,
        wo,
        sample_1d(&scene.choices().sampler, key, bounce_dimension(depth, BOUNCE_LOBE)),
        sample_2d(&scene.choices().sampler, key, bounce_dimension(depth, BOUNCE_BSDF)),
    );
    let pdf = bsdf_pdf(scene, &s.bsdf, s.shading_normal, wo, wi);
    let (cos_shading, cos_geometric) = (wi.dot(s.shading_normal), wi.dot(s.geometric_normal));
    if pdf == 0.0 || !((cos_shading > 0.0 && cos_geometric > 0.0) || (cos_shading < 0.0 && cos_geometric < 0.0)) {
        return out;
    }
    throughput *= bsdf_f(scene, &s.bsdf, s.shading_normal, wo, wi) * (cos_shading.abs() / pdf);
    if scene.choices().russian_roulette && depth >= 1 {
        let m = throughput.max_element();
        if m < 1.0 {
            let q = (1.0 - m).max(0.0);
            if sample_1d(&scene.choices().sampler, key, bounce_dimension(depth, BOUNCE_ROULETTE)) < q {
                path.throughput = throughput.to_array();
                return out;
            }
            throughput /= 1.0 - q;
        }
    }
    path.throughput = throughput.to_array();
    let origin = offset_ray_origin(s.position, s.position_error, s.geometric_normal, wi);
    out.continuation = Some(RayWorkItem { origin: origin.to_array(), path: ray.path, direction: wi.to_array(), bsdf_pdf: pdf });
    out
}

pub fn trace_shadow_rays(scene: &SceneData, shadow: &ShadowRayWorkItem, path: &mut PathState) -> bool {
    let occluded = trace_occluded(scene, shadow.origin.into(), shadow.direction.into(), shadow.t_max, path.time);
    if !occluded {
        path.radiance = (Vec3::from(path.radiance) + Vec3::from(shadow.contribution)).to_array();
    }
    !occluded
}

/// Rays one path traced, by kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayCounts {
    pub camera: u64,
    pub extension: u64,
    pub shadow: u64,
}

impl std::ops::AddAssign for RayCounts {
    fn add_assign(&mut self, o: RayCounts) {
        self.camera += o.camera;
        self.extension += o.extension;
        self.shadow += o.shadow;
    }
}

/// One whole path through every stage, in the GPU's order.
pub fn trace_path(scene: &SceneData, pass: &PassParams, path_index: u32, listed: Option<&ListedSample>) -> (PathState, RayCounts) {
    let (mut ray, mut path) = generate_camera_rays(scene, pass, path_index, listed);
    let mut counts = RayCounts { camera: 1, ..Default::default() };
    let environment_lit = Vec3::from(scene.params.environment) != Vec3::ZERO;
    for depth in 0..=pass.max_depth {
        let Some(hit) = intersect_closest(scene, &ray, path.time) else {
            if environment_lit {
                handle_escaped_rays(scene, &ray, &mut path);
            }
            break;
        };
        let shaded = shade(scene, pass, depth, &ray, &hit, &mut path);
        if let Some(shadow) = shaded.shadow_ray {
            counts.shadow += 1;
            trace_shadow_rays(scene, &shadow, &mut path);
        }
        match shaded.continuation {
            Some(next) => {
                counts.extension += 1;
                ray = next;
            }
            None => break,
        }
    }
    (path, counts)
}

/// `shaders/wavefront/accumulate.wgsl` for one pixel: its samples gathered in sample order and
/// merged into the film (the first of index `first_sample`); NaN, infinite or absurdly large
/// samples are left out and counted.
pub fn accumulate(pixel: &mut FilmPixel, first_sample: u32, samples: impl Iterator<Item = Vec3>) {
    let mut batch = SampleBatch::default();
    let mut dropped = 0;
    for (s, x) in samples.enumerate() {
        if is_accumulable(x) {
            batch = batch_add(batch, x, first_sample + s as u32);
        } else {
            dropped += 1;
        }
    }
    *pixel = film_merge(*pixel, batch, dropped);
}
