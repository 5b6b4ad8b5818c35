// glTF's alpha modes in the traversal: a ray passes through a MASK surface where its alpha is
// below the cutoff, and through a BLEND surface with probability 1 - alpha (stochastic
// transparency). Rust twin: src/cpu/alpha.rs.
#import "lib/scene.wgsl"
#import "lib/texture.wgsl"
#import "lib/rng.wgsl"

// Specialization: a scene of opaque surfaces compiles no alpha test.
override ALPHA: bool = false;

const ALPHA_MASK: u32 = 1u;

// Whether a ray from `origin` (its inverse direction given) that meets the triangle at
// barycentrics (b1, b2) stops there. An alpha-tested triangle's third vertex texel holds its
// material + 1 in w. BLEND decides by a hash of the ray and the triangle: each ray once per
// surface, the same on both devices.
fn stops_at(triangle: u32, b1: f32, b2: f32, origin: vec3f, inverse_direction: vec3f) -> bool {
    if !ALPHA {
        return true;
    }
    let flag = textureLoad(triangle_vertices, texel_coordinate(3u * triangle + 2u)).w;
    if flag == 0u {
        return true;
    }
    let material = load_material(flag - 1u);
    var alpha = material.alpha;
    if material.base_color_texture != NO_TEXTURE {
        let uvs = texture_uvs(material.base_color_texture, load_triangle_shading(triangle));
        alpha *= sample_texture(material.base_color_texture, interpolate_uvs(uvs, b1, b2)).w;
    }
    // One texel of the shading record, not all five: this runs at every candidate hit.
    let colors = load_triangle_colors(triangle);
    if colors != 0u {
        alpha *= interpolate_corners(colors, b1, b2).w;
    }
    if material.alpha_mode == ALPHA_MASK {
        return alpha >= material.alpha_cutoff;
    }
    let o = bitcast<vec3u>(origin);
    let d = bitcast<vec3u>(inverse_direction);
    let h = pcg4d(vec4u(o.x ^ d.y, o.y ^ d.z, o.z ^ d.x, triangle));
    return u32_to_unit_float(h.x) < alpha;
}
