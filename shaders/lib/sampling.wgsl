// Warps from [0,1)^2 to other domains, as pbrt's triplets: sample_X, X_pdf and invert_X
// (where an inverse exists). Densities are with respect to area on the target domain (solid
// angle for directions). Rust twin: src/cpu/sampling.rs.
#import "lib/rng.wgsl"

const PI: f32 = 3.14159265358979323846;
const TWO_PI: f32 = 6.28318530717958647692;
const INV_PI: f32 = 0.31830988618379067154;
const INV_TWO_PI: f32 = 0.15915494309189533577;
const INV_FOUR_PI: f32 = 0.07957747154594766788;
const PI_OVER_4: f32 = 0.78539816339744830961;
const PI_OVER_2: f32 = 1.57079632679489661923;

// Angle of (x, y) in [0, 1) turns.
fn turns(p: vec2f) -> f32 {
    let a = atan2(p.y, p.x) * INV_TWO_PI;
    return select(a, a + 1.0, a < 0.0);
}

// --- The unit disk ---

// The naive polar map r = u: NOT equal-area. Points crowd the centre, density 1 / (2 pi r); kept to
// show why the others exist.
fn sample_disk_polar_naive(u: vec2f) -> vec2f {
    let theta = TWO_PI * u.y;
    return u.x * vec2f(cos(theta), sin(theta));
}

fn disk_polar_naive_pdf(p: vec2f) -> f32 {
    let r = length(p);
    return select(0.0, INV_TWO_PI / r, r > 0.0 && r < 1.0);
}

fn invert_disk_polar_naive(p: vec2f) -> vec2f {
    return vec2f(length(p), turns(p));
}

// The equal-area polar map r = sqrt(u): uniform, but it stretches strata into thin wedges.
fn sample_disk_polar(u: vec2f) -> vec2f {
    let theta = TWO_PI * u.y;
    return sqrt(u.x) * vec2f(cos(theta), sin(theta));
}

fn invert_disk_polar(p: vec2f) -> vec2f {
    return vec2f(dot(p, p), turns(p));
}

// Density of every uniform disk warp (on the closed disk, with room for points the warps round
// onto or a few ulps past the rim).
fn uniform_disk_pdf(p: vec2f) -> f32 {
    return select(0.0, INV_PI, dot(p, p) <= 1.000001);
}

// Rejection: candidates uniform in the square, kept when inside the disk. The first candidate
// is u; further ones come from hashing `seed`. Acceptance rate pi / 4 per candidate.
struct DiskRejection {
    point: vec2f,
    candidates: u32,
}

fn sample_disk_rejection(u: vec2f, seed: u32) -> DiskRejection {
    var candidate = 2.0 * u - vec2f(1.0);
    for (var attempt = 1u; attempt < 64u; attempt++) {
        if dot(candidate, candidate) < 1.0 {
            return DiskRejection(candidate, attempt);
        }
        let h = pcg4d(vec4u(seed, attempt, 0x5eedu, 0u));
        candidate = 2.0 * vec2f(u32_to_unit_float(h.x), u32_to_unit_float(h.y)) - vec2f(1.0);
    }
    // 63 rejections in a row: probability (1 - pi/4)^63 < 1e-42.
    return DiskRejection(vec2f(0.0), 64u);
}

// Shirley and Chiu's concentric map (1997): squares to rings, so strata stay compact and the
// map has low distortion, unlike the polar map r = sqrt(u).
fn sample_concentric_disk(u: vec2f) -> vec2f {
    let offset = 2.0 * u - vec2f(1.0);
    if offset.x == 0.0 && offset.y == 0.0 {
        return vec2f(0.0);
    }
    var r: f32;
    var theta: f32;
    if abs(offset.x) > abs(offset.y) {
        r = offset.x;
        theta = PI_OVER_4 * (offset.y / offset.x);
    } else {
        r = offset.y;
        theta = PI_OVER_2 - PI_OVER_4 * (offset.x / offset.y);
    }
    return r * vec2f(cos(theta), sin(theta));
}

