//! What measures and shows Strata rather than renders with it: the bench's parts, the
//! convergence report, the effect variants both use, the scene exported for Mitsuba 3 and
//! Embree's tutorials run beside it, and the pictures of samplers and warps.

pub mod bench;
pub mod effects;
pub mod peer;
pub mod pictures;
pub mod report;
