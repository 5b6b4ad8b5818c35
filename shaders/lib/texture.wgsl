// Bilinear texture lookup with glTF's wrap modes; texels are linear RGBA, row 0 at v = 0.
// Rust twin: src/cpu/texture.rs.
#import "lib/scene.wgsl"

// Specialization: a scene without textures compiles no texture lookups.
override TEXTURES: bool = true;

const WRAP_REPEAT: u32 = 0u;
const WRAP_CLAMP: u32 = 1u;
const WRAP_MIRROR: u32 = 2u;

// i mod n in [0, n), for |i| < 2^23 and n > 0, by float division, which lavapipe runs eight
// lanes at a time, where it divides integers lane by lane (docs/perf.md). i and n are exact
// floats; the floored quotient is exact where the division is correctly rounded, and a division
// that is not (WGSL allows 2.5 ulp) leaves it at most one off, which the selects correct.
fn euclidean_remainder(i: i32, n: i32) -> i32 {
    let m = i - n * i32(floor(f32(i) / f32(n)));
    return select(select(m, m - n, m >= n), m + n, m < 0);
}

fn wrap_texel_index(i: i32, n: i32, mode: u32) -> i32 {
    if mode == WRAP_CLAMP {
        return clamp(i, 0, n - 1);
    }
    if mode == WRAP_MIRROR {
        let m = euclidean_remainder(i, 2 * n);
        return select(m, 2 * n - 1 - m, m >= n);
    }
    return euclidean_remainder(i, n);
}

// Texture coordinates far outside [0, 1] would overflow the integer texel index: reduce them to
// one period of the wrap mode first (two for mirroring), which leaves the lookup unchanged.
fn reduce_texture_coordinate(x: f32, mode: u32) -> f32 {
    if mode == WRAP_CLAMP {
        return clamp(x, -1.0, 2.0);
    }
    if mode == WRAP_MIRROR {
        return x - 2.0 * floor(0.5 * x);
    }
    return x - floor(x);
}

// The texture's level as a texture of its own: its place in `texels` and its size.
fn texture_level(info: TextureInfo, level: u32) -> TextureInfo {
    var l = info;
    for (var k = 0u; k < level; k++) {
        l.offset += l.width * l.height;
        l.width = max(1u, l.width / 2u);
        l.height = max(1u, l.height / 2u);
    }
    return l;
}

fn texel_at(info: TextureInfo, x: i32, y: i32) -> vec4f {
    let w = i32(info.width);
    let h = i32(info.height);
    let ix = wrap_texel_index(x, w, info.wrap & 0xffu);
    let iy = wrap_texel_index(y, h, info.wrap >> 8u);
    return load_texel(info.offset + u32(iy) * info.width + u32(ix));
}

fn bilinear(info: TextureInfo, u: f32, v: f32) -> vec4f {
    let x = u * f32(info.width) - 0.5;
    let y = v * f32(info.height) - 0.5;
    let x0 = floor(x);
    let y0 = floor(y);
    let fx = x - x0;
    let fy = y - y0;
    let ix = i32(x0);
    let iy = i32(y0);
    let top = mix(texel_at(info, ix, iy), texel_at(info, ix + 1, iy), fx);
    let bottom = mix(texel_at(info, ix, iy + 1), texel_at(info, ix + 1, iy + 1), fx);
    return mix(top, bottom, fy);
}

// The texture's finest level, bilinear: for data that must not be averaged (normals, alpha
// tested against a cutoff) and for emission, which light sampling reads at points no camera
// footprint reaches.
fn sample_texture(texture: u32, uv: vec2f) -> vec4f {
    return sample_texture_footprint(texture, uv, 0.0);
}

// Trilinear lookup over a footprint `uv_footprint` wide in texture coordinates (before the
// texture's transform): the mip level whose texels are that wide (Akenine-Moeller et al.,
// "Texture Level of Detail Strategies for Real-Time Ray Tracing", Ray Tracing Gems 2019, eq. 20
// with the texel-to-coordinate scale of this texture), blending the two levels about it.
fn sample_texture_footprint(texture: u32, uv: vec2f, uv_footprint: f32) -> vec4f {
    let info = load_texture_info(texture);
    let st = vec3f(uv, 1.0);
    let u = reduce_texture_coordinate(dot(info.transform_u, st), info.wrap & 0xffu);
    let v = reduce_texture_coordinate(dot(info.transform_v, st), info.wrap >> 8u);
    let scale = abs(info.transform_u.x * info.transform_v.y - info.transform_u.y * info.transform_v.x);
    let texels = uv_footprint * sqrt(scale * f32(info.width) * f32(info.height));
    // Below one texel (or no footprint at all) the finest level; NaN takes it too.
    if !(texels > 1.0) {
        return bilinear(info, u, v);
    }
    let lod = min(log2(texels), f32(info.levels - 1u));
    let level = u32(lod);
    let fine = bilinear(texture_level(info, level), u, v);
    if level + 1u >= info.levels {
        return fine;
    }
    return mix(fine, bilinear(texture_level(info, level + 1u), u, v), lod - f32(level));
}
