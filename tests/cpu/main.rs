//! CPU-only tests: run anywhere, no GPU adapter needed.

#[path = "../common/mod.rs"]
mod common;

mod bsdf;
mod bvh;
mod cli;
mod confidence;
mod distribution;
mod effects;
mod examples;
mod film;
mod gltf_import;
mod intersect;
mod layers;
mod layouts;
mod part;
mod peer;
mod pose;
mod refine;
mod render;
mod report;
mod rng;
mod sampler;
mod settings;
mod shader;
mod tiles;
mod twins;
mod warps;

