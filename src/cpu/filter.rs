//! Twin of `shaders/lib/filter.wgsl`: pixel filter importance sampling.

use super::distribution::{distribution_f32, sample_piecewise_constant};
use crate::device_data::filters::{FILTER_TABULATED, FILTER_TENT};
use crate::device_data::scene_data::SceneData;
use glam::Vec2;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilterSample {
    pub offset: Vec2,
    pub weight: f32,
}

pub fn sample_tent(u: f32, radius: f32) -> f32 {
    if u < 0.5 { radius * ((2.0 * u).sqrt() - 1.0) } else { radius * (1.0 - (2.0 - 2.0 * u).sqrt()) }
}

pub fn sample_filter_table(scene: &SceneData, u: f32) -> Vec2 {
    let table = scene.params.filter_table;
    let radius = distribution_f32(&scene.distributions, table);
    let pieces = table + 2;
    let s = sample_piecewise_constant(&scene.distributions, pieces, u);
    let n = scene.distributions[pieces as usize];
    let sign = distribution_f32(&scene.distributions, pieces + 2 * n + 3 + s.piece);
    Vec2::new((2.0 * s.x - 1.0) * radius, sign)
}

pub fn sample_filter(scene: &SceneData, u: [f32; 2]) -> FilterSample {
    let radius = distribution_f32(&scene.distributions, scene.params.filter_table);
    match scene.choices().filter.code() {
        FILTER_TENT => FilterSample { offset: Vec2::new(sample_tent(u[0], radius), sample_tent(u[1], radius)), weight: 1.0 },
        FILTER_TABULATED => {
            let (x, y) = (sample_filter_table(scene, u[0]), sample_filter_table(scene, u[1]));
            let scale = distribution_f32(&scene.distributions, scene.params.filter_table + 1);
            FilterSample { offset: Vec2::new(x.x, y.x), weight: x.y * y.y * scale * scale }
        }
        _ => FilterSample { offset: (2.0 * Vec2::from(u) - Vec2::ONE) * radius, weight: 1.0 },
    }
}
