//! The settings file and how a render job resolves it: known keys only (a typo is an error naming
//! the key and the file), paths relative to the file, flags over the file over the defaults.

use strata::render::settings::{AdaptiveSettingsFile, Analytic, FilmSettings, IntegratorSettings, LightSettings, Settings, ShutterSettings};
use std::path::{Path, PathBuf};
use strata::render::adaptive::AdaptiveMode;
use strata::device_data::filters::FilterKind;
use strata::render::job::Job;
use strata::device_data::sampler_data::SamplerKind;
use strata::device_data::scene_data::LightSelection;

fn temp_file(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("strata-settings-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

fn scenes() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes")
}

#[test]
fn every_key_parses() {
    let text = r#"
        scene = "box.gltf"
        [camera]
        name = "main"
        f_number = 2.8
        focus_distance = 3.0
        [shutter]
        open = 0.0
        close = 0.0
        segments = 4
        [film]
        width = 320
        height = 200
        spp = 16
        seed = 7
        sampler = "sobol"
        filter = "mitchell"
        filter_radius = 2.5
        time_limit = 10.0
        mipmaps = false
        [integrator]
        max_depth = 5
        russian_roulette = false
        gpu = "megakernel"
        [lights]
        selection = "uniform"
        environment = "sky.exr"
        environment_scale = 0.5
        [effects]
        depth_of_field = true
        motion_blur = false
        [adaptive]
        mode = "confidence"
        confidence = 0.99
        target_error = 0.01
        error_floor = 0.0
        min_spp = 32
        [reference]
        analytic = "furnace"
    "#;
    let s = Settings::parse(text, Path::new("/some/dir/scene.toml")).unwrap();
    assert_eq!(s.scene, Some(PathBuf::from("/some/dir/box.gltf")), "relative to the settings file");
    assert_eq!((s.film.width, s.film.height, s.film.spp, s.film.seed), (Some(320), Some(200), Some(16), Some(7)));
    assert_eq!((s.film.sampler, s.film.filter, s.film.filter_radius), (Some(SamplerKind::Sobol), Some(FilterKind::Mitchell), Some(2.5)));
    assert_eq!((s.film.time_limit, s.film.mipmaps), (Some(10.0), Some(false)));
    let a = &s.adaptive;
    assert_eq!((a.mode, a.confidence, a.target_error, a.error_floor, a.min_spp), (Some(AdaptiveMode::Confidence), Some(0.99), Some(0.01), Some(0.0), Some(32)));
    assert_eq!((s.integrator.max_depth, s.integrator.russian_roulette), (Some(5), Some(false)));
    assert_eq!(s.integrator.gpu, Some(strata::render::wavefront::Integrator::Megakernel));
    assert_eq!(s.lights.selection, Some(LightSelection::Uniform));
    assert_eq!((s.lights.environment, s.lights.environment_scale), (Some(PathBuf::from("/some/dir/sky.exr")), Some(0.5)));
    assert_eq!((s.camera.f_number, s.camera.focus_distance), (Some(2.8), Some(3.0)));
    assert_eq!(s.reference.analytic, Some(Analytic::Furnace));
}

#[test]
fn unknown_keys_and_bad_values_are_errors_naming_the_key_and_the_file() {
    for (text, mentions) in [
        ("[film]\nsampel = \"sobol\"\n", vec!["sampel"]),
        ("[adaptive]\nmode = \"recursive\"\n", vec!["recursive"]),
        ("[adaptive]\ntarget = 0.1\n", vec!["target"]),
        ("[flim]\nspp = 4\n", vec!["flim"]),
        ("spp = 4\n", vec!["spp"]),
        ("[film]\nsampler = \"halton\"\n", vec!["halton"]),
        ("[integrator]\ngpu = \"mega\"\n", vec!["mega"]),
        ("[film]\nspp = \"many\"\n", vec!["spp"]),
        ("[camera]\naperture_radius = 0.1\nf_number = 2.0\n", vec!["aperture_radius", "f_number"]),
        ("[camera]\nfocus_distance = -1.0\n", vec!["focus_distance"]),
        ("[shutter]\nopen = 1.0\nclose = 0.5\n", vec!["shutter.open"]),
        ("[shutter]\nsegments = 0\n", vec!["shutter.segments"]),
        ("[shutter]\nsegments = 65\n", vec!["shutter.segments"]),
        ("[lights]\nenvironment_scale = -2.0\n", vec!["environment_scale"]),
        ("[film\n", vec![]),
    ] {
        let path = temp_file("bad.toml", text);
        let error = Settings::load(&path).unwrap_err().to_string();
        assert!(error.contains("bad.toml"), "the error names the file: {error}");
        for m in mentions {
            assert!(error.contains(m), "the error for {text:?} names {m:?}: {error}");
        }
    }
}

#[test]
fn flags_override_the_file_which_overrides_the_defaults() {
    let path = temp_file("cornell.toml", &format!(
        "scene = \"{}\"\n[film]\nwidth = 40\nheight = 30\nspp = 8\nsampler = \"stratified\"\nfilter = \"tent\"\n[integrator]\nmax_depth = 3\n",
        scenes().join("cornell-box.gltf").display()
    ));
    let job = Job::prepare(Some(&path), &Settings::default()).unwrap();
    assert_eq!((job.settings.width, job.settings.height, job.settings.spp, job.settings.max_depth), (40, 30, 8, 3));
    assert_eq!((job.data.choices().sampler.kind, job.data.choices().filter), (SamplerKind::Stratified, FilterKind::Tent));
    let job = Job::prepare(Some(&path), &Settings { film: FilmSettings { spp: Some(2), sampler: Some(SamplerKind::Sobol), width: Some(20), ..Default::default() }, ..Default::default() }).unwrap();
    // A width alone keeps the file's 4:3 shape; both flags set both.
    assert_eq!((job.settings.width, job.settings.height, job.settings.spp), (20, 15, 2));
    assert_eq!(job.data.choices().sampler.kind, SamplerKind::Sobol);
    let job = Job::prepare(Some(&path), &Settings { film: FilmSettings { width: Some(20), height: Some(20), ..Default::default() }, ..Default::default() }).unwrap();
    assert_eq!((job.settings.width, job.settings.height), (20, 20));
    // The integrator from the file, and from the flag over it.
    use strata::render::wavefront::Integrator;
    let megakernel = temp_file("megakernel.toml", &format!("scene = \"{}\"\n[integrator]\ngpu = \"megakernel\"\n", scenes().join("cornell-box.gltf").display()));
    assert_eq!(Job::prepare(Some(&megakernel), &Settings::default()).unwrap().settings.integrator, Integrator::Megakernel);
    assert_eq!(Job::prepare(Some(&megakernel), &Settings { integrator: IntegratorSettings { gpu: Some(Integrator::Wavefront), ..Default::default() }, ..Default::default() }).unwrap().settings.integrator, Integrator::Wavefront);
    // Unset: auto, which a renderer resolves by the adapter's kind; a choice stays as it is.
    let auto = Job::prepare(Some(&scenes().join("cornell-box.gltf")), &Settings::default()).unwrap().settings.integrator;
    assert_eq!(auto, Integrator::Auto);
    assert_eq!(auto.resolve(wgpu::DeviceType::Cpu), Integrator::Megakernel, "lavapipe: the megakernel measured faster");
    assert_eq!(auto.resolve(wgpu::DeviceType::DiscreteGpu), Integrator::Wavefront);
    assert_eq!(Integrator::Wavefront.resolve(wgpu::DeviceType::Cpu), Integrator::Wavefront);
    // A glTF file alone: the defaults.
    let job = Job::prepare(Some(&scenes().join("cornell-box.gltf")), &Settings::default()).unwrap();
    assert_eq!((job.settings.width, job.settings.spp, job.settings.max_depth), (512, 64, 8));
    assert_eq!((job.data.choices().sampler.kind, job.data.choices().filter, job.data.choices().has_lens()), (SamplerKind::Independent, FilterKind::Box, false));
}

#[test]
fn the_lens_comes_from_a_radius_or_an_f_number_and_focuses_by_itself() {
    let cornell = scenes().join("cornell-box.gltf");
    let path = temp_file("fnumber.toml", &format!("scene = \"{}\"\n[camera]\nf_number = 2.0\n", cornell.display()));
    let job = Job::prepare(Some(&path), &Settings::default()).unwrap();
    // The Cornell camera's 39.3 degree field on a 24 mm frame: f = 12 mm / tan(19.65 deg) = 33.6 mm.
    let focal = 0.012 / (39.3077f32.to_radians() / 2.0).tan();
    assert!((job.data.params.lens_radius - focal / 4.0).abs() < 1e-5, "radius {} for f/2", job.data.params.lens_radius);
    // No focus distance given: what the image centre sees, the tall block's front face, which
    // crosses x = 278 mm at z = 247 + (423 - 278) / (423 - 265) * 49 = 291.97 mm: 10.9197 m away.
    assert!((job.data.params.focus_distance - 10.9197).abs() < 1e-3, "autofocus at {}", job.data.params.focus_distance);
    assert!(job.notes.iter().any(|n| n.contains("focused")));
    // Switched off, the same aperture renders a pinhole image.
    let off = temp_file("off.toml", &format!("scene = \"{}\"\n[camera]\naperture_radius = 0.1\n[effects]\ndepth_of_field = false\n", cornell.display()));
    assert!(!Job::prepare(Some(&off), &Settings::default()).unwrap().data.choices().has_lens());
}

#[test]
fn motion_blur_needs_a_shutter_and_a_settings_file_needs_a_scene() {
    let cornell = scenes().join("cornell-box.gltf");
    let path = temp_file("motion.toml", &format!("scene = \"{}\"\n[effects]\nmotion_blur = true\n", cornell.display()));
    let error = Job::prepare(Some(&path), &Settings::default()).err().unwrap().to_string();
    assert!(error.contains("motion.toml") && error.contains("shutter"), "{error}");
    let backwards = Settings { shutter: ShutterSettings { open: Some(1.0), close: Some(0.5), ..Default::default() }, ..Default::default() };
    // Flags are checked as flags: the error names them and where they came from.
    let error = Job::prepare(Some(&cornell), &backwards).err().unwrap().to_string();
    assert!(error.contains("the command line") && error.contains("--shutter-open") && error.contains("--shutter-close"), "{error}");
    // A shutter over a scene where nothing moves is no error, and says so.
    let still = Job::prepare(Some(&cornell), &Settings { shutter: ShutterSettings { open: Some(0.0), close: Some(1.0), ..Default::default() }, ..Default::default() }).unwrap();
    assert!(still.notes.iter().any(|n| n.contains("nothing moves")) && !still.data.scene.has_motion(), "{:?}", still.notes);
    let path = temp_file("noscene.toml", "[film]\nspp = 4\n");
    let error = Job::prepare(Some(&path), &Settings::default()).err().unwrap().to_string();
    assert!(error.contains("noscene.toml") && error.contains("scene"), "{error}");
}

#[test]
fn every_shipped_settings_file_prepares() {
    for entry in std::fs::read_dir(scenes()).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "toml") {
            Job::prepare(Some(&path), &Settings::default()).unwrap_or_else(|e| panic!("{e}"));
        }
    }
}

