//! Twin of `shaders/lib/texture.wgsl`: bilinear lookup with glTF's wrap modes.

use crate::gpu::layouts::{TextureInfo, WRAP_CLAMP, WRAP_MIRROR};
use crate::render::scene_data::SceneData;
use glam::{Vec2, Vec3, Vec4};

pub fn wrap_texel_index(i: i32, n: i32, mode: u32) -> i32 {
    if mode == WRAP_CLAMP {
        return i.clamp(0, n - 1);
    }
    if mode == WRAP_MIRROR {
        let period = 2 * n;
        let m = ((i % period) + period) % period;
        return if m >= n { period - 1 - m } else { m };
    }
    ((i % n) + n) % n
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

fn texel_at(scene: &SceneData, info: &TextureInfo, x: i32, y: i32) -> Vec4 {
    let ix = wrap_texel_index(x, info.width as i32, info.wrap & 0xff);
    let iy = wrap_texel_index(y, info.height as i32, info.wrap >> 8);
    Vec4::from(scene.texels[(info.offset + iy as u32 * info.width + ix as u32) as usize])
}

pub fn sample_texture(scene: &SceneData, texture: u32, uv: Vec2) -> Vec4 {
    let info = &scene.textures[texture as usize];
    let st = uv.extend(1.0);
    let u = reduce_texture_coordinate(Vec3::from(info.transform_u).dot(st), info.wrap & 0xff);
    let v = reduce_texture_coordinate(Vec3::from(info.transform_v).dot(st), info.wrap >> 8);
    let x = u * info.width as f32 - 0.5;
    let y = v * info.height as f32 - 0.5;
    let (x0, y0) = (x.floor(), y.floor());
    let (fx, fy) = (x - x0, y - y0);
    let (ix, iy) = (x0 as i32, y0 as i32);
    let top = texel_at(scene, info, ix, iy).lerp(texel_at(scene, info, ix + 1, iy), fx);
    let bottom = texel_at(scene, info, ix, iy + 1).lerp(texel_at(scene, info, ix + 1, iy + 1), fx);
    top.lerp(bottom, fy)
}
