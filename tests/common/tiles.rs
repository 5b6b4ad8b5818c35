//! The film in tiles, on either device (tests/*/tiles.rs): a render whose film the device holds
//! a tile at a time is the one-tile render, bit for bit, after every pass (what `--watch` writes
//! and a checkpoint holds) and at the end, with every sampler, two wide filters, every adaptive
//! mode and a part of a sample range; a checkpoint of a tiled render resumes untiled to the
//! uninterrupted image; and the command's files do not change with `--tile-pixels`.

use strata::render::settings::{AdaptiveSettingsFile, FilmSettings, Settings};
use strata::gpu::GpuContext;
use strata::device_data::layouts::FilmPixel;
use strata::render::adaptive::AdaptiveMode;
use strata::device_data::filters::FilterKind;
use strata::render::job::Job;
use strata::device_data::sampler_data::SamplerKind;
use strata::render::{Device, RenderSettings, Renderer};

/// Odd sizes, so that tiles of 40 pixels start mid-row and the last tile is shorter.
const WIDTH: u32 = 23;
const HEIGHT: u32 = 13;

/// A film's bytes, to compare films bit for bit.
pub fn bits(film: &[FilmPixel]) -> &[u8] {
    bytemuck::cast_slice(film)
}

/// What the tiles must not change: each sampler, two wide filters (negative lobes included), and
/// each adaptive mode (the contrast mode's neighbourhoods and the dilation of every mode cross
/// the tile edges), with few samples so the modes stop pixels at different counts.
pub fn cases() -> Vec<(&'static str, Settings)> {
    let sampler = |kind| Settings { film: FilmSettings { sampler: Some(kind), spp: Some(6), ..Default::default() }, ..Default::default() };
    let adaptive = |mode| Settings { adaptive: AdaptiveSettingsFile { mode: Some(mode), min_spp: Some(4), target_error: Some(0.2), ..Default::default() }, film: FilmSettings { spp: Some(48), ..Default::default() }, ..Default::default() };
    vec![
        ("independent", sampler(SamplerKind::Independent)),
        ("stratified", sampler(SamplerKind::Stratified)),
        ("poisson", sampler(SamplerKind::Poisson)),
        ("sobol", sampler(SamplerKind::Sobol)),
        ("gaussian filter, radius 2", Settings { film: FilmSettings { filter: Some(FilterKind::Gaussian), filter_radius: Some(2.0), spp: Some(6), ..Default::default() }, ..Default::default() }),
        ("lanczos filter", Settings { film: FilmSettings { filter: Some(FilterKind::Lanczos), spp: Some(6), ..Default::default() }, ..Default::default() }),
        ("confidence", adaptive(AdaptiveMode::Confidence)),
        ("confidence, unbiased", Settings { adaptive: AdaptiveSettingsFile { unbiased: Some(true), ..adaptive(AdaptiveMode::Confidence).adaptive.clone() }, ..adaptive(AdaptiveMode::Confidence).clone() }),
        ("contrast", adaptive(AdaptiveMode::Contrast)),
        ("halves", adaptive(AdaptiveMode::Halves)),
        ("rmse", adaptive(AdaptiveMode::Rmse)),
        ("whitted", Settings { adaptive: AdaptiveSettingsFile { split_depth: Some(2), ..adaptive(AdaptiveMode::Whitted).adaptive.clone() }, ..adaptive(AdaptiveMode::Whitted).clone() }),
        ("kajiya", Settings { film: FilmSettings { spp: Some(16), ..adaptive(AdaptiveMode::Kajiya).film.clone() }, ..adaptive(AdaptiveMode::Kajiya).clone() }),
    ]
}

/// Every case, in tiles of 40 pixels (8 tiles) and of 150 (2), pass by pass against the render
/// in one tile; and one part of a render (samples 2 to 5, as `--part` renders it).
pub fn check_tiles_keep_the_image(device: Device, gpu: Option<&GpuContext>) {
    for (label, overrides) in cases() {
        let job = Job::prepare(None, &Settings { film: FilmSettings { width: Some(WIDTH), height: Some(HEIGHT), ..overrides.film.clone() }, ..overrides.clone() }).unwrap();
        for tile_pixels in [40, 150] {
            check_tiled(&job, &job.settings, label, tile_pixels, device, gpu);
        }
    }
    let job = Job::prepare(None, &Settings { film: FilmSettings { width: Some(WIDTH), height: Some(HEIGHT), spp: Some(12), ..Default::default() }, ..Default::default() }).unwrap();
    check_tiled(&job, &RenderSettings { range: Some([2, 9]), ..job.settings.clone() }, "samples 2 to 9", 40, device, gpu);
}

