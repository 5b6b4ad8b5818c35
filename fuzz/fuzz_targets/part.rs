//! `.strata` parts and checkpoints, as `--resume` and `strata merge` read them: a file that
//! reads must merge (with itself: refused, its range overlaps) without a panic, and write and
//! read back the same. Anything may be an error; nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use strata::render::part::{Part, merge};

fuzz_target!(|data: &[u8]| {
    let dir = std::env::temp_dir();
    let (path, again) = (dir.join(format!("strata-fuzz-part-{}.strata", std::process::id())), dir.join(format!("strata-fuzz-part-{}-again.strata", std::process::id())));
    if std::fs::write(&path, data).is_err() {
        return;
    }
    if let Ok((part, _)) = Part::read_noting(&path) {
        let _ = merge(&[(path.clone(), part.clone()), (path.clone(), part.clone())]);
        part.write(&again).expect("a part that was read can be written");
        let back = Part::read(&again).expect("a part written reads back");
        assert_eq!(back.header, part.header);
        assert_eq!(bytemuck::cast_slice::<_, u8>(&back.film), bytemuck::cast_slice::<_, u8>(&part.film));
    }
});
