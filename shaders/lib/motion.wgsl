// Moving triangles: corners and normals keyed at evenly spaced instants of the shutter interval,
// linear between keys. Rust twin: src/cpu/motion.rs; the keys are laid out by
// src/device_data/scene_data.rs.
#import "lib/scene.wgsl"

// Specialization: a scene where nothing moves compiles no motion code and reads no time.
override MOTION: bool = false;

// A moving triangle's first vertex texel holds in w the texel where its keys start, its second
// how many segments they span. Each key is six texels (three corners, three shading normals);
// they follow the vertex texels of all triangles.
const TEXELS_PER_KEY: u32 = 6u;

struct TriangleCorners {
    v0: vec3f,
    v1: vec3f,
    v2: vec3f,
}

struct MotionKey {
    // The key at or before the time; the next one follows TEXELS_PER_KEY texels later.
    texel: u32,
    // Where the time lies between the two, in [0, 1].
    fraction: f32,
}

// `time` in [0, 1) across the shutter.
fn motion_key(first_key: u32, segments: u32, time: f32) -> MotionKey {
    let x = time * f32(segments);
    let k = min(u32(x), segments - 1u);
    return MotionKey(first_key + TEXELS_PER_KEY * k, x - f32(k));
}

// Entry i of a key, interpolated between the key and the next.
fn keyed_vector(key: MotionKey, i: u32) -> vec3f {
    let a = bitcast<vec3f>(textureLoad(triangle_vertices, texel_coordinate(key.texel + i)).xyz);
    let b = bitcast<vec3f>(textureLoad(triangle_vertices, texel_coordinate(key.texel + TEXELS_PER_KEY + i)).xyz);
    return (1.0 - key.fraction) * a + key.fraction * b;
}

// The key at or before `time` of a moving triangle.
fn triangle_key(triangle: u32, time: f32) -> MotionKey {
    let first_key = textureLoad(triangle_vertices, texel_coordinate(3u * triangle)).w;
    let segments = textureLoad(triangle_vertices, texel_coordinate(3u * triangle + 1u)).w;
    return motion_key(first_key, segments, time);
}

fn is_moving(triangle: u32) -> bool {
    return MOTION && textureLoad(triangle_vertices, texel_coordinate(3u * triangle)).w != 0u;
}

fn still_positions(triangle: u32) -> TriangleCorners {
    let a = textureLoad(triangle_vertices, texel_coordinate(3u * triangle));
    let b = textureLoad(triangle_vertices, texel_coordinate(3u * triangle + 1u));
    let c = textureLoad(triangle_vertices, texel_coordinate(3u * triangle + 2u));
    return TriangleCorners(bitcast<vec3f>(a.xyz), bitcast<vec3f>(b.xyz), bitcast<vec3f>(c.xyz));
}

// A moving triangle's corners at `time`.
fn moving_positions(triangle: u32, time: f32) -> TriangleCorners {
    let key = triangle_key(triangle, time);
    return TriangleCorners(keyed_vector(key, 0u), keyed_vector(key, 1u), keyed_vector(key, 2u));
}

// Any triangle's corners at `time`.
fn triangle_positions(triangle: u32, time: f32) -> TriangleCorners {
    if is_moving(triangle) {
        return moving_positions(triangle, time);
    }
    return still_positions(triangle);
}

// The triangle's shading normals at `time`; `normals` are those it has if it stays put.
fn triangle_normals(triangle: u32, time: f32, normals: TriangleCorners) -> TriangleCorners {
    if !is_moving(triangle) {
        return normals;
    }
    let key = triangle_key(triangle, time);
    return TriangleCorners(keyed_vector(key, 3u), keyed_vector(key, 4u), keyed_vector(key, 5u));
}
