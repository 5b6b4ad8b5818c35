//! Twin of `shaders/lib/intersect.wgsl`: watertight ray/triangle, slab test, ray-origin offset.

use glam::{UVec3, Vec2, Vec3};

pub const NO_HIT: u32 = u32::MAX;

pub struct WatertightRay {
    pub origin: Vec3,
    pub axes: UVec3,
    pub shear: Vec3,
}

pub fn largest_axis(v: Vec3) -> u32 {
    let a = v.abs();
    if a.x > a.y && a.x > a.z {
        0
    } else if a.y > a.z {
        1
    } else {
        2
    }
}

/// Woop, Benthin and Wald, "Watertight Ray/Triangle Intersection" (JCGT 2013).
pub fn prepare_watertight_ray(origin: Vec3, direction: Vec3) -> WatertightRay {
    let kz = largest_axis(direction);
    let mut kx = (kz + 1) % 3;
    let mut ky = (kx + 1) % 3;
    if direction[kz as usize] < 0.0 {
        std::mem::swap(&mut kx, &mut ky);
    }
    let sz = 1.0 / direction[kz as usize];
    WatertightRay {
        origin,
        axes: UVec3::new(kx, ky, kz),
        shear: Vec3::new(direction[kx as usize] * sz, direction[ky as usize] * sz, sz),
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleHit {
    pub hit: bool,
    pub t: f32,
    pub b1: f32,
    pub b2: f32,
}

/// Rasterization's top-left rule for an edge function that is exactly zero.
pub fn owns_edge(direction: Vec2, back_facing: bool) -> bool {
    let d = if back_facing { -direction } else { direction };
    d.y > 0.0 || (d.y == 0.0 && d.x < 0.0)
}

pub fn intersect_triangle(ray: &WatertightRay, p0: Vec3, p1: Vec3, p2: Vec3, t_max: f32) -> TriangleHit {
    let miss = TriangleHit { hit: false, t: 0.0, b1: 0.0, b2: 0.0 };
    let a = p0 - ray.origin;
    let b = p1 - ray.origin;
    let c = p2 - ray.origin;
    let (kx, ky, kz) = (ray.axes.x as usize, ray.axes.y as usize, ray.axes.z as usize);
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
    if (u == 0.0 && !owns_edge(Vec2::new(cx - bx, cy - by), back_facing))
        || (v == 0.0 && !owns_edge(Vec2::new(ax - cx, ay - cy), back_facing))
        || (w == 0.0 && !owns_edge(Vec2::new(bx - ax, by - ay), back_facing))
    {
        return miss;
    }
    let az = ray.shear.z * a[kz];
    let bz = ray.shear.z * b[kz];
    let cz = ray.shear.z * c[kz];
    let t_scaled = u * az + v * bz + w * cz;
    if det < 0.0 {
        if t_scaled >= 0.0 || t_scaled <= t_max * det {
            return miss;
        }
    } else if t_scaled <= 0.0 || t_scaled >= t_max * det {
        return miss;
    }
    let inv_det = 1.0 / det;
    TriangleHit { hit: true, t: t_scaled * inv_det, b1: v * inv_det, b2: w * inv_det }
}

/// Slab test, conservative by 1 + 2 gamma(3) (Ize 2013); entry distance or f32::MAX.
pub fn intersect_aabb(origin: Vec3, inverse_direction: Vec3, bounds_min: Vec3, bounds_max: Vec3, t_max: f32) -> f32 {
    let t0 = (bounds_min - origin) * inverse_direction;
    let t1 = (bounds_max - origin) * inverse_direction;
    let t_near3 = t0.min(t1);
    let t_far3 = t0.max(t1);
    let t_near = t_near3.x.max(t_near3.y).max(t_near3.z.max(0.0));
    let t_far = t_far3.x.min(t_far3.y).min(t_far3.z.min(t_max)) * (1.0 + 3.0 * f32::EPSILON); // 1 + 2 gamma(3), as the f32 just above it
    if t_near <= t_far { t_near } else { f32::MAX }
}

pub fn safe_inverse(d: Vec3) -> Vec3 {
    let tiny = 1e-30f32;
    let fix = |x: f32| if x.abs() < tiny { if x >= 0.0 { tiny } else { -tiny } } else { x };
    Vec3::ONE / Vec3::new(fix(d.x), fix(d.y), fix(d.z))
}

/// gamma(7) for f32.
pub const GAMMA_7: f32 = 4.172_326_9e-7;

/// pbrt-v4's error bound of a point interpolated from a triangle's vertices, with each vertex's
/// largest coordinate in every component.
pub fn interpolation_error(b: Vec3, p0: Vec3, p1: Vec3, p2: Vec3) -> Vec3 {
    let magnitude = b.x.abs() * p0.abs().max_element() + b.y.abs() * p1.abs().max_element() + b.z.abs() * p2.abs().max_element();
    Vec3::splat(GAMMA_7 * magnitude)
}

pub fn next_float_up(x: f32) -> f32 {
    let bits = x.to_bits();
    if bits == 0x7f80_0000 {
        return x;
    }
    if bits == 0x8000_0000 {
        return 0.0;
    }
    f32::from_bits(if x >= 0.0 { bits + 1 } else { bits - 1 })
}

pub fn next_float_down(x: f32) -> f32 {
    let bits = x.to_bits();
    if bits == 0xff80_0000 {
        return x;
    }
    if bits == 0 {
        return -0.0;
    }
    f32::from_bits(if x > 0.0 { bits - 1 } else { bits + 1 })
}

/// `shaders/lib/intersect.wgsl`'s OFFSET_SAFETY: error bounds the origin moves off the surface.
pub const OFFSET_SAFETY: f32 = 4.0;

/// pbrt-v4's OffsetRayOrigin: off the surface by the error bound projected on n (times
/// OFFSET_SAFETY), on w's side.
pub fn offset_ray_origin(p: Vec3, error: Vec3, n: Vec3, w: Vec3) -> Vec3 {
    let d = OFFSET_SAFETY * n.abs().dot(error);
    let mut offset = d * n;
    if w.dot(n) < 0.0 {
        offset = -offset;
    }
    let po = p + offset;
    let round = |x: f32, o: f32| if o > 0.0 { next_float_up(x) } else if o < 0.0 { next_float_down(x) } else { x };
    Vec3::new(round(po.x, offset.x), round(po.y, offset.y), round(po.z, offset.z))
}
