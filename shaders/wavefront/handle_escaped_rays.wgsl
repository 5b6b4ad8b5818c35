// Stage 3: rays that left the scene see the environment. A uniform one is not light-sampled, so
// a BSDF-sampled ray carries its full weight; a map is, so the ray's weight is MIS'd against the
// light sample that could have found the same direction. Not dispatched when the environment is black.
#import "wavefront/state.wgsl"
#import "lib/light.wgsl"

@compute @workgroup_size(WORKGROUP_SIZE)
fn handle_escaped_rays(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= atomicLoad(&queues.escaped_count) {
        return;
    }
    let slot = current_queue_offset() + escaped_queue[id.x];
    let path = ray_path(slot);
    let radiance = escaped_radiance(rays[slot].direction_pdf.xyz, rays[slot].direction_pdf.w);
    add_path_radiance(path, paths[path].throughput_filter.xyz * radiance);
}

// What a ray that left the scene in `direction` sees, MIS-weighted where it was BSDF-sampled
// (`bsdf_pdf` > 0) and the environment map is light-sampled.
fn escaped_radiance(direction: vec3f, bsdf_pdf: f32) -> vec3f {
    var radiance = scene.environment;
    if has_environment_map() {
        radiance = environment_radiance(direction);
        if bsdf_pdf > 0.0 && scene.environment_light != NO_LIGHT {
            radiance *= power_heuristic(bsdf_pdf, environment_light_pdf(direction));
        }
    }
    return radiance;
}
