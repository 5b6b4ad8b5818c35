// The scene as the GPU sees it: bind group 0, read-only, built once on the host
// (src/device_data/scene_data.rs; struct mirrors in src/device_data/layouts.rs). Rust twin of the functions
// that compute: src/cpu/scene.rs (the storage accessors have none: the CPU indexes the arrays).

#import "lib/words.wgsl"

// scene.projection (device_data::layouts): rays from camera_position (lib/camera.wgsl), or
// parallel ones from the plane through it.
const PROJECTION_PERSPECTIVE: u32 = 0u;
const PROJECTION_ORTHOGRAPHIC: u32 = 1u;

struct SceneParams {
    camera_position: vec3f,
    light_count: u32,
    camera_forward: vec3f,
    triangle_count: u32,
    camera_horizontal: vec3f,
    lens_radius: f32,
    camera_vertical: vec3f,
    focus_distance: f32,
    environment: vec3f,
    scene_radius: f32,
    camera_right: vec3f,
    filter_table: u32,
    camera_up: vec3f,
    light_selection: u32,
    environment_texture: u32,
    environment_light: u32,
    environment_table: u32,
    // MATERIAL_ENERGY_PRESERVING or MATERIAL_GLTF_SPEC (lib/bsdf.wgsl).
    material_model: u32,
    // Each kind of triangle's tree (lib/bvh.wgsl), NO_NODE if none.
    tree_roots: vec4u,
    // Where the GGX albedo table starts in the distribution tables (lib/bsdf.wgsl).
    albedo_table: u32,
    // PROJECTION_PERSPECTIVE or PROJECTION_ORTHOGRAPHIC (lib/camera.wgsl).
    projection: u32,
    pad1: u32,
    pad2: u32,
}

// Four of a node's children in the eight-wide tree (lib/bvh.wgsl; a node is two quads): their
// boxes, axis by axis, and what each child is.
struct ChildQuad {
    min_x: vec4f,
    max_x: vec4f,
    min_y: vec4f,
    max_y: vec4f,
    min_z: vec4f,
    max_z: vec4f,
    children: vec4u,
}

struct TriangleShading {
    normal0: vec3f,
    material: u32,
    normal1: vec3f,
    light: u32,
    normal2: vec3f,
    // Where the file's tangents for the triangle start in this texture (three texels), 0 if none.
    tangents: u32,
    uv0: vec2f,
    uv1: vec2f,
    uv2: vec2f,
    // Where its three vertex colours (linear RGBA) start there, 0 if none.
    colors: u32,
    // Where its second set of texture coordinates (TEXCOORD_1, in xy) starts there, 0 if none.
    second_uvs: u32,
}

struct Material {
    base_color: vec3f,
    base_color_texture: u32,
    emission: vec3f,
    double_sided: u32,
    metallic: f32,
    roughness: f32,
    specular: f32,
    metallic_roughness_texture: u32,
    normal_texture: u32,
    normal_scale: f32,
    emissive_texture: u32,
    alpha_mode: u32,
    alpha: f32,
    alpha_cutoff: f32,
    f0: f32,
    transmission: f32,
    transmission_texture: u32,
    // KHR_materials_volume: a solid dielectric's index of refraction; 0 for a thin wall.
    volume_ior: f32,
    // KHR_materials_specular's specularTexture: its alpha scales `specular`.
    specular_texture: u32,
    // KHR_materials_clearcoat's factor (0: none).
    clearcoat: f32,
    // The solid's absorption coefficient per unit length (zero: clear, or a thin wall).
    absorption: vec3f,
    clearcoat_roughness: f32,
    // KHR_materials_specular's colour on f0, and its texture.
    specular_color: vec3f,
    specular_color_texture: u32,
    // KHR_materials_clearcoat's textures: the factor in R, the roughness in G.
    clearcoat_texture: u32,
    clearcoat_roughness_texture: u32,
}

struct Light {
    position: vec3f,
    kind: u32,
    intensity: vec3f,
    triangle: u32,
    direction: vec3f,
    cos_outer: f32,
    cos_inner: f32,
    two_sided: u32,
    // A triangle light's emissive texture.
    emissive_texture: u32,
}

