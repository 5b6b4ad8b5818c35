// Ray-primitive tests and the ray-origin offset that keeps spawned rays off their own surface.
// Rust twin: src/cpu/intersect.rs.

const NO_HIT: u32 = 0xffffffffu;
const F32_MAX: f32 = 3.40282346638528859812e38;

// A ray prepared for the watertight test of Woop, Benthin and Wald (JCGT 2013): the axis where the
// direction is largest becomes z, and a shear maps the direction onto +z.
struct WatertightRay {
    origin: vec3f,
    axes: vec3u,   // kx, ky, kz
    shear: vec3f,  // Sx, Sy, Sz
}

fn largest_axis(v: vec3f) -> u32 {
    let a = abs(v);
    if a.x > a.y && a.x > a.z {
        return 0u;
    }
    if a.y > a.z {
        return 1u;
    }
    return 2u;
}

fn prepare_watertight_ray(origin: vec3f, direction: vec3f) -> WatertightRay {
    let kz = largest_axis(direction);
    var kx = (kz + 1u) % 3u;
    var ky = (kx + 1u) % 3u;
    // Keep the winding: swapping x and y mirrors the projection when the ray points down z.
    if direction[kz] < 0.0 {
        let swap = kx;
        kx = ky;
        ky = swap;
    }
    let sz = 1.0 / direction[kz];
    return WatertightRay(origin, vec3u(kx, ky, kz), vec3f(direction[kx] * sz, direction[ky] * sz, sz));
}

struct TriangleHit {
    hit: bool,
    t: f32,
    b1: f32,
    b2: f32,
}

// Edge functions are evaluated in the ray's sheared space, identically for the two triangles that
// share an edge, so a ray through an edge hits at least one of them (no cracks). Where an edge
// function is exactly zero (the ray passes through the edge itself) rasterization's top-left rule
// decides: the edge belongs to the triangle that sees it rising (or flat and pointing left) in
// that space, directed as its front face winds, so a consistently wound mesh counts it exactly
// once (WGSL has no f64 for the paper's exact fallback; ties need no more precision than this).
fn owns_edge(direction: vec2f, back_facing: bool) -> bool {
    let d = select(direction, -direction, back_facing);
    return d.y > 0.0 || (d.y == 0.0 && d.x < 0.0);
}

fn intersect_triangle(ray: WatertightRay, p0: vec3f, p1: vec3f, p2: vec3f, t_max: f32) -> TriangleHit {
    let miss = TriangleHit(false, 0.0, 0.0, 0.0);
    let a = p0 - ray.origin;
    let b = p1 - ray.origin;
    let c = p2 - ray.origin;
    let kx = ray.axes.x;
    let ky = ray.axes.y;
    let kz = ray.axes.z;
    let ax = a[kx] - ray.shear.x * a[kz];
    let ay = a[ky] - ray.shear.y * a[kz];
    let bx = b[kx] - ray.shear.x * b[kz];
    let by = b[ky] - ray.shear.y * b[kz];
    let cx = c[kx] - ray.shear.x * c[kz];
    let cy = c[ky] - ray.shear.y * c[kz];
    let u = cx * by - cy * bx;
    let v = ax * cy - ay * cx;
    let w = bx * ay - by * ax;
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return miss;
    }
    let det = u + v + w;
    if det == 0.0 {
        return miss;
    }
    let back_facing = det < 0.0;
    if (u == 0.0 && !owns_edge(vec2f(cx - bx, cy - by), back_facing))
        || (v == 0.0 && !owns_edge(vec2f(ax - cx, ay - cy), back_facing))
        || (w == 0.0 && !owns_edge(vec2f(bx - ax, by - ay), back_facing)) {
        return miss;
    }
    let az = ray.shear.z * a[kz];
    let bz = ray.shear.z * b[kz];
    let cz = ray.shear.z * c[kz];
    let t_scaled = u * az + v * bz + w * cz;
    // t = t_scaled / det must lie in (0, t_max): compare without dividing, signs taken from det.
    if det < 0.0 {
        if t_scaled >= 0.0 || t_scaled <= t_max * det {
            return miss;
        }
    } else if t_scaled <= 0.0 || t_scaled >= t_max * det {
        return miss;
    }
    let inv_det = 1.0 / det;
    // u weights p0, v weights p1, w weights p2.
    return TriangleHit(true, t_scaled * inv_det, v * inv_det, w * inv_det);
}

