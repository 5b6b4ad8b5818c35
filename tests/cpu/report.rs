//! The convergence report end to end, small: a CSV with every column, errors that fall with the
//! sample count, the independent sampler's slope near -0.5, and a reference reused only when its
//! provenance matches.

use strata::render::settings::{FilmSettings, Settings};
use strata::render::Device;
use strata::render::adaptive::AdaptiveMode;
use strata::device_data::sampler_data::SamplerKind;
use strata::render::confidence::student_t_quantile;
use strata::render::job::DEFAULT_MAX_DEPTH;
use strata::lab::report::{CSV_COLUMNS, EFFECT_CSV_COLUMNS, ReportSettings, commit, run};

/// Splits a CSV line, keeping quoted fields (which hold commas) whole.
fn fields(line: &str) -> Vec<String> {
    let (mut out, mut field, mut quoted) = (Vec::new(), String::new(), false);
    for c in line.chars() {
        match c {
            '"' => quoted = !quoted,
            ',' if !quoted => out.push(std::mem::take(&mut field)),
            _ => field.push(c),
        }
    }
    out.push(field);
    out
}

/// The log-log slope of relative RMSE against spp over (spp, relMSE) points, with the half-width
/// of its 99.9% interval from the residuals of k points (k - 2 degrees of freedom).
fn slope_with_bound(points: &[(f64, f64)]) -> (f64, f64) {
    let logs: Vec<(f64, f64)> = points.iter().map(|(n, e)| (n.ln(), 0.5 * e.ln())).collect();
    let k = logs.len() as f64;
    let (mx, my) = (logs.iter().map(|p| p.0).sum::<f64>() / k, logs.iter().map(|p| p.1).sum::<f64>() / k);
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    let slope = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum::<f64>() / sxx;
    let residual: f64 = logs.iter().map(|(x, y)| (y - my - slope * (x - mx)).powi(2)).sum::<f64>() / (k - 2.0);
    (slope, student_t_quantile(0.9995, k - 2.0) * (residual / sxx).sqrt())
}

