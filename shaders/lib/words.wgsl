// Word textures: read-only storage textures of raw 32-bit words, four to a texel (src/gpu/mod.rs,
// word_texture). Element i is texel (i % 4096, i / 4096).

const TEXELS_PER_ROW_LOG2: u32 = 12u;

fn texel_coordinate(i: u32) -> vec2u {
    return vec2u(i & ((1u << TEXELS_PER_ROW_LOG2) - 1u), i >> TEXELS_PER_ROW_LOG2);
}
