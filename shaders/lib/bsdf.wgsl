// The Lambertian BSDF, evaluated and sampled in the shading frame.
// Rust twin: src/cpu/bsdf.rs.
#import "lib/sampling.wgsl"

fn lambert_f(albedo: vec3f) -> vec3f {
    return albedo * INV_PI;
}

// Cosine-weighted direction around the shading normal; f cos / pdf is the albedo.
fn sample_lambert(normal: vec3f, u: vec2f) -> vec3f {
    return frame_to_world(frame_from_normal(normal), sample_cosine_hemisphere(u));
}

fn lambert_pdf(normal: vec3f, wi: vec3f) -> f32 {
    return cosine_hemisphere_pdf(max(dot(normal, wi), 0.0));
}
