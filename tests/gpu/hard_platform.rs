//! Platform probes (docs/hard-cases.md): what this device does with floating point, reported,
//! and asserted where the renderer depends on it.

use crate::context;
use strata::gpu::harness::{KernelData, run_test_kernel};

#[test]
fn a_platform_probes() {
    let Some(gpu) = context() else { return };
    let inputs = [1.0 + 2f32.powi(-23), -(1.0 + 2f32.powi(-22)), 2f32.powi(24), 1.5, 2f32.powi(-140), 1.0, 100_000.0, f32::NAN, f32::INFINITY];
    let out: Vec<u32> = run_test_kernel(&gpu, "test/platform_probe.wgsl", "platform_probe", &inputs, 8, u32::MAX, &KernelData { threads: Some(1), ..Default::default() }).unwrap();
    let fma = f32::from_bits(out[0]);
    let reassociation = f32::from_bits(out[1]);
    let subnormal = f32::from_bits(out[2]);
    eprintln!("platform probes on {}:", gpu.adapter_info.name);
    eprintln!("  fma fused: {} (fma(a, a, c) = {fma:e})", fma != 0.0);
    eprintln!("  (2^24 + 1.5) - 2^24 = {reassociation} ({})", if reassociation == 2.0 { "evaluated as written" } else { "reassociated" });
    eprintln!("  subnormals: {} (2^-140 * 1 = {subnormal:e})", if subnormal == 0.0 { "flushed to zero" } else { "kept" });
    let kind = |bits: u32| match bits & 0x7fff_ffff {
        0x7f80_0000 => "an infinity",
        b if b > 0x7f80_0000 => "a NaN",
        _ => "finite",
    };
    eprintln!("  arithmetic 0/0 = {:#010x} ({}), 1/0 = {:#010x} ({})", out[3], kind(out[3]), out[4], kind(out[4]));
    eprintln!("  x != x for a NaN loaded from memory: {}", out[6] == 1);
    eprintln!("  a loop of 100000 iterations ran {} times", out[7]);
    // What the renderer relies on: NaN and infinities that reach the film through memory (as
    // path radiance does) fail its bit-pattern test (integer operations, which fast math leaves
    // alone), and loops run at least as long as the longest the renderer writes (the accumulate
    // stage's samples per pass). What arithmetic makes of 0/0 and 1/0 is reported only: under
    // fast math it is undefined (lavapipe has made 1/0 a NaN).
    assert_eq!(out[5], 1, "the film's bit-pattern test does not reject a loaded NaN and infinity here");
    assert!(out[7] >= strata::render::MAX_SAMPLES_PER_PASS, "loops stop after {} iterations", out[7]);
}
