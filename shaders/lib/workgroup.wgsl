// Threads per workgroup of every wavefront stage (src/gpu/layouts.rs: WORKGROUP_SIZE).
const WORKGROUP_SIZE: u32 = 64u;
