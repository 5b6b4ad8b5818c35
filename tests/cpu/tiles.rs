//! The film in tiles on the CPU reference (tests/common/tiles.rs), how an image is cut into
//! tiles, and images too large for the host's memory refused before anything is allocated.

use crate::common::tiles::*;
use strata::render::Device;
use strata::render::tiles::film_tiles;

#[test]
fn tiles_keep_the_image_bit_for_bit_on_the_cpu() {
    check_tiles_keep_the_image(Device::Cpu, None);
}

#[test]
fn tiles_keep_the_command_lines_files_on_the_cpu() {
    check_command_line_tiles("cpu");
}

#[test]
fn tiles_cover_the_film_once_in_order_each_within_the_bound() {
    for (pixels, most) in [(1, 1), (1, 1000), (299, 40), (299, 150), (299, 299), (299, 300), (1000, 1), (1000, 999), (8_294_400, 1_677_721), (33_177_600, 1_677_721), (u32::MAX, u32::MAX / 3)] {
        let tiles = film_tiles(pixels, most);
        assert_eq!(tiles.len() as u32, pixels.div_ceil(most), "{pixels} pixels in tiles of at most {most}");
        let mut next = 0;
        for tile in &tiles {
            assert_eq!(tile.first_pixel, next, "{pixels} in {most}: {tiles:?}");
            assert!(tile.pixel_count >= 1 && tile.pixel_count <= most);
            // As even as can be: every tile but the last of the same size, the last no larger.
            assert!(tile.pixel_count <= tiles[0].pixel_count);
            next = tile.end();
        }
        assert_eq!(next, pixels);
        assert!(tiles[..tiles.len() - 1].iter().all(|t| t.pixel_count == tiles[0].pixel_count));
    }
}

/// Under an address-space limit of 4 GiB (`prlimit --as`), a 16384x8192 image (23.1 GiB: 181
/// bytes a pixel and 0.5 GiB for the process) is refused with both numbers before its film is
/// allocated.
#[test]
fn an_image_larger_than_the_memory_left_is_refused_with_the_numbers() {
    let out = std::process::Command::new("prlimit")
        .args(["--as=4294967296", env!("CARGO_BIN_EXE_strata"), "render", "--device", "cpu", "--width", "16384", "--height", "8192", "--spp", "1", "--quiet", "-o"])
        .arg(std::env::temp_dir().join("strata-never-written.exr"))
        .output()
        .expect("prlimit (util-linux) runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("a 16384x8192 image needs about 23.1 GiB of host memory (181 bytes a pixel"), "{stderr}");
    let left: f64 = stderr.split("more than the ").nth(1).and_then(|r| r.split(" GiB this process may still take").next()).and_then(|n| n.parse().ok()).expect(&stderr);
    assert!(left > 3.0 && left <= 4.0, "4 GiB less what the process has mapped: {stderr}");
}