#[test]
fn effects_switched_off_in_the_settings_take_the_fast_path() {
    // The feature set the pipelines are specialized on: the depth-of-field scene with its lens,
    // then with `depth_of_field = false` written in a copy of its settings, which must compile no
    // lens code; the plain Cornell box needs shadow rays and nothing else.
    use strata::device_data::features::Features;
    let dof = Job::prepare(Some(&scenes().join("cornell-dof.toml")), &Settings::default()).unwrap();
    let plain = Features { lens: false, textures: false, punctual_lights: false, light_sampling: true, environment: false, environment_map: false, glossy: false, alpha: false, motion: false };
    assert_eq!(Features::of(&dof.data), Features { lens: true, ..plain });
    let text = std::fs::read_to_string(scenes().join("cornell-dof.toml")).unwrap();
    let scene = scenes().join("cornell-box.gltf");
    let text = text.replace("scene = \"cornell-box.gltf\"", &format!("scene = {:?}", scene.to_str().unwrap()));
    let off = temp_file("dof-off.toml", &format!("{text}\n[effects]\ndepth_of_field = false\n"));
    let job = Job::prepare(Some(&off), &Settings::default()).unwrap();
    assert_eq!(Features::of(&job.data), plain);
    let cornell = Job::prepare(Some(&scene), &Settings::default()).unwrap();
    assert_eq!(Features::of(&cornell.data), plain);
    // The motion-blur scene with `motion_blur = false`: posed at shutter open, nothing keyed.
    let blurred = Job::prepare(Some(&scenes().join("motion-blur.toml")), &Settings::default()).unwrap();
    assert_eq!(Features::of(&blurred.data), Features { motion: true, ..plain });
    let text = std::fs::read_to_string(scenes().join("motion-blur.toml")).unwrap();
    let scene = scenes().join("motion-blur.gltf");
    let text = text.replace("scene = \"motion-blur.gltf\"", &format!("scene = {:?}", scene.to_str().unwrap()));
    let off = temp_file("motion-off.toml", &format!("{text}\n[effects]\nmotion_blur = false\n"));
    let job = Job::prepare(Some(&off), &Settings::default()).unwrap();
    assert_eq!(Features::of(&job.data), plain);
    assert!(job.notes.iter().any(|n| n.contains("without motion blur")), "{:?}", job.notes);
    // Both posed where the animations have the scene at shutter open.
    let poses = |j: &Job| j.scene.triangles.iter().map(|t| t.positions).collect::<Vec<_>>();
    assert_eq!(poses(&job), poses(&blurred));
}

