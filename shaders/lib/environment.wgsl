// The environment: uniform (scene.environment), or a latitude-longitude map of radiance scaled
// by it, sampled as a light from a 2D piecewise-constant density of luminance times sin(theta)
// over its texels. Row 0 looks straight up (+y), the map's centre along -z; the map is constant
// over each texel (nearest lookup), as the density that samples it. Rust twin: src/cpu/environment.rs.
#import "lib/scene.wgsl"
#import "lib/sampling.wgsl"
#import "lib/distribution.wgsl"

// Specialization: a uniform (or black) environment compiles no map lookups.
override ENVIRONMENT_MAP: bool = false;

// Whether rays that leave the scene look up a map (the code may be compiled in without one).
fn has_environment_map() -> bool {
    return ENVIRONMENT_MAP && scene.environment_texture != NO_TEXTURE;
}

// 2 pi^2: the Jacobian of (u, v) -> direction is 2 pi^2 sin(theta).
const TWO_PI_SQUARED: f32 = 19.739208802178717;

fn environment_direction(uv: vec2f) -> vec3f {
    let theta = PI * uv.y;
    let phi = 2.0 * PI * (uv.x - 0.5);
    let sin_theta = sin(theta);
    return vec3f(sin_theta * sin(phi), cos(theta), -sin_theta * cos(phi));
}

fn environment_uv(d: vec3f) -> vec2f {
    let u = 0.5 + atan2(d.x, -d.z) * (0.5 * INV_PI);
    let v = acos(clamp(d.y, -1.0, 1.0)) * INV_PI;
    return min(vec2f(u, v), vec2f(ONE_MINUS_EPSILON));
}

fn environment_texel(texel: vec2u) -> vec3f {
    let info = load_texture_info(scene.environment_texture);
    let x = min(texel.x, info.width - 1u);
    let y = min(texel.y, info.height - 1u);
    return scene.environment * load_texel(info.offset + y * info.width + x).xyz;
}

fn environment_texel_at(uv: vec2f) -> vec2u {
    let info = load_texture_info(scene.environment_texture);
    return vec2u(u32(uv.x * f32(info.width)), u32(uv.y * f32(info.height)));
}

// Radiance arriving along -d, that is seen looking along d.
fn environment_radiance(d: vec3f) -> vec3f {
    if !has_environment_map() {
        return scene.environment;
    }
    return environment_texel(environment_texel_at(environment_uv(d)));
}

struct EnvironmentSample {
    wi: vec3f,
    radiance: vec3f,
    // Solid-angle density; zero means no sample.
    pdf: f32,
}

fn sample_environment(u: vec2f) -> EnvironmentSample {
    let s = sample_piecewise_constant_2d(scene.environment_table, u);
    let sin_theta = sin(PI * s.uv.y);
    if !(sin_theta > 0.0) || !(s.pdf > 0.0) {
        return EnvironmentSample(vec3f(0.0, 1.0, 0.0), vec3f(0.0), 0.0);
    }
    return EnvironmentSample(environment_direction(s.uv), environment_texel(s.texel), s.pdf / (TWO_PI_SQUARED * sin_theta));
}

// sin(theta) as the length of d's horizontal part: no cancellation near the poles, where
// 1 - d.y^2 would lose every digit.
fn environment_pdf(d: vec3f) -> f32 {
    let sin_theta = length(d.xz);
    if !(sin_theta > 0.0) {
        return 0.0;
    }
    return piecewise_constant_2d_pdf(scene.environment_table, environment_uv(d)) / (TWO_PI_SQUARED * sin_theta);
}