struct TextureInfo {
    offset: u32,
    width: u32,
    height: u32,
    wrap: u32,
    // KHR_texture_transform, row by row: (u', v') = (dot(transform_u, (u, v, 1)), ...).
    transform_u: vec3f,
    // Mip levels stored from `offset` on, level 0 first, each half the size of the one before.
    levels: u32,
    transform_v: vec3f,
    // The triangle's coordinate set it reads: 0 (TEXCOORD_0) or 1 (TEXCOORD_1).
    uv_set: u32,
}

const NO_LIGHT: u32 = 0xffffffffu;
const NO_TEXTURE: u32 = 0xffffffffu;
const NO_NODE: u32 = 0xffffffffu;

@group(0) @binding(0) var<uniform> scene: SceneParams;
// What traversal and shading read at every step lives in read-only storage textures, as raw
// 32-bit words: lavapipe loads a texel for eight lanes as one gather, where it loads storage
// buffers word by word and lane by lane (docs/perf.md), and reads storage textures at their one
// level, without the mip arithmetic of a sampled texture's textureLoad (lib/words.wgsl).
// Fourteen texels per node: its two ChildQuads, their members in order.
@group(0) @binding(1) var bvh_nodes: texture_storage_2d<rgba32uint, read>;
// Three texels per triangle, one per vertex (xyz), in BVH order; then the keys of moving
// triangles (lib/motion.wgsl).
@group(0) @binding(2) var triangle_vertices: texture_storage_2d<rgba32uint, read>;
// Five texels per triangle (TriangleShading), five per material (Material).
@group(0) @binding(3) var triangle_shading: texture_storage_2d<rgba32uint, read>;
@group(0) @binding(4) var materials: texture_storage_2d<rgba32uint, read>;
// Four texels per light (Light).
@group(0) @binding(5) var lights: texture_storage_2d<rgba32uint, read>;
// Binding 6: the distribution tables (the light CDF first), declared in lib/distribution.wgsl.
// Three texels per texture (TextureInfo); its texels (linear RGBA, f32), every texture's levels
// back to back (lib/texture.wgsl).
@group(0) @binding(7) var textures: texture_storage_2d<rgba32uint, read>;
@group(0) @binding(8) var texels: texture_storage_2d<rgba32uint, read>;

fn load_texture_info(texture: u32) -> TextureInfo {
    let a = textureLoad(textures, texel_coordinate(3u * texture));
    let b = textureLoad(textures, texel_coordinate(3u * texture + 1u));
    let c = textureLoad(textures, texel_coordinate(3u * texture + 2u));
    return TextureInfo(a.x, a.y, a.z, a.w, bitcast<vec3f>(b.xyz), b.w, bitcast<vec3f>(c.xyz), c.w);
}

fn load_texel(i: u32) -> vec4f {
    return bitcast<vec4f>(textureLoad(texels, texel_coordinate(i)));
}

// Quad `half` (0 or 1) of node `node`.
fn load_child_quad(node: u32, half: u32) -> ChildQuad {
    let base = 14u * node + 7u * half;
    return ChildQuad(
        bitcast<vec4f>(textureLoad(bvh_nodes, texel_coordinate(base))),
        bitcast<vec4f>(textureLoad(bvh_nodes, texel_coordinate(base + 1u))),
        bitcast<vec4f>(textureLoad(bvh_nodes, texel_coordinate(base + 2u))),
        bitcast<vec4f>(textureLoad(bvh_nodes, texel_coordinate(base + 3u))),
        bitcast<vec4f>(textureLoad(bvh_nodes, texel_coordinate(base + 4u))),
        bitcast<vec4f>(textureLoad(bvh_nodes, texel_coordinate(base + 5u))),
        textureLoad(bvh_nodes, texel_coordinate(base + 6u)),
    );
}

fn load_triangle_shading(triangle: u32) -> TriangleShading {
    let base = 5u * triangle;
    let a = textureLoad(triangle_shading, texel_coordinate(base));
    let b = textureLoad(triangle_shading, texel_coordinate(base + 1u));
    let c = textureLoad(triangle_shading, texel_coordinate(base + 2u));
    let d = bitcast<vec4f>(textureLoad(triangle_shading, texel_coordinate(base + 3u)));
    let e = textureLoad(triangle_shading, texel_coordinate(base + 4u));
    return TriangleShading(bitcast<vec3f>(a.xyz), a.w, bitcast<vec3f>(b.xyz), b.w, bitcast<vec3f>(c.xyz), c.w, d.xy, d.zw,
                           bitcast<vec2f>(e.xy), e.z, e.w);
}