#[test]
fn a_bad_environment_map_is_an_error_naming_it() {
    // Missing, not an EXR, and an EXR holding a negative and a NaN radiance: each an error naming
    // the map's file and the problem, never a render.
    use strata::image::{RgbImage, write_exr};
    let cornell = scenes().join("cornell-box.gltf");
    let dir = temp_file("placeholder", "").parent().unwrap().to_path_buf();
    let not_exr = temp_file("not-an-image.exr", "hello");
    let mut negative = RgbImage { width: 4, height: 2, pixels: vec![[1.0; 3]; 8] };
    negative.pixels[5] = [0.5, -1.0, 0.5];
    let mut nan = RgbImage { width: 4, height: 2, pixels: negative.pixels.clone() };
    nan.pixels[5] = [f32::NAN, 0.0, 0.0];
    let (negative_path, nan_path) = (dir.join("negative.exr"), dir.join("nan.exr"));
    write_exr(&negative_path, &negative).unwrap();
    write_exr(&nan_path, &nan).unwrap();
    for (map, mentions) in [
        (dir.join("missing.exr"), "missing.exr"),
        (not_exr, "not-an-image.exr"),
        (negative_path, "texel (1, 1)"),
        (nan_path, "texel (1, 1)"),
    ] {
        let error = Job::prepare(Some(&cornell), &Settings { lights: LightSettings { environment: Some(map.clone()), ..Default::default() }, ..Default::default() }).err().unwrap().to_string();
        assert!(error.contains(map.file_name().unwrap().to_str().unwrap()) && error.contains(mentions), "{}: {error}", map.display());
    }
}