fn invert_concentric_disk(p: vec2f) -> vec2f {
    if p.x == 0.0 && p.y == 0.0 {
        return vec2f(0.5);
    }
    let r = length(p);
    var theta = atan2(p.y, p.x); // (-pi, pi]
    if theta < -PI_OVER_4 {
        theta += TWO_PI; // [-pi/4, 7pi/4): one branch of the forward map per quarter
    }
    var offset: vec2f;
    if theta < PI_OVER_4 {
        offset = vec2f(r, r * theta / PI_OVER_4);
    } else if theta < 3.0 * PI_OVER_4 {
        offset = vec2f(r * (PI_OVER_2 - theta) / PI_OVER_4, r);
    } else if theta < 5.0 * PI_OVER_4 {
        offset = vec2f(-r, -r * (theta - PI) / PI_OVER_4);
    } else {
        offset = vec2f(-r * (3.0 * PI_OVER_2 - theta) / PI_OVER_4, -r);
    }
    return clamp(0.5 * (offset + vec2f(1.0)), vec2f(0.0), vec2f(ONE_MINUS_EPSILON));
}

// --- Directions ---

fn sample_uniform_sphere(u: vec2f) -> vec3f {
    let z = 1.0 - 2.0 * u.x;
    let r = sqrt(max(0.0, 1.0 - z * z));
    let phi = TWO_PI * u.y;
    return vec3f(r * cos(phi), r * sin(phi), z);
}

fn uniform_sphere_pdf() -> f32 {
    return INV_FOUR_PI;
}

fn invert_uniform_sphere(w: vec3f) -> vec2f {
    return vec2f(0.5 * (1.0 - w.z), turns(w.xy));
}

// Around +z.
fn sample_uniform_hemisphere(u: vec2f) -> vec3f {
    let z = u.x;
    let r = sqrt(max(0.0, 1.0 - z * z));
    let phi = TWO_PI * u.y;
    return vec3f(r * cos(phi), r * sin(phi), z);
}

fn uniform_hemisphere_pdf(w: vec3f) -> f32 {
    return select(0.0, INV_TWO_PI, w.z >= 0.0);
}

fn invert_uniform_hemisphere(w: vec3f) -> vec2f {
    return vec2f(w.z, turns(w.xy));
}

// Uniform over the cone of directions within theta_max of +z, given 1 - cos(theta_max) (which
// the caller computes without cancellation, e.g. 2 sin^2(theta_max / 2)). 1 - cos(theta) is
// sampled directly and sin(theta) follows from it, so tiny cones keep their precision.
fn sample_uniform_cone(u: vec2f, one_minus_cos_max: f32) -> vec3f {
    let one_minus_cos = u.x * one_minus_cos_max;
    let cos_theta = 1.0 - one_minus_cos;
    let sin_theta = sqrt(max(0.0, one_minus_cos * (2.0 - one_minus_cos)));
    let phi = TWO_PI * u.y;
    return vec3f(sin_theta * cos(phi), sin_theta * sin(phi), cos_theta);
}

fn uniform_cone_pdf(one_minus_cos_max: f32) -> f32 {
    return INV_TWO_PI / one_minus_cos_max;
}

fn invert_uniform_cone(w: vec3f, one_minus_cos_max: f32) -> vec2f {
    // 1 - cos(theta) as sin^2 / (1 + cos): no cancellation near the axis.
    let one_minus_cos = dot(w.xy, w.xy) / (1.0 + w.z);
    return vec2f(one_minus_cos / one_minus_cos_max, turns(w.xy));
}

// Malley's method: project the concentric disk up to the hemisphere around +z.
fn sample_cosine_hemisphere(u: vec2f) -> vec3f {
    let d = sample_concentric_disk(u);
    let z = sqrt(max(0.0, 1.0 - d.x * d.x - d.y * d.y));
    return vec3f(d.x, d.y, z);
}

fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    return max(cos_theta, 0.0) * INV_PI;
}

fn invert_cosine_hemisphere(w: vec3f) -> vec2f {
    return invert_concentric_disk(w.xy);
}

// --- Triangles ---

// Uniform barycentrics (b0, b1, b2) on a triangle: b0 = 1 - sqrt(u0), b1 = u1 sqrt(u0). u0 and u1
// are not independent dimensions of the result: u0 picks the distance from the b0 vertex (with
// density growing linearly), u1 the position along that line (the conditional density).
fn sample_uniform_triangle(u: vec2f) -> vec3f {
    let s = sqrt(u.x);
    let b0 = 1.0 - s;
    let b1 = u.y * s;
    return vec3f(b0, b1, 1.0 - b0 - b1);
}

// Density over (b1, b2) in the unit right triangle, whose area is 1/2.
fn uniform_triangle_pdf(b: vec3f) -> f32 {
    return select(0.0, 2.0, all(b >= vec3f(0.0)));
}

fn invert_uniform_triangle(b: vec3f) -> vec2f {
    let s = 1.0 - b.x;
    return vec2f(s * s, select(0.0, b.y / s, s > 0.0));
}

// --- Power functions ---

// p(x) = (n + 1) x^n on [0, 1], by inverting its CDF x^(n+1).
fn sample_power(u: f32, n: f32) -> f32 {
    return pow(u, 1.0 / (n + 1.0));
}

fn power_pdf(x: f32, n: f32) -> f32 {
    return select(0.0, (n + 1.0) * pow(x, n), x >= 0.0 && x <= 1.0);
}

fn invert_power(x: f32, n: f32) -> f32 {
    return pow(x, n + 1.0);
}

// --- Area to solid angle ---

// The density of a point sampled on a surface with density pdf_area, seen as a direction from a
// point `distance_squared` away, at cosine `cos_surface` to the surface normal: pdf_area d^2 /
// |cos|. Grazing and coincident configurations have no finite density and give 0 (the sample is
// rejected), never an infinity.
fn area_to_solid_angle_pdf(pdf_area: f32, distance_squared: f32, cos_surface: f32) -> f32 {
    let c = abs(cos_surface);
    if c < 1e-7 || distance_squared <= 0.0 {
        return 0.0;
    }
    let pdf = pdf_area * distance_squared / c;
    let exponent = bitcast<u32>(pdf) & 0x7f800000u;
    return select(pdf, 0.0, exponent == 0x7f800000u);
}

// Veach's power heuristic (beta = 2) for one sample from each of two strategies:
// a^2 / (a^2 + b^2), from the ratio of the smaller to the larger pdf so that pdfs up to f32's
// largest (and infinity) never overflow the squares. A pdf of 0 (or NaN) gets weight 0.
fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    if !(pdf_a > 0.0) {
        return 0.0;
    }
    if !(pdf_b > 0.0) {
        return 1.0;
    }
    if pdf_a == pdf_b {
        return 0.5;
    }
    if pdf_a > pdf_b {
        let r = pdf_b / pdf_a;
        return 1.0 / (1.0 + r * r);
    }
    let r = pdf_a / pdf_b;
    let r2 = r * r;
    return r2 / (1.0 + r2);
}

// An orthonormal basis around a unit normal without branches on its direction: Duff et al.,
// "Building an Orthonormal Basis, Revisited" (JCGT 2017).
struct Frame {
    tangent: vec3f,
    bitangent: vec3f,
    normal: vec3f,
}

fn frame_from_normal(n: vec3f) -> Frame {
    let sign = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    let tangent = vec3f(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x);
    let bitangent = vec3f(b, sign + n.y * n.y * a, -n.y);
    return Frame(tangent, bitangent, n);
}

fn frame_to_world(f: Frame, v: vec3f) -> vec3f {
    return f.tangent * v.x + f.bitangent * v.y + f.normal * v.z;
}