#[test]
fn a_tiny_report_measures_what_it_renders() {
    let dir = std::env::temp_dir().join(format!("strata-report-{}", std::process::id()));
    let settings = ReportSettings {
        scenes: vec![],
        output: dir.clone(),
        width: 32,
        height: 32,
        max_spp: 128,
        budget: None,
        devices: vec![Device::Cpu],
        integrators: vec![],
        samplers: vec![SamplerKind::Independent, SamplerKind::Sobol],
        modes: vec![AdaptiveMode::Rmse],
        reference_spp: 2048,
        effect_spp: 16,
    };
    let written = run(&settings, None).unwrap();
    assert!(written.iter().all(|p| p.exists()), "{written:?}");
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(fields(lines.next().unwrap()), CSV_COLUMNS);
    let rows: Vec<Vec<String>> = lines.map(fields).collect();
    assert_eq!(rows.len(), 2 * 8 + 5, "two samplers, 1 to 128 spp, and the rmse mode's five targets");
    let column = |name: &str| CSV_COLUMNS.iter().position(|c| *c == name).unwrap();
    for sampler in ["independent", "sobol"] {
        let uniform = |r: &&Vec<String>| r[column("sampler")] == sampler && r[column("mode")] == "off";
        let of: Vec<(f64, f64)> = rows.iter().filter(uniform).map(|r| (r[column("spp")].parse().unwrap(), r[column("relmse")].parse().unwrap())).collect();
        assert!(of.last().unwrap().1 < of[0].1 / 16.0, "{sampler}: relMSE from {} at 1 spp to {} at 128", of[0].1, of.last().unwrap().1);
        // Rung by rung: twice the samples, at most half the error for independent samples (less
        // for Sobol'); over 32 x 32 pixels and three channels a relMSE is known to about 3%, so
        // each rung must be below 0.75 of the one before.
        for pair in of.windows(2) {
            assert!(pair[1].1 < 0.75 * pair[0].1, "{sampler}: relMSE {} at {} spp after {} at {}", pair[1].1, pair[1].0, pair[0].1, pair[0].0);
        }
        if sampler == "independent" {
            // Relative RMSE against spp in log-log: the fitted slope with its standard error from
            // the residuals of k points (k - 2 degrees of freedom); -0.5 must lie within the
            // 99.9% interval, and that interval must be narrow enough to tell it from the -0.75 of
            // better samplers.
            let (slope, bound) = slope_with_bound(&of);
            let reported: f64 = rows.iter().find(uniform).unwrap()[column("relative_rmse_slope")].parse().unwrap();
            eprintln!("independent: slope {slope:.3} +- {bound:.3} (99.9%), reported {reported}");
            assert!((slope - reported).abs() < 1e-3, "the CSV's slope {reported} against {slope}");
            assert!((slope + 0.5).abs() <= bound && bound < 0.2, "slope {slope} +- {bound}");
        }
    }
    // The rmse mode's ladder: tighter targets take more samples and reach lower errors.
    let rmse: Vec<(f64, f64, f64)> = rows
        .iter()
        .filter(|r| r[column("mode")] == "rmse")
        .map(|r| (r[column("target")].parse().unwrap(), r[column("spp")].parse().unwrap(), r[column("relmse")].parse().unwrap()))
        .collect();
    // Only the adaptive renders spend time deciding, and they are charged with it.
    for r in &rows {
        let deciding: f64 = r[column("adaptive_seconds")].parse().unwrap();
        assert_eq!(deciding > 0.0, r[column("mode")] == "rmse", "{r:?}");
    }
    for pair in rmse.windows(2) {
        assert!(pair[1].0 < pair[0].0 && pair[1].1 > pair[0].1 && pair[1].2 < pair[0].2, "rmse ladder (target, spp, relMSE): {rmse:?}");
    }
    // Thumbnails beside the reference, in the README.
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    // The calibration of the error estimate (uniform and adaptive), and where the rmse mode put its
    // samples.
    for file in [
        "cornell-box-reference.png",
        "cornell-box-cpu-independent-1spp.png",
        "cornell-box-cpu-sobol-128spp.png",
        "cornell-box-cpu-independent-calibration.png",
        "cornell-box-cpu-independent-rmse-calibration.png",
        "cornell-box-cpu-independent-rmse-spp.png",
    ] {
        assert!(dir.join(file).exists() && readme.contains(file), "{file} in {readme}");
    }
    let covered: Vec<f64> = readme.match_indices("% covered").map(|(i, _)| readme[..i].rsplit(' ').next().unwrap().parse().unwrap()).collect();
    eprintln!("covered: {covered:?}%");
    assert_eq!(covered.len(), 2);
    assert!(covered.iter().all(|c| (80.0..=99.5).contains(c)), "the 95% intervals cover {covered:?}% of the pixels");
    // The effect-cost table: depth of field, motion blur, soft shadows and each bounce of the
    // default depth, each with positive times and variances, in the CSV and the README.
    let effects = std::fs::read_to_string(dir.join("effects.csv")).unwrap();
    let mut lines = effects.lines();
    assert_eq!(fields(lines.next().unwrap()), EFFECT_CSV_COLUMNS);
    let effect_rows: Vec<Vec<String>> = lines.map(fields).collect();
    let named: Vec<&str> = effect_rows.iter().map(|r| r[3].as_str()).collect();
    assert_eq!(named.len(), 3 + DEFAULT_MAX_DEPTH as usize - 1, "{named:?}");
    for (row, prefix) in effect_rows.iter().zip(["depth of field", "motion blur", "soft shadows", "bounce 2 (depth 1 to 2)"]) {
        assert!(row[3].starts_with(prefix), "{named:?}");
    }
    for row in &effect_rows {
        let figures: Vec<f64> = row[5..9].iter().map(|f| f.parse().unwrap()).collect();
        assert!(figures.iter().all(|f| f.is_finite() && *f > 0.0), "{row:?}");
        assert!(readme.contains(&format!("| {} | cpu |", row[3])), "{} in {readme}", row[3]);
    }
    // The reference is reused only where its provenance matches and the tree is clean.
    let again = run(&ReportSettings { max_spp: 1, effect_spp: 0, ..settings }, None).unwrap();
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    let clean = commit(&dir).is_some_and(|c| !c.ends_with("-dirty"));
    assert_eq!(readme.contains("from the cache"), clean, "commit {:?}: {readme}", commit(&dir));
    assert!(again.len() >= 4);
    std::fs::remove_dir_all(&dir).ok();
}