#[test]
fn an_environment_map_lights_the_scene_in_place_of_the_white_stand_in() {
    // BoxTextured has no lights, so the importer lights it with a white environment and says so;
    // with a map that note goes, the map is a light, and the pipelines compile its code.
    use strata::image::{RgbImage, write_exr};
    use strata::device_data::features::Features;
    let dir = temp_file("placeholder", "").parent().unwrap().to_path_buf();
    let map = dir.join("grey.exr");
    write_exr(&map, &RgbImage { width: 8, height: 4, pixels: vec![[0.5; 3]; 32] }).unwrap();
    let scene = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/gltf-samples/BoxTextured/BoxTextured.gltf");
    let plain = Job::prepare(Some(&scene), &Settings::default()).unwrap();
    assert!(plain.warnings.iter().any(|w| w.contains("white environment")));
    let lit = Job::prepare(Some(&scene), &Settings { lights: LightSettings { environment: Some(map), environment_scale: Some(2.0), ..Default::default() }, ..Default::default() }).unwrap();
    assert!(!lit.warnings.iter().any(|w| w.contains("white environment")), "{:?}", lit.warnings);
    assert_eq!((lit.data.params.light_count, lit.data.params.environment), (1, [2.0; 3]));
    let features = Features::of(&lit.data);
    assert!(features.environment_map && features.light_sampling && features.environment && features.textures, "{features:?}");
}

#[test]
fn adaptive_settings_come_from_the_file_and_the_flags() {
    // Without --spp an adaptive render may take up to 4096 samples a pixel; a flag overrides the
    // file; a bad value in the file is an error naming the file.
    let path = temp_file("adaptive.toml", &format!("scene = \"{}\"\n[adaptive]\nmode = \"confidence\"\ntarget_error = 0.05\n", scenes().join("cornell-box.gltf").display()));
    let job = Job::prepare(Some(&path), &Settings::default()).unwrap();
    let a = job.settings.adaptive;
    assert_eq!((a.mode, a.target_error, a.confidence, a.min_spp, job.settings.spp), (AdaptiveMode::Confidence, 0.05, 0.95, 16, 4096));
    let job = Job::prepare(Some(&path), &Settings { adaptive: AdaptiveSettingsFile { target_error: Some(0.01), mode: Some(AdaptiveMode::Off), ..Default::default() }, ..Default::default() }).unwrap();
    assert_eq!((job.settings.adaptive.mode, job.settings.adaptive.target_error, job.settings.spp), (AdaptiveMode::Off, 0.01, 64));
    let bad = temp_file("bad-adaptive.toml", &format!("scene = \"{}\"\n[adaptive]\nmode = \"confidence\"\nconfidence = 1.5\n", scenes().join("cornell-box.gltf").display()));
    let error = Job::prepare(Some(&bad), &Settings::default()).err().unwrap().to_string();
    assert!(error.contains("bad-adaptive.toml") && error.contains("confidence"), "{error}");
}

