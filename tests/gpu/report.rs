//! The convergence report on the GPU: its time is GPU time from timestamp queries, split by
//! stage for the wavefront, and the stage chart shows where it went; the megakernel's rows stand
//! beside the wavefront's.

use crate::context;
use strata::render::Device;
use strata::device_data::sampler_data::SamplerKind;
use strata::render::wavefront::Integrator;
use strata::lab::report::{CSV_COLUMNS, ReportSettings, run};

#[test]
fn the_report_times_the_gpu_by_stage_and_both_integrators() {
    let Some(gpu) = context() else { return };
    let dir = std::env::temp_dir().join(format!("strata-gpu-report-{}", std::process::id()));
    let settings = ReportSettings {
        scenes: vec![],
        output: dir.clone(),
        width: 16,
        height: 16,
        max_spp: 8,
        budget: None,
        devices: vec![Device::Gpu],
        integrators: vec![Integrator::Wavefront, Integrator::Megakernel],
        samplers: vec![SamplerKind::Independent],
        modes: vec![],
        reference_spp: 256,
        effect_spp: 0,
    };
    run(&settings, Some(&gpu)).unwrap();
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let column = |name: &str| CSV_COLUMNS.iter().position(|c| *c == name).unwrap();
    // (spp, relMSE) of each integrator's rows.
    let (mut wavefront, mut megakernel) = (Vec::new(), Vec::new());
    for line in csv.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        // The adapter's name holds a comma: count columns after it from the end.
        let at = |name: &str| fields[fields.len() - CSV_COLUMNS.len() + column(name)];
        let integrator = fields[column("integrator")];
        let point = (at("spp").to_string(), at("relmse").to_string());
        match integrator {
            "wavefront" => wavefront.push(point),
            "megakernel" => megakernel.push(point),
            other => panic!("integrator {other:?}: {line}"),
        }
        if !gpu.has_timestamps() {
            assert!(at("gpu_seconds").is_empty(), "{line}");
            continue;
        }
        let gpu_seconds: f64 = at("gpu_seconds").parse().unwrap();
        let wall: f64 = at("wall_seconds").parse().unwrap();
        assert!(gpu_seconds > 0.0 && gpu_seconds <= wall, "{line}");
        // The wavefront's time splits by stage; the megakernel's is one dispatch (and accumulate).
        let stages: Vec<&str> = ["camera_seconds", "intersect_seconds", "shade_seconds", "shadow_seconds", "accumulate_seconds"].iter().map(|s| at(s)).collect();
        if integrator == "wavefront" {
            let sum: f64 = stages.iter().map(|s| s.parse::<f64>().unwrap()).sum();
            assert!((sum - gpu_seconds).abs() < 1e-5, "{line}");
        } else {
            assert!(stages.iter().all(|s| s.is_empty()), "{line}");
        }
    }
    // The same paths, bit for bit: the same samples and the same error at every rung.
    assert_eq!(megakernel, wavefront, "the megakernel's rows against the wavefront's");
    assert_eq!(wavefront.len(), 4, "rungs 1, 2, 4 and 8 spp");
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(readme.contains("| gpu megakernel independent |"), "the megakernel's row in the table");
    assert_eq!(dir.join("cornell-box-stages.png").exists(), gpu.has_timestamps());
    std::fs::remove_dir_all(&dir).ok();
}