// Slab test. The caller clamps zero direction components (safe_inverse) so that 0 * inf never
// makes a NaN; t_far is widened by 1 + 2 gamma(3) so rounding never culls a box that the ray
// touches (Ize, "Robust BVH Ray Traversal", JCGT 2013). Returns the entry distance, or F32_MAX.
fn intersect_aabb(origin: vec3f, inverse_direction: vec3f, bounds_min: vec3f, bounds_max: vec3f, t_max: f32) -> f32 {
    let t0 = (bounds_min - origin) * inverse_direction;
    let t1 = (bounds_max - origin) * inverse_direction;
    let t_near3 = min(t0, t1);
    let t_far3 = max(t0, t1);
    let t_near = max(max(t_near3.x, t_near3.y), max(t_near3.z, 0.0));
    let t_far = min(min(t_far3.x, t_far3.y), min(t_far3.z, t_max)) * 1.0000003576278687;
    if t_near <= t_far {
        return t_near;
    }
    return F32_MAX;
}

// 1 / d with zero components replaced by a tiny signed value, keeping the inverse finite.
fn safe_inverse(d: vec3f) -> vec3f {
    let tiny = 1e-30;
    let safe = select(d, select(vec3f(-tiny), vec3f(tiny), d >= vec3f(0.0)), abs(d) < vec3f(tiny));
    return 1.0 / safe;
}

// gamma(7) = 7 u / (1 - 7 u) with u = 2^-24: the relative error bound of a 7-operation f32 result.
const GAMMA_7: f32 = 4.1723269e-7;

// Bound on the rounding error of a point interpolated from a triangle's vertices with
// barycentrics b (pbrt-v4 bounds b0 p0 + b1 p1 + b2 p2 by gamma(7) sum |b_i p_i|), taken with each
// vertex's largest coordinate in every component: the intersection test mixes all coordinates,
// and a wall at x = 0 must still move off its plane. It scales with the vertices' magnitudes, so
// it is as right for a triangle 1e-8 across at the origin as for one at 1e8.
fn max_component(v: vec3f) -> f32 {
    return max(max(abs(v.x), abs(v.y)), abs(v.z));
}

fn interpolation_error(b: vec3f, p0: vec3f, p1: vec3f, p2: vec3f) -> vec3f {
    let magnitude = abs(b.x) * max_component(p0) + abs(b.y) * max_component(p1) + abs(b.z) * max_component(p2);
    return vec3f(GAMMA_7 * magnitude);
}

fn next_float_up(x: f32) -> f32 {
    let bits = bitcast<u32>(x);
    if bits == 0x7f800000u {
        return x;
    }
    if bits == 0x80000000u {
        return 0.0;
    }
    return bitcast<f32>(select(bits - 1u, bits + 1u, x >= 0.0));
}

fn next_float_down(x: f32) -> f32 {
    let bits = bitcast<u32>(x);
    if bits == 0xff800000u {
        return x;
    }
    if bits == 0u {
        return -0.0;
    }
    return bitcast<f32>(select(bits + 1u, bits - 1u, x > 0.0));
}

// The intersection test's own t is a few ulps off too (pbrt-v4 bounds it per hit and requires t
// above the bound); instead the origin moves this many error bounds: one was enough for every
// case of the self-intersection tests (triangles from 1e-8 to 1e8, walls in coordinate planes),
// four leave a margin.
const OFFSET_SAFETY: f32 = 4.0;

// A ray origin off the surface at p (coordinates within `error` of the true point) on the side
// of n facing w: moved along n by the error bound projected on n (times OFFSET_SAFETY), then one
// more ulp away (pbrt-v4's OffsetRayOrigin). The offset scales with the triangle's coordinates,
// where a fixed epsilon would be lost in the rounding of large ones and jump over nearby
// geometry at small ones.
fn offset_ray_origin(p: vec3f, error: vec3f, n: vec3f, w: vec3f) -> vec3f {
    let d = OFFSET_SAFETY * dot(abs(n), error);
    var offset = d * n;
    if dot(w, n) < 0.0 {
        offset = -offset;
    }
    var po = p + offset;
    po.x = select(select(po.x, next_float_down(po.x), offset.x < 0.0), next_float_up(po.x), offset.x > 0.0);
    po.y = select(select(po.y, next_float_down(po.y), offset.y < 0.0), next_float_up(po.y), offset.y > 0.0);
    po.z = select(select(po.z, next_float_down(po.z), offset.z < 0.0), next_float_up(po.z), offset.z > 0.0);
    return po;
}