#[test]
fn hostile_numbers_in_the_settings_file_are_errors_naming_the_key() {
    // TOML spells nan and inf; every number a render reads must be refused, not rendered with.
    let scene = scenes().join("cornell-box.gltf");
    for (section, key) in [
        ("camera", "aperture_radius"),
        ("camera", "f_number"),
        ("camera", "focus_distance"),
        ("shutter", "open"),
        ("shutter", "close"),
        ("film", "filter_radius"),
        ("film", "time_limit"),
        ("lights", "environment_scale"),
        ("adaptive", "confidence"),
        ("adaptive", "target_error"),
        ("adaptive", "error_floor"),
    ] {
        for value in ["nan", "inf", "-inf"] {
            let text = format!("scene = \"{}\"\n[{section}]\n{key} = {value}\n", scene.display());
            let path = temp_file("hostile.toml", &text);
            let error = match Job::prepare(Some(&path), &Settings::default()) {
                Ok(_) => panic!("{section}.{key} = {value} was accepted"),
                Err(e) => e.to_string(),
            };
            assert!(error.contains("hostile.toml") && error.contains(key), "the error for {section}.{key} = {value} names the file and the key: {error}");
        }
    }
}

/// Each named choice reads back from its name, through `Choice` (the command line's parser)
/// and serde (the settings file) alike, and refuses a name it does not have.
fn check_choice<T: strata::choice::Choice + PartialEq + std::fmt::Debug + for<'de> serde::Deserialize<'de>>() {
    #[derive(serde::Deserialize)]
    struct Key<T> {
        value: T,
    }
    let names: std::collections::BTreeSet<_> = T::NAMES.iter().collect();
    assert_eq!(names.len(), T::ALL.len(), "{:?}: a name for each variant, none twice", T::NAMES);
    for &choice in T::ALL {
        assert_eq!(T::from_name(choice.name()), Some(choice));
        let key: Key<T> = toml::from_str(&format!("value = \"{}\"", choice.name())).unwrap();
        assert_eq!(key.value, choice);
    }
    assert_eq!(T::from_name("no-such-name"), None);
    let error = toml::from_str::<Key<T>>("value = \"no-such-name\"").err().expect("refused").to_string();
    assert!(T::NAMES.iter().all(|n| error.contains(n)), "{error}");
}

#[test]
fn named_choices_read_the_same_names_from_flags_and_settings_files() {
    use strata::device_data::filters::FilterKind;
    use strata::device_data::sampler_data::SamplerKind;
    use strata::device_data::scene_data::MaterialModel;
    use strata::render::adaptive::{AdaptiveMode, StatisticsLayer};
    check_choice::<SamplerKind>();
    check_choice::<FilterKind>();
    check_choice::<LightSelection>();
    check_choice::<MaterialModel>();
    check_choice::<AdaptiveMode>();
    check_choice::<StatisticsLayer>();
    check_choice::<strata::render::wavefront::Integrator>();
    check_choice::<strata::render::Device>();
    check_choice::<strata::lab::pictures::WarpKind>();
    assert_eq!(MaterialModel::GltfSpec.name(), "gltf-spec");
    assert_eq!(strata::choice::Choice::help(SamplerKind::Sobol), "Owen-scrambled Sobol' (Burley 2020), progressive.");
}

/// The keys of the settings file's example in `src/render/settings.rs`'s docs, "section.key"
/// (commented-out keys too).
fn documented_keys() -> (String, Vec<String>) {
    let source = std::fs::read_to_string(crate::common::repo_path("src/render/settings.rs")).unwrap();
    let block: Vec<&str> = source.lines().filter_map(|l| l.strip_prefix("//! ").or(l.strip_prefix("//!"))).skip_while(|l| *l != "```toml").skip(1).take_while(|l| *l != "```").collect();
    let (mut section, mut keys) = (String::new(), Vec::new());
    for line in &block {
        if let Some(name) = line.strip_prefix('[') {
            section = name.split(']').next().unwrap().to_string();
        } else if let Some((key, _)) = line.trim_start_matches("# ").split_once(" = ") {
            keys.push(if section.is_empty() { key.trim().to_string() } else { format!("{section}.{}", key.trim()) });
        }
    }
    (block.join("\n"), keys)
}

