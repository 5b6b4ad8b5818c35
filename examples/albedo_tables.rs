//! Writes `src/render/albedo_tables.txt` (`cargo xtask albedo-tables`): the GGX albedo table of
//! `strata::render::albedo_tables`, computed afresh.

fn main() {
    let path = std::env::args().nth(1).unwrap_or_else(|| "src/render/albedo_tables.txt".into());
    let started = std::time::Instant::now();
    let text = strata::render::albedo_tables::albedo_table_text(&strata::render::albedo_tables::compute_table());
    if let Err(e) = std::fs::write(&path, text) {
        eprintln!("error: {path}: {e}");
        std::process::exit(1);
    }
    eprintln!("wrote {path} in {:.1} s", started.elapsed().as_secs_f64());
}