/// The effect table's error figure needs no reference: with independent samples, the pixels' own
/// sample variance over n is the relMSE after n samples. Held against the relMSE measured
/// against a reference, both averaged over eight renders: their difference, over its standard
/// error from the per-term squared errors, is within 4 (a factor of 2 off would be 10 or more).
#[test]
fn relative_variance_predicts_the_relmse_it_needs_no_reference_for() {
    use strata::render::{RenderSettings, render};
    use strata::lab::report::{Reference, errors, relative_variance, RELMSE_EPSILON};
    let job = strata::render::job::Job::prepare(None, &Settings { film: FilmSettings { width: Some(32), height: Some(32), sampler: Some(SamplerKind::Independent), ..Default::default() }, ..Default::default() }).unwrap();
    let render_at = |spp: u32, seed: u32| render(&job.data, &RenderSettings { spp, seed, ..job.settings.clone() }, Device::Cpu, None, |_| {}).unwrap();
    let reference = Reference::from_render(&render_at(2048, 7), String::new());
    let spp = 256;
    let films: Vec<_> = (1..=8).map(|seed| render_at(spp, seed).film).collect();
    let predicted = films.iter().map(|f| relative_variance(f)).sum::<f64>() / films.len() as f64 / spp as f64;
    let measured = films.iter().map(|f| errors(f, &reference).relmse).sum::<f64>() / films.len() as f64;
    let terms: Vec<f64> = films
        .iter()
        .flat_map(|film| film.iter().enumerate())
        .flat_map(|(i, p)| (0..3).map(move |c| (i, c, p.mean[c] as f64)))
        .map(|(i, c, m)| {
            let r = reference.image.pixels[i][c] as f64;
            ((m - r).powi(2) - reference.variance[c][i] as f64) / (r * r + RELMSE_EPSILON)
        })
        .collect();
    let n = terms.len() as f64;
    let spread = (terms.iter().map(|t| (t - measured).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    let z = (predicted - measured) / (spread / n.sqrt());
    eprintln!("relMSE at {spp} spp: predicted {predicted:.4e}, measured {measured:.4e}, z = {z:.2}");
    assert!(z.abs() < 4.0, "predicted {predicted:.4e} against measured {measured:.4e}: z = {z:.2}");
}

/// A scene with an exact answer is measured against it, not a render: the furnace's error falls
/// as 1/spp all the way (a wrong answer would level off at its bias), and the report says so.
#[test]
fn the_furnace_is_measured_against_its_exact_answer() {
    let dir = std::env::temp_dir().join(format!("strata-report-furnace-{}", std::process::id()));
    let scene = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/furnace.toml");
    let settings = ReportSettings {
        scenes: vec![scene],
        output: dir.clone(),
        width: 16,
        height: 16,
        max_spp: 1024,
        budget: None,
        devices: vec![Device::Cpu],
        integrators: vec![],
        samplers: vec![SamplerKind::Independent],
        modes: vec![],
        reference_spp: 2048,
        effect_spp: 0,
    };
    run(&settings, None).unwrap();
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    assert!(readme.contains("reference exact (analytic: the furnace's L = e (1 + a + ... + a^k) = 0.9375 at max depth 3)"), "{readme}");
    assert!(!dir.join("references").exists(), "nothing rendered or cached as a reference");
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    let column = |name: &str| CSV_COLUMNS.iter().position(|c| *c == name).unwrap();
    let points: Vec<(f64, f64)> = csv.lines().skip(1).map(fields).map(|r| (r[column("spp")].parse().unwrap(), r[column("relmse")].parse().unwrap())).collect();
    let (slope, bound) = slope_with_bound(&points);
    eprintln!("furnace: slope {slope:.3} +- {bound:.3} (99.9%) over {points:?}");
    assert!((slope + 0.5).abs() <= bound && bound < 0.2, "slope {slope} +- {bound}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn a_budget_ends_the_ladder_and_its_last_render_is_still_shown() {
    // A budget every render exceeds: each ladder stops after its first rung, which is then its
    // last, so the thumbnails and the calibration plot show that render.
    let dir = std::env::temp_dir().join(format!("strata-report-budget-{}", std::process::id()));
    let settings = ReportSettings {
        scenes: vec![],
        output: dir.clone(),
        width: 16,
        height: 16,
        max_spp: 64,
        budget: Some(std::time::Duration::from_nanos(1)),
        devices: vec![Device::Cpu],
        integrators: vec![],
        samplers: vec![SamplerKind::Independent],
        modes: vec![],
        reference_spp: 256,
        effect_spp: 0,
    };
    run(&settings, None).unwrap();
    let csv = std::fs::read_to_string(dir.join("results.csv")).unwrap();
    assert_eq!(csv.lines().count(), 2, "one rung only:\n{csv}");
    let readme = std::fs::read_to_string(dir.join("README.md")).unwrap();
    for file in ["cornell-box-cpu-independent-1spp.png", "cornell-box-cpu-independent-calibration.png"] {
        assert!(dir.join(file).exists() && readme.contains(file), "{file} in {readme}");
    }
    std::fs::remove_dir_all(&dir).ok();
}
