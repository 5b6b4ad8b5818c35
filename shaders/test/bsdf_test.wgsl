// Test harness: glTF's metallic-roughness BSDF of lib/bsdf.wgsl about the normal +z. Output two
// vec4f per query: (the sampled wi, its pdf) and (f(wo, wi), 0); wi is zero for a sample lost
// below the surface.
#import "lib/bsdf.wgsl"

struct BsdfQuery {
    base_color: vec3f,
    metallic: f32,
    wo: vec3f,
    roughness: f32,
    u: vec3f, // lobe choice, then the 2D sample
    specular: f32,
    f0: vec3f,
    transmission: f32,
    eta: f32,
    clearcoat: f32,
    clearcoat_roughness: f32,
}

// Bind group 0 is the scene's (the albedo table and the material model); 1 the queries.
@group(1) @binding(0) var<storage, read> queries: array<BsdfQuery>;
@group(1) @binding(1) var<storage, read_write> outputs: array<vec4f>;

@compute @workgroup_size(64)
fn bsdf_test(@builtin(global_invocation_id) id: vec3u) {
    if id.x >= arrayLength(&queries) {
        return;
    }
    let q = queries[id.x];
    let m = Bsdf(q.base_color, q.metallic, q.roughness, q.specular, q.f0, q.transmission, q.eta, q.clearcoat, q.clearcoat_roughness);
    let n = vec3f(0.0, 0.0, 1.0);
    let wi = sample_bsdf(m, n, q.wo, q.u.x, q.u.yz);
    outputs[2u * id.x] = vec4f(wi, bsdf_pdf(m, n, q.wo, wi));
    outputs[2u * id.x + 1u] = vec4f(bsdf_f(m, n, q.wo, wi), 0.0);
}
