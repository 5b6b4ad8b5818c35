//! Twin of `shaders/lib/texture.wgsl`: bilinear and trilinear lookups with glTF's wrap modes.

use crate::device_data::layouts::{TextureInfo, WRAP_CLAMP, WRAP_MIRROR};
use crate::device_data::scene_data::SceneData;
use glam::{Vec2, Vec3, Vec4};

pub fn wrap_texel_index(i: i32, n: i32, mode: u32) -> i32 {
    if mode == WRAP_CLAMP {
        return i.clamp(0, n - 1);
    }
    if mode == WRAP_MIRROR {
        let m = i.rem_euclid(2 * n);
        return if m >= n { 2 * n - 1 - m } else { m };
    }
    i.rem_euclid(n)
}

pub fn reduce_texture_coordinate(x: f32, mode: u32) -> f32 {
    if mode == WRAP_CLAMP {
        return x.clamp(-1.0, 2.0);
    }
    if mode == WRAP_MIRROR {
        return x - 2.0 * (0.5 * x).floor();
    }
    x - x.floor()
}

fn texture_level(info: &TextureInfo, level: u32) -> TextureInfo {
    let mut l = *info;
    for _ in 0..level {
        l.offset += l.width * l.height;
        l.width = (l.width / 2).max(1);
        l.height = (l.height / 2).max(1);
    }
    l
}

fn texel_at(scene: &SceneData, info: &TextureInfo, x: i32, y: i32) -> Vec4 {
    let ix = wrap_texel_index(x, info.width as i32, info.wrap & 0xff);
    let iy = wrap_texel_index(y, info.height as i32, info.wrap >> 8);
    Vec4::from(scene.scene.texels[(info.offset + iy as u32 * info.width + ix as u32) as usize])
}

fn bilinear(scene: &SceneData, info: &TextureInfo, u: f32, v: f32) -> Vec4 {
    let x = u * info.width as f32 - 0.5;
    let y = v * info.height as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (ix, iy) = (x0 as i32, y0 as i32);
    let top = texel_at(scene, info, ix, iy).lerp(texel_at(scene, info, ix + 1, iy), fx);
    let bottom = texel_at(scene, info, ix, iy + 1).lerp(texel_at(scene, info, ix + 1, iy + 1), fx);
    top.lerp(bottom, fy)
}

pub fn sample_texture(scene: &SceneData, texture: u32, uv: Vec2) -> Vec4 {
    sample_texture_footprint(scene, texture, uv, 0.0)
}

pub fn sample_texture_footprint(scene: &SceneData, texture: u32, uv: Vec2, uv_footprint: f32) -> Vec4 {
    let info = &scene.scene.textures[texture as usize];
    let st = uv.extend(1.0);
    let u = reduce_texture_coordinate(Vec3::from(info.transform_u).dot(st), info.wrap & 0xff);
    let v = reduce_texture_coordinate(Vec3::from(info.transform_v).dot(st), info.wrap >> 8);
    let scale = (info.transform_u[0] * info.transform_v[1] - info.transform_u[1] * info.transform_v[0]).abs();
    let texels = uv_footprint * (scale * info.width as f32 * info.height as f32).sqrt();
    #[allow(clippy::neg_cmp_op_on_partial_ord)] // NaN takes the finest level too
    if !(texels > 1.0) {
        return bilinear(scene, info, u, v);
    }
    let lod = texels.log2().min((info.levels - 1) as f32);
    let level = lod as u32;
    let fine = bilinear(scene, &texture_level(info, level), u, v);
    if level + 1 >= info.levels {
        return fine;
    }
    fine.lerp(bilinear(scene, &texture_level(info, level + 1), u, v), lod - level as f32)
}
