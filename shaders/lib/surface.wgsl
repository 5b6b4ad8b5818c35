// What shading needs at a hit: position, normals facing the incoming ray, albedo, emission.
// Rust twin: src/cpu/surface.rs.
#import "lib/scene.wgsl"
#import "lib/texture.wgsl"

// Specialization: a scene without textures compiles no texture lookups.
override TEXTURES: bool = true;
#import "lib/intersect.wgsl"
#import "lib/motion.wgsl"
#import "lib/bsdf.wgsl"

struct Surface {
    position: vec3f,
    // Bound on the rounding error of `position` (for ray offsets).
    position_error: vec3f,
    // Geometric normal, flipped to the side the ray came from.
    geometric_normal: vec3f,
    // Interpolated shading normal on the same side as geometric_normal.
    shading_normal: vec3f,
    // Twice the triangle's area times the unflipped unit normal: cross(p1 - p0, p2 - p0).
    area: f32,
    front_face: bool,
    // The material there (its base colour textured).
    bsdf: Bsdf,
    // Radiance emitted toward the ray (zero from the back of a single-sided emitter).
    emission: vec3f,
    light: u32,
}

// The position is interpolated from the vertices rather than origin + t * direction: it lies on
// the triangle to within rounding of its own coordinates, whatever the ray's length. `time`
// places a moving triangle.
fn surface_at(triangle: u32, b1: f32, b2: f32, direction: vec3f, time: f32) -> Surface {
    let corners = triangle_positions(triangle, time);
    let p0 = corners.v0;
    let p1 = corners.v1;
    let p2 = corners.v2;
    let attributes = load_triangle_shading(triangle);
    let normals = triangle_normals(triangle, time, TriangleCorners(attributes.normal0, attributes.normal1, attributes.normal2));
    let material = load_material(attributes.material);
    let b0 = 1.0 - b1 - b2;
    var s: Surface;
    s.position = b0 * p0 + b1 * p1 + b2 * p2;
    s.position_error = interpolation_error(vec3f(b0, b1, b2), p0, p1, p2);
    let c = cross(p1 - p0, p2 - p0);
    s.area = 0.5 * length(c);
    let n = normalize(c);
    s.front_face = dot(n, direction) < 0.0;
    let side = select(-1.0, 1.0, s.front_face);
    s.geometric_normal = side * n;
    var ns = side * normalize(b0 * normals.v0 + b1 * normals.v1 + b2 * normals.v2);
    // A shading normal that faces away from the viewer (or is not finite) would let light through:
    // fall back to the geometric normal.
    if !(dot(ns, -direction) > 0.0) {
        ns = s.geometric_normal;
    }
    s.shading_normal = ns;
    s.bsdf = Bsdf(material.base_color, material.metallic, material.roughness, material.specular);
    if TEXTURES {
        let uv = b0 * attributes.uv0 + b1 * attributes.uv1 + b2 * attributes.uv2;
        if material.base_color_texture != NO_TEXTURE {
            s.bsdf.base_color *= sample_texture(material.base_color_texture, uv).xyz;
        }
        if material.metallic_roughness_texture != NO_TEXTURE {
            let t = sample_texture(material.metallic_roughness_texture, uv);
            s.bsdf.metallic *= t.z;
            s.bsdf.roughness *= t.y;
        }
    }
    let emits = s.front_face || material.double_sided != 0u;
    s.emission = select(vec3f(0.0), material.emission, emits);
    s.light = attributes.light;
    return s;
}
