// Bilinear texture lookup with glTF's wrap modes; texels are linear RGBA, row 0 at v = 0.
// Rust twin: src/cpu/texture.rs.
#import "lib/scene.wgsl"

// Specialization: a scene without textures compiles no texture lookups.
override TEXTURES: bool = true;

const WRAP_REPEAT: u32 = 0u;
const WRAP_CLAMP: u32 = 1u;
const WRAP_MIRROR: u32 = 2u;

fn wrap_texel_index(i: i32, n: i32, mode: u32) -> i32 {
    if mode == WRAP_CLAMP {
        return clamp(i, 0, n - 1);
    }
    if mode == WRAP_MIRROR {
        let period = 2 * n;
        let m = ((i % period) + period) % period;
        return select(m, period - 1 - m, m >= n);
    }
    return ((i % n) + n) % n;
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

fn texel_at(info: TextureInfo, x: i32, y: i32) -> vec4f {
    let w = i32(info.width);
    let h = i32(info.height);
    let ix = wrap_texel_index(x, w, info.wrap & 0xffu);
    let iy = wrap_texel_index(y, h, info.wrap >> 8u);
    return texels[info.offset + u32(iy) * info.width + u32(ix)];
}

fn sample_texture(texture: u32, uv: vec2f) -> vec4f {
    let info = textures[texture];
    let st = vec3f(uv, 1.0);
    let u = reduce_texture_coordinate(dot(info.transform_u, st), info.wrap & 0xffu);
    let v = reduce_texture_coordinate(dot(info.transform_v, st), info.wrap >> 8u);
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