fn check_tiled(job: &Job, whole_settings: &RenderSettings, label: &str, tile_pixels: u32, device: Device, gpu: Option<&GpuContext>) {
    let tiled_settings = RenderSettings { tile_pixels: Some(tile_pixels), ..whole_settings.clone() };
    let mut whole = Renderer::new(&job.data, whole_settings, device, gpu).unwrap();
    let mut tiled = Renderer::new(&job.data, &tiled_settings, device, gpu).unwrap();
    let mode = whole_settings.adaptive.mode;
    // The refining modes' film is the host's: they trace lists of samples, in no tiles.
    let tiles = if mode.refines() { 1 } else { (WIDTH * HEIGHT).div_ceil(tile_pixels) };
    assert_eq!(whole.tiles().len(), 1);
    assert_eq!(tiled.tiles().len() as u32, tiles, "{label}: {:?}", tiled.tiles());
    let resumable = matches!(mode, AdaptiveMode::Off | AdaptiveMode::Confidence | AdaptiveMode::Halves | AdaptiveMode::Rmse);
    let mut checkpoint = None;
    let mut passes = 0;
    loop {
        let going_on = whole.pass().unwrap();
        assert_eq!(tiled.pass().unwrap(), going_on, "{label}: the tiled render's passes end elsewhere");
        if !going_on {
            break;
        }
        passes += 1;
        let at = format!("{label}, tiles of {tile_pixels} pixels, after pass {passes}");
        let film = tiled.film().unwrap();
        assert!(bits(&whole.film().unwrap()) == bits(&film), "{at}: the image differs");
        if mode == AdaptiveMode::Off {
            let spp = tiled.progress().spp;
            assert!(film.iter().all(|p| p.sample_count + p.dropped == spp), "{at}: the image is not whole: not every pixel holds {spp} samples");
        }
        if passes == 3 && resumable {
            let part = tiled.part("tiled").unwrap();
            assert!(bits(&part.film) == bits(&whole.part("whole").unwrap().film), "{at}: the checkpoint differs");
            checkpoint = Some(part);
        }
    }
    assert!(passes >= 3, "{label}: {passes} passes");
    let (whole, tiled) = (whole.finish().unwrap(), tiled.finish().unwrap());
    assert_eq!(tiled.tiles, tiles);
    assert!(bits(&whole.film) == bits(&tiled.film), "{label}, tiles of {tile_pixels} pixels: the finished image differs");
    assert_eq!((whole.spp, whole.passes, whole.rays), (tiled.spp, tiled.passes, tiled.rays), "{label}");
    if mode != AdaptiveMode::Off {
        let counts: std::collections::BTreeSet<u32> = whole.film.iter().map(|p| p.sample_count).collect();
        assert!(counts.len() > 1, "{label}: the mode should give pixels different counts: {counts:?}");
    }
    // A tiled render's checkpoint goes on in one tile to the image of the uninterrupted render.
    if let Some(part) = checkpoint {
        let mut resumed = Renderer::new(&job.data, whole_settings, device, gpu).unwrap();
        resumed.resume(&part).unwrap();
        while resumed.pass().unwrap() {}
        assert!(bits(&resumed.finish().unwrap().film) == bits(&whole.film), "{label}: resumed from a tiled checkpoint, the image differs");
    }
}

/// `strata render --tile-pixels` on `device` ("gpu" or "cpu"): the EXR's every channel (the
/// statistics layers too) and the PNGs, preview and heat maps, are bit for bit those of the
/// render in one tile. (The EXR's bytes are not compared: the exr crate writes its header's
/// attributes in a hash map's order.)
pub fn check_command_line_tiles(device: &str) {
    let dir = std::env::temp_dir().join(format!("strata-tiles-{device}-{}", std::process::id()));
    let render = |name: &str, extra: &[&str]| {
        let exr = dir.join(format!("{name}.exr"));
        let mut args = vec!["render", "--device", device, "--width", "31", "--height", "17", "--spp", "16", "--adaptive", "confidence", "--min-spp", "4"];
        args.extend(["--layers", "variance,spp,error", "--maps", "--quiet", "-o", exr.to_str().unwrap()]);
        args.extend(extra);
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_strata")).args(&args).output().unwrap();
        assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
        let (image, layers) = strata::image::read_exr_layers(&exr).unwrap();
        let mut channels: Vec<(String, Vec<u32>)> = vec![("RGB".into(), image.pixels.iter().flatten().map(|v| v.to_bits()).collect())];
        channels.extend(layers.iter().map(|c| (c.name.clone(), c.values.iter().map(|v| v.to_bits()).collect())));
        let pngs = ["png", "spp.png", "error.png"].map(|ext| std::fs::read(exr.with_extension(ext)).unwrap());
        (channels, pngs)
    };
    let (whole, whole_pngs) = render("whole", &[]);
    let (tiled, tiled_pngs) = render("tiled", &["--tile-pixels", "100"]);
    assert_eq!(whole.len(), 6, "RGB and five layers: {:?}", whole.iter().map(|c| &c.0).collect::<Vec<_>>());
    for ((name, a), (_, b)) in whole.iter().zip(&tiled) {
        assert!(a == b, "{device}: the EXR's {name} of a render in tiles of 100 pixels differs");
    }
    for (i, name) in ["the PNG", "the samples map", "the error map"].iter().enumerate() {
        assert!(whole_pngs[i] == tiled_pngs[i], "{device}: {name} of a render in tiles of 100 pixels differs");
    }
    std::fs::remove_dir_all(&dir).ok();
}
