//! Writes `albedo_tables.txt` and `glass_albedo_tables.txt` into `src/render` (or the directory
//! given; `cargo xtask albedo-tables`): the tables of `strata::device_data::albedo_tables`, computed
//! afresh.

use strata::device_data::albedo_tables::{albedo_table_text, compute_tables, glass_table_text};

fn main() {
    let directory = std::path::PathBuf::from(std::env::args().nth(1).unwrap_or_else(|| "src/render".into()));
    let started = std::time::Instant::now();
    let (reflection, glass) = compute_tables();
    for (name, text) in [("albedo_tables.txt", albedo_table_text(&reflection)), ("glass_albedo_tables.txt", glass_table_text(&glass))] {
        let path = directory.join(name);
        if let Err(e) = std::fs::write(&path, text) {
            eprintln!("error: {}: {e}", path.display());
            std::process::exit(1);
        }
    }
    eprintln!("wrote the albedo tables into {} in {:.1} s", directory.display(), started.elapsed().as_secs_f64());
}
