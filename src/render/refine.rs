//! Adaptive refinement in the pixel's square, driven by the host between passes: Whitted's
//! recursion (`whitted`) and Kajiya's split nodes (`kajiya`). Each round the scheme lists the
//! samples it wants (a `ListedSample`: pixel, sample index, and the region of the pixel its
//! position is uniform in, or a point), the device traces them without a reconstruction filter
//! (both schemes integrate the pixel's square, a box), and the scheme takes their radiance back.

use super::kajiya::Kajiya;
use super::region::Region;
use super::whitted::Whitted;
use crate::device_data::layouts::{FilmPixel, ListedSample};
use crate::device_data::sampler_data::SamplerData;
use glam::Vec3;

pub enum Refinement {
    Whitted(Whitted),
    Kajiya(Kajiya),
}

impl Refinement {
    /// The samples of the next round; empty when the scheme is done.
    pub fn next_samples(&mut self, sampler: &SamplerData, seed: u32) -> Vec<ListedSample> {
        match self {
            Refinement::Whitted(w) => w.next_samples(super::host_memory::available()),
            Refinement::Kajiya(k) => k.next_samples(sampler, seed),
        }
    }

    pub fn absorb(&mut self, values: &[Vec3]) {
        match self {
            Refinement::Whitted(w) => w.absorb(values),
            Refinement::Kajiya(k) => k.absorb(values),
        }
    }

    /// Why the scheme stopped short of its settings, if it did.
    pub fn stopped_short(&self) -> Option<&str> {
        match self {
            Refinement::Whitted(w) => w.stopped_short.as_deref(),
            Refinement::Kajiya(_) => None,
        }
    }

    pub fn film(&self) -> Vec<FilmPixel> {
        match self {
            Refinement::Whitted(w) => w.film(),
            Refinement::Kajiya(k) => k.film(),
        }
    }

    /// The most samples a pixel holds.
    pub fn spp(&self) -> u32 {
        match self {
            Refinement::Whitted(w) => w.film().iter().map(|p| p.sample_count + p.dropped).max().unwrap_or(0),
            Refinement::Kajiya(k) => k.spp(),
        }
    }

    /// Whitted's squares or Kajiya's leaves.
    pub fn regions(&self) -> Vec<Region> {
        match self {
            Refinement::Whitted(w) => w.regions(),
            Refinement::Kajiya(k) => k.regions(),
        }
    }

    /// Kajiya's pixels that met the target; none for Whitted, whose pixels only stop splitting.
    pub fn converged(&self) -> Option<usize> {
        match self {
            Refinement::Whitted(_) => None,
            Refinement::Kajiya(k) => Some(k.converged()),
        }
    }
}
