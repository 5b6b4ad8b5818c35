//! glTF textures: the input is an image's bytes, embedded in a GLB (a bufferView whose mimeType
//! is PNG or JPEG, by the input's magic bytes, else by its length) as one triangle's base colour
//! texture, then imported and built as a render reads it. Anything may be an error; nothing may panic or exhaust memory.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use strata::device_data::scene_data::SceneData;

fuzz_target!(|data: &[u8]| {
    let jpeg = data.starts_with(&[0xFF, 0xD8]) || (!data.starts_with(b"\x89PNG") && data.len() % 2 == 1);
    let mime = if jpeg { "image/jpeg" } else { "image/png" };
    if let Ok(loaded) = strata::scene::gltf::load_slice(&glb(data, mime), Path::new("fuzz/input.glb"), None, None) {
        let _ = SceneData::new(&loaded.scene, 8, 8);
    }
});

/// A GLB holding one textured triangle whose texture is `image`.
fn glb(image: &[u8], mime: &str) -> Vec<u8> {
    let mut bin: Vec<u8> = Vec::new();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        bin.extend(v.iter().flat_map(|x| x.to_le_bytes()));
    }
    for uv in [[0.0f32, 0.0], [1.0, 0.0], [0.0, 1.0]] {
        bin.extend(uv.iter().flat_map(|x| x.to_le_bytes()));
    }
    bin.extend_from_slice(image);
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0,"TEXCOORD_0":1}},"material":0}}]}}],
"materials":[{{"pbrMetallicRoughness":{{"baseColorTexture":{{"index":0}}}}}}],
"textures":[{{"source":0}}],"images":[{{"bufferView":2,"mimeType":"{mime}"}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[1,1,0]}},
{{"bufferView":1,"componentType":5126,"count":3,"type":"VEC2"}}],
"bufferViews":[{{"buffer":0,"byteOffset":0,"byteLength":36}},{{"buffer":0,"byteOffset":36,"byteLength":24}},
{{"buffer":0,"byteOffset":60,"byteLength":{}}}],"buffers":[{{"byteLength":{}}}]}}"#,
        image.len(),
        bin.len()
    );
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::with_capacity(total);
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}
