// Warps from [0,1)^2 to other domains, as pbrt's triplets: sample_X and X_pdf.
// Rust twin: src/cpu/sampling.rs.

const PI: f32 = 3.14159265358979323846;
const INV_PI: f32 = 0.31830988618379067154;
const PI_OVER_4: f32 = 0.78539816339744830961;
const PI_OVER_2: f32 = 1.57079632679489661923;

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

// Malley's method: project the concentric disk up to the hemisphere around +z.
fn sample_cosine_hemisphere(u: vec2f) -> vec3f {
    let d = sample_concentric_disk(u);
    let z = sqrt(max(0.0, 1.0 - d.x * d.x - d.y * d.y));
    return vec3f(d.x, d.y, z);
}

fn cosine_hemisphere_pdf(cos_theta: f32) -> f32 {
    return cos_theta * INV_PI;
}

// Uniform barycentrics (b0, b1, b2) on a triangle: b0 = 1 - sqrt(u0), b1 = u1 sqrt(u0).
fn sample_uniform_triangle(u: vec2f) -> vec3f {
    let s = sqrt(u.x);
    let b0 = 1.0 - s;
    let b1 = u.y * s;
    return vec3f(b0, b1, 1.0 - b0 - b1);
}

// Veach's power heuristic (beta = 2) for one sample from each of two strategies.
fn power_heuristic(pdf_a: f32, pdf_b: f32) -> f32 {
    let a = pdf_a * pdf_a;
    let b = pdf_b * pdf_b;
    if a + b == 0.0 {
        return 0.0;
    }
    return a / (a + b);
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
