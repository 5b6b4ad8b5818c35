// Test harness: texel indices wrapped as texture lookups wrap them. Input: (index, size, mode, 0);
// output: the wrapped index.
#import "lib/texture.wgsl"

@group(1) @binding(0) var<storage, read> queries: array<vec4i>;
@group(1) @binding(1) var<storage, read_write> results: array<i32>;

@compute @workgroup_size(64)
fn wrap_test(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&queries) {
        return;
    }
    let q = queries[id.x];
    results[id.x] = wrap_texel_index(q.x, q.y, u32(q.z));
}
