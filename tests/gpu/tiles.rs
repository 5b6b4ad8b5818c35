//! The film in tiles on the GPU (tests/common/tiles.rs), and an image larger than one storage
//! binding of lavapipe's (128 MiB, 1.68 M pixels) rendered whole.

use strata::render::settings::{FilmSettings, Settings};
use crate::common::tiles::*;
use crate::context;
use strata::render::wavefront::Wavefront;
use strata::render::{Device, RenderSettings, Renderer};

#[test]
fn tiles_keep_the_image_bit_for_bit_on_the_gpu() {
    let Some(gpu) = context() else { return };
    check_tiles_keep_the_image(Device::Gpu, Some(&gpu));
}

#[test]
fn tiles_keep_the_command_lines_files_on_the_gpu() {
    if context().is_none() {
        return;
    }
    check_command_line_tiles("gpu");
}

/// A 1080p frame: in as many tiles as the device needs (two on lavapipe), and in tiles of
/// 700,000 pixels (three, with other edges), the same image, every pixel sampled once.
#[test]
fn a_frame_past_the_binding_limit_renders_whole_and_independent_of_its_tiles() {
    let Some(gpu) = context() else { return };
    let job = strata::render::job::Job::prepare(None, &Settings { film: FilmSettings { width: Some(1920), height: Some(1080), spp: Some(1), ..Default::default() }, ..Default::default() }).unwrap();
    let render = |settings: &RenderSettings| {
        let mut renderer = Renderer::new(&job.data, settings, Device::Gpu, Some(&gpu)).unwrap();
        while renderer.pass().unwrap() {}
        renderer.finish().unwrap()
    };
    let fitted = render(&job.settings);
    let most = Wavefront::most_film_pixels(&gpu);
    assert_eq!(fitted.tiles, (1920 * 1080u32).div_ceil(most), "{most} pixels a tile");
    if gpu.adapter_info.name.contains("llvmpipe") {
        assert_eq!(fitted.tiles, 2, "lavapipe binds 128 MiB, 1.68 M pixels");
    }
    assert!(fitted.film.iter().all(|p| p.sample_count + p.dropped == 1), "every pixel of every tile is sampled");
    assert_eq!(fitted.dropped_samples, 0);
    let other = render(&RenderSettings { tile_pixels: Some(700_000), ..job.settings.clone() });
    assert_eq!(other.tiles, 3);
    assert!(bits(&fitted.film) == bits(&other.film), "the tiles' edges change the image");
}