// `load_triangle_shading(triangle).colors` alone.
fn load_triangle_colors(triangle: u32) -> u32 {
    return textureLoad(triangle_shading, texel_coordinate(5u * triangle + 4u)).z;
}

// A per-corner attribute (tangents, colours) starting at shading texel `first`, interpolated at
// barycentrics (b1, b2).
fn interpolate_corners(first: u32, b1: f32, b2: f32) -> vec4f {
    return (1.0 - b1 - b2) * load_corner(first) + b1 * load_corner(first + 1u) + b2 * load_corner(first + 2u);
}

fn load_corner(texel: u32) -> vec4f {
    return bitcast<vec4f>(textureLoad(triangle_shading, texel_coordinate(texel)));
}

// A triangle's texture coordinates at its corners in the set `texture` reads: TEXCOORD_0 from
// its shading record, TEXCOORD_1 from its corner attributes (zero where it has none).
struct TriangleUvs {
    c0: vec2f,
    c1: vec2f,
    c2: vec2f,
}

fn texture_uvs(texture: u32, a: TriangleShading) -> TriangleUvs {
    if load_texture_info(texture).uv_set == 0u {
        return TriangleUvs(a.uv0, a.uv1, a.uv2);
    }
    if a.second_uvs == 0u {
        return TriangleUvs(vec2f(0.0), vec2f(0.0), vec2f(0.0));
    }
    return TriangleUvs(load_corner(a.second_uvs).xy, load_corner(a.second_uvs + 1u).xy, load_corner(a.second_uvs + 2u).xy);
}

fn interpolate_uvs(uvs: TriangleUvs, b1: f32, b2: f32) -> vec2f {
    return (1.0 - b1 - b2) * uvs.c0 + b1 * uvs.c1 + b2 * uvs.c2;
}

fn load_material(material: u32) -> Material {
    let a = textureLoad(materials, texel_coordinate(9u * material));
    let b = textureLoad(materials, texel_coordinate(9u * material + 1u));
    let c = textureLoad(materials, texel_coordinate(9u * material + 2u));
    let d = textureLoad(materials, texel_coordinate(9u * material + 3u));
    let e = textureLoad(materials, texel_coordinate(9u * material + 4u));
    let f = textureLoad(materials, texel_coordinate(9u * material + 5u));
    let g = textureLoad(materials, texel_coordinate(9u * material + 6u));
    let h = textureLoad(materials, texel_coordinate(9u * material + 7u));
    let i = textureLoad(materials, texel_coordinate(9u * material + 8u));
    let factors = bitcast<vec3f>(c.xyz);
    return Material(bitcast<vec3f>(a.xyz), a.w, bitcast<vec3f>(b.xyz), b.w, factors.x, factors.y, factors.z, c.w,
                    d.x, bitcast<f32>(d.y), d.z, d.w, bitcast<f32>(e.x), bitcast<f32>(e.y), bitcast<f32>(e.z),
                    bitcast<f32>(e.w), f.x, bitcast<f32>(f.y), f.z, bitcast<f32>(f.w), bitcast<vec3f>(g.xyz), bitcast<f32>(g.w),
                    bitcast<vec3f>(h.xyz), h.w, i.x, i.y);
}

fn load_light(light: u32) -> Light {
    let a = textureLoad(lights, texel_coordinate(4u * light));
    let b = textureLoad(lights, texel_coordinate(4u * light + 1u));
    let c = textureLoad(lights, texel_coordinate(4u * light + 2u));
    let d = textureLoad(lights, texel_coordinate(4u * light + 3u));
    return Light(bitcast<vec3f>(a.xyz), a.w, bitcast<vec3f>(b.xyz), b.w, bitcast<vec3f>(c.xyz), bitcast<f32>(c.w), bitcast<f32>(d.x), d.y, d.z);
}
