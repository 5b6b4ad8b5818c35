// Threads per workgroup of every wavefront stage (src/device_data/layouts.rs: WORKGROUP_SIZE).
const WORKGROUP_SIZE: u32 = 64u;
