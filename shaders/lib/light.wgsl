// Light selection by emitted power (a discrete CDF or an alias table) or uniformly, and sampling
// of the chosen light.
// Rust twin: src/cpu/light.rs.
#import "lib/scene.wgsl"
#import "lib/sampling.wgsl"
#import "lib/distribution.wgsl"
#import "lib/intersect.wgsl"
#import "lib/environment.wgsl"
#import "lib/motion.wgsl"
#import "lib/texture.wgsl"

const LIGHT_TRIANGLE: u32 = 0u;
const LIGHT_POINT: u32 = 1u;
const LIGHT_SPOT: u32 = 2u;
const LIGHT_DIRECTIONAL: u32 = 3u;
const LIGHT_ENVIRONMENT: u32 = 4u;

// Specialization: a scene whose lights are all emitting triangles compiles no punctual lights.
override PUNCTUAL_LIGHTS: bool = true;

// The lights' distribution by emitted power (an alias table, or with LIGHT_SELECTION_POWER_CDF
// a CDF) is the first table in `distributions`.
const LIGHT_DISTRIBUTION: u32 = 0u;

const LIGHT_SELECTION_UNIFORM: u32 = 1u;
const LIGHT_SELECTION_POWER_CDF: u32 = 2u;

// By emitted power or, where the scene settings ask, uniformly. The alias table's two uniforms
// come from one: u * n picks the entry and its fraction (exact in f32: x - floor(x) rounds
// nothing) decides between the entry and its alias.
fn select_light(u: f32) -> u32 {
    if scene.light_selection == LIGHT_SELECTION_UNIFORM {
        return min(u32(u * f32(scene.light_count)), scene.light_count - 1u);
    }
    if scene.light_selection == LIGHT_SELECTION_POWER_CDF {
        return sample_discrete(LIGHT_DISTRIBUTION, u).index;
    }
    return sample_alias(LIGHT_DISTRIBUTION, vec2f(u, fract(u * f32(scene.light_count)))).index;
}

fn light_selection_pdf(light: u32) -> f32 {
    if scene.light_selection == LIGHT_SELECTION_UNIFORM {
        return 1.0 / f32(scene.light_count);
    }
    if scene.light_selection == LIGHT_SELECTION_POWER_CDF {
        return discrete_probability(LIGHT_DISTRIBUTION, light);
    }
    return alias_probability(LIGHT_DISTRIBUTION, light);
}

struct LightSample {
    // Incident radiance for area lights, intensity / distance^2 (or irradiance) for delta lights.
    radiance: vec3f,
    // Solid-angle density times the selection probability; the selection probability alone for
    // delta lights. Zero means no contribution.
    pdf: f32,
    // Unit direction toward the light.
    wi: vec3f,
    is_delta: bool,
    // The point on the light (for directional lights: far outside the scene along wi).
    position: vec3f,
    // Normal at the sampled point (area lights; zero for delta lights), for the shadow-ray offset.
    normal: vec3f,
    // Bound on the rounding error of `position` (area lights).
    position_error: vec3f,
}

// glTF KHR_lights_punctual's spot cone: a smooth step of cos(angle) between the outer and inner
// cones, squared.
fn spot_falloff(light: Light, wi: vec3f) -> f32 {
    let cd = dot(light.direction, -wi);
    let scale = 1.0 / max(0.001, light.cos_inner - light.cos_outer);
    let a = clamp((cd - light.cos_outer) * scale, 0.0, 1.0);
    return a * a;
}

// `time` places a moving emitter.
fn sample_light(p: vec3f, u_choice: f32, u_position: vec2f, time: f32) -> LightSample {
    var s: LightSample;
    s.pdf = 0.0;
    if scene.light_count == 0u {
        return s;
    }
    let index = select_light(u_choice);
    let light = load_light(index);
    let p_select = light_selection_pdf(index);
    if light.kind == LIGHT_TRIANGLE {
        let corners = triangle_positions(light.triangle, time);
        let p0 = corners.v0;
        let p1 = corners.v1;
        let p2 = corners.v2;
        let b = sample_uniform_triangle(u_position);
        let x = b.x * p0 + b.y * p1 + b.z * p2;
        let c = cross(p1 - p0, p2 - p0);
        let area = 0.5 * length(c);
        let n = normalize(c);
        let d = x - p;
        let distance_squared = dot(d, d);
        if distance_squared == 0.0 || area == 0.0 {
            return s;
        }
        let wi = d / sqrt(distance_squared);
        let cos_light = dot(n, -wi);
        if cos_light < 0.0 && light.two_sided == 0u {
            return s;
        }
        s.radiance = light.intensity;
        if TEXTURES && light.emissive_texture != NO_TEXTURE {
            let uvs = texture_uvs(light.emissive_texture, load_triangle_shading(light.triangle));
            s.radiance *= sample_texture(light.emissive_texture, interpolate_uvs(uvs, b.y, b.z)).xyz;
        }
        s.pdf = p_select * area_to_solid_angle_pdf(1.0 / area, distance_squared, cos_light);
        s.wi = wi;
        s.is_delta = false;
        s.position = x;
        s.normal = select(-n, n, cos_light > 0.0);
        s.position_error = interpolation_error(b, p0, p1, p2);
        return s;
    }
    // Lights at infinity: the shadow ray ends 4 scene radii away, past all geometry (which lies
    // within one radius of the origin, as p does).
    if ENVIRONMENT_MAP && light.kind == LIGHT_ENVIRONMENT {
        let e = sample_environment(u_position);
        if e.pdf > 0.0 {
            s.radiance = e.radiance;
            s.pdf = p_select * e.pdf;
            s.wi = e.wi;
            s.is_delta = false;
            s.position = p + e.wi * (4.0 * scene.scene_radius);
            s.normal = -e.wi;
            s.position_error = vec3f(0.0);
        }
        return s;
    }
    if !PUNCTUAL_LIGHTS {
        return s;
    }
    s.is_delta = true;
    s.normal = vec3f(0.0);
    if light.kind == LIGHT_DIRECTIONAL {
        s.wi = -light.direction;
        s.radiance = light.intensity;
        s.pdf = p_select;
        s.position = p + s.wi * (4.0 * scene.scene_radius);
        return s;
    }
    let d = light.position - p;
    let distance_squared = dot(d, d);
    if distance_squared == 0.0 {
        return s;
    }
    s.wi = d / sqrt(distance_squared);
    s.radiance = light.intensity / distance_squared;
    if light.kind == LIGHT_SPOT {
        s.radiance *= spot_falloff(light, s.wi);
    }
    s.pdf = p_select;
    s.position = light.position;
    return s;
}

// Density of sample_light producing the point on emitting triangle `light` seen at distance
// `distance` along a unit direction making cosine `cos_light` with the triangle's normal.
// Density of sample_light producing direction d from the environment map.
fn environment_light_pdf(d: vec3f) -> f32 {
    return light_selection_pdf(scene.environment_light) * environment_pdf(d);
}

fn triangle_light_pdf(light: u32, distance: f32, cos_light: f32, area: f32) -> f32 {
    return light_selection_pdf(light) * area_to_solid_angle_pdf(1.0 / area, distance * distance, cos_light);
}
