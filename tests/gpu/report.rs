//! The convergence report on the GPU: its time is GPU time from timestamp queries, split by
//! stage, and the stage chart shows where it went.

use crate::context;
use strata::render::Device;
use strata::render::sampler_data::SamplerKind;
use strata::report::{CSV_COLUMNS, ReportSettings, run};

#[test]
fn the_report_times_the_gpu_by_stage() {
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
        samplers: vec![SamplerKind::Independent],
        modes: vec![],
        reference_spp: 256,
        effect_spp: 0,
    };
    run(&settings, Some(&gpu)).unwrap();
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let column = |name: &str| CSV_COLUMNS.iter().position(|c| *c == name).unwrap();
    for line in csv.lines().skip(1) {
        let fields: Vec<&str> = line.split(',').collect();
        // The adapter's name holds a comma: count from the end.
        let at = |name: &str| fields[fields.len() - CSV_COLUMNS.len() + column(name)];
        if !gpu.has_timestamps() {
            assert!(at("gpu_seconds").is_empty(), "{line}");
            continue;
        }
        let gpu_seconds: f64 = at("gpu_seconds").parse().unwrap();
        let stages: f64 = ["camera_seconds", "intersect_seconds", "shade_seconds", "shadow_seconds", "accumulate_seconds"].iter().map(|s| at(s).parse::<f64>().unwrap()).sum();
        let wall: f64 = at("wall_seconds").parse().unwrap();
        assert!(gpu_seconds > 0.0 && (stages - gpu_seconds).abs() < 1e-5 && gpu_seconds <= wall, "{line}");
    }
    assert_eq!(dir.join("cornell-box-stages.png").exists(), gpu.has_timestamps());
    std::fs::remove_dir_all(&dir).ok();
}
