// Test harness: light selection as next-event estimation makes it. Input: one uniform per query;
// output: the light select_light chooses and light_selection_pdf's probability of it (as bits).
#import "lib/light.wgsl"
#import "lib/workgroup.wgsl"

@group(1) @binding(0) var<storage, read> choices: array<f32>;
@group(1) @binding(1) var<storage, read_write> results: array<vec2u>;

@compute @workgroup_size(WORKGROUP_SIZE)
fn select_light_test(@builtin(global_invocation_id) id: vec3u, @builtin(num_workgroups) workgroups: vec3u) {
    let i = id.x + id.y * workgroups.x * WORKGROUP_SIZE;
    if i >= arrayLength(&choices) {
        return;
    }
    let light = select_light(choices[i]);
    results[i] = vec2u(light, bitcast<u32>(light_selection_pdf(light)));
}
