//! The random numbers under every sample: pcg4d against reference vectors, the float conversion
//! at its edges.

use strata::cpu::rng::{pcg4d, u32_to_unit_float};
use strata::cpu::sampler::{SampleKey, independent_1d};

#[test]
fn pcg4d_matches_reference_vectors() {
    // From an independent Python implementation of Jarzynski and Olano's pcg4d (JCGT 2020),
    // arithmetic modulo 2^32.
    let cases = [
        ([0, 0, 0, 0], [0x0f02f829, 0x2d568769, 0x32b0c43b, 0xd32548ea]),
        ([1, 2, 3, 4], [0x3622cd16, 0xf11471d8, 0xe1109b3f, 0x02b94c2f]),
        ([u32::MAX; 4], [0x974ed892, 0xc015dc67, 0x9f955760, 0xa1bba208]),
        ([12345, 678, 9, 0xdeadbeef], [0xa5b1af36, 0xd26108c1, 0x996ad8a2, 0x31dc3d15]),
    ];
    for (input, expected) in cases {
        assert_eq!(pcg4d(input), expected, "pcg4d({input:x?})");
    }
}

#[test]
fn unit_float_is_in_the_half_open_interval_and_exact() {
    assert_eq!(u32_to_unit_float(0), 0.0);
    assert_eq!(u32_to_unit_float(255), 0.0, "the low 8 bits are dropped");
    assert_eq!(u32_to_unit_float(0x8000_0000), 0.5);
    let largest = u32_to_unit_float(u32::MAX);
    assert!(largest < 1.0);
    assert_eq!(largest, 1.0 - 2f32.powi(-24));
    // Every one of the 2^24 values is distinct and exactly k * 2^-24.
    for k in [1u32, 2, 3, 1 << 23, (1 << 24) - 2] {
        assert_eq!(u32_to_unit_float(k << 8), k as f32 * 2f32.powi(-24));
    }
}

#[test]
fn sample_stream_is_a_pure_function_of_its_inputs() {
    let key = SampleKey { pixel: 17, index: 4, seed: 9 };
    assert_eq!(independent_1d(key, 3), independent_1d(key, 3));
    // Changing any one input changes the value.
    let base = independent_1d(key, 3);
    assert_ne!(base, independent_1d(SampleKey { pixel: 18, ..key }, 3));
    assert_ne!(base, independent_1d(SampleKey { index: 5, ..key }, 3));
    assert_ne!(base, independent_1d(SampleKey { seed: 10, ..key }, 3));
    assert_ne!(base, independent_1d(key, 4));
}

#[test]
fn sample_stream_is_uniform_by_chi_squared() {
    // 100 equal bins over 10^6 values from consecutive sample indices of one pixel and dimension:
    // chi-squared with 99 degrees of freedom stays below 148.2 with probability 0.999.
    let bins = 100;
    let n = 1_000_000u32;
    let mut counts = vec![0u32; bins];
    for index in 0..n {
        let u = independent_1d(SampleKey { pixel: 7, index, seed: 1 }, 11);
        counts[(u * bins as f32) as usize] += 1;
    }
    let expected = n as f64 / bins as f64;
    let chi2: f64 = counts.iter().map(|&c| (c as f64 - expected).powi(2) / expected).sum();
    assert!(chi2 < 148.2, "chi-squared {chi2:.1} for 99 degrees of freedom");
}