#[test]
fn every_settings_key_is_a_flag_and_the_documented_example_is_valid() {
    use clap::Args;
    let (example, keys) = documented_keys();
    let folder = tempfile_dir("example");
    std::fs::write(folder.join("sky.exr"), []).unwrap();
    Settings::parse(&example, &folder.join("example.toml")).unwrap();
    let command = Settings::augment_args(clap::Command::new("render"));
    let flags: std::collections::BTreeSet<String> = command.get_arguments().filter_map(|a| a.get_long()).map(|l| format!("--{l}")).collect();
    // Every key but the scene and the report's reference is a flag, and every flag a key.
    let flagged: std::collections::BTreeSet<String> = keys.iter().filter(|k| *k != "scene" && !k.starts_with("reference.")).map(|k| strata::render::settings::flag_of(k)).collect();
    assert_eq!(flagged, flags, "keys documented (as flags) against the command's flags");
}

fn tempfile_dir(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("strata-settings-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

#[test]
fn a_flag_is_refused_by_its_keys_rule_and_overrides_the_file() {
    let dir = tempfile_dir("flags");
    std::fs::copy(crate::common::repo_path("scenes/cornell-box.gltf"), dir.join("cornell-box.gltf")).unwrap();
    // (key, the file's line, the flag's value).
    type Case = (&'static str, &'static str, fn(&mut Settings));
    let bad: [Case; 6] = [
        ("camera.focus_distance", "[camera]\nfocus_distance = -5.0", |s| s.camera.focus_distance = Some(-5.0)),
        ("camera.aperture_radius", "[camera]\naperture_radius = inf", |s| s.camera.aperture_radius = Some(f32::INFINITY)),
        ("camera.f_number", "[camera]\nf_number = 0.0", |s| s.camera.f_number = Some(0.0)),
        ("film.filter_radius", "[film]\nfilter_radius = nan", |s| s.film.filter_radius = Some(f32::NAN)),
        ("lights.environment_scale", "[lights]\nenvironment_scale = -1.0", |s| s.lights.environment_scale = Some(-1.0)),
        ("shutter.segments", "[shutter]\nsegments = 0", |s| s.shutter.segments = Some(0)),
    ];
    for (key, text, set) in bad {
        let file = dir.join("bad.toml");
        std::fs::write(&file, format!("scene = \"cornell-box.gltf\"\n{text}\n")).unwrap();
        let from_file = Job::prepare(Some(&file), &Settings::default()).err().expect("refused").to_string();
        let mut flags = Settings::default();
        set(&mut flags);
        let from_flag = Job::prepare(None, &flags).err().expect("refused").to_string();
        let flag = strata::render::settings::flag_of(key);
        for error in [&from_file, &from_flag] {
            assert!(error.contains(key) && error.contains(&flag), "{key}: {error}");
        }
        assert!(from_file.contains("bad.toml") && from_flag.contains("the command line"), "{from_file} / {from_flag}");
    }
    // The flags win key by key; a lens given by radius replaces the file's f-number.
    let file = dir.join("good.toml");
    std::fs::write(&file, "scene = \"cornell-box.gltf\"\n[film]\nwidth = 20\nheight = 10\nspp = 3\n[camera]\nf_number = 2.0\n").unwrap();
    let flags = Settings { film: FilmSettings { spp: Some(5), ..Default::default() }, camera: strata::render::settings::CameraSettings { aperture_radius: Some(0.01), ..Default::default() }, ..Default::default() };
    let job = Job::prepare(Some(&file), &flags).unwrap();
    assert_eq!((job.settings.width, job.settings.height, job.settings.spp), (20, 10, 5));
    assert_eq!(job.data.choices().lens_radius, 0.01);
}

#[test]
fn an_exr_whose_data_window_cannot_be_held_is_refused_before_it_is_read() {
    // Found by the fuzzer (tests/fuzz-found): a 64 x 16744705 data window, allocated in full
    // before, until memory ran out.
    let path = crate::common::repo_path("tests/fuzz-found/environment-data-window.exr");
    let error = strata::scene::environment::EnvironmentMap::load(&path).expect_err("refused").to_string();
    assert!(error.contains("environment-data-window.exr") && error.contains("64x16744705") && error.contains("2^28"), "{error}");
}
