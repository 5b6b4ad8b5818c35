// What shading needs at a hit: position, normals facing the incoming ray (normal-mapped), the
// material (textured), emission.
// Rust twin: src/cpu/surface.rs.
#import "lib/scene.wgsl"
#import "lib/texture.wgsl"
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
    // The triangle's area.
    area: f32,
    front_face: bool,
    // The material there (its base colour textured).
    bsdf: Bsdf,
    // Radiance emitted toward the ray (zero from the back of a single-sided emitter).
    emission: vec3f,
    light: u32,
    // Where the ray leaves a solid (a back face): its absorption coefficient, which the segment
    // that reached here crossed; zero elsewhere.
    absorption: vec3f,
}

// A tangent-space normal (x along the tangent, y along the bitangent, z along n) in world
// space, for triangles the file gives no tangents for. The frame is the triangle's own, from how
// its texture coordinates run across it (the tangent along +u), made orthonormal about the
// interpolated normal n. Where the coordinates are degenerate, n is kept.
fn apply_normal_map(n: vec3f, p: TriangleCorners, uvs: TriangleUvs, local: vec3f) -> vec3f {
    let dp1 = p.v1 - p.v0;
    let dp2 = p.v2 - p.v0;
    let duv1 = uvs.c1 - uvs.c0;
    let duv2 = uvs.c2 - uvs.c0;
    let r = duv1.x * duv2.y - duv1.y * duv2.x;
    let tangent = dp1 * duv2.y - dp2 * duv1.y;
    let bitangent = dp2 * duv1.x - dp1 * duv2.x;
    let t = tangent - n * dot(n, tangent);
    if r == 0.0 || !(dot(t, t) > 0.0) {
        return n;
    }
    let tu = normalize(t) * sign(r);
    // glTF's texture coordinates run down the image (v = 0 at the top) and a normal map's +y
    // points up it, along -dp/dv: the bitangent is n x t unless the coordinates are mirrored.
    let b = cross(n, tu) * select(1.0, -1.0, dot(cross(n, tu), bitangent) * sign(r) > 0.0);
    let mapped = normalize(local.x * tu + local.y * b + local.z * n);
    if !(dot(mapped, mapped) > 0.0) {
        return n;
    }
    return mapped;
}

// The same with the file's tangent (interpolated; w the bitangent's sign, glTF's b = w n x t).
fn apply_normal_map_with_tangent(n: vec3f, tangent: vec4f, local: vec3f) -> vec3f {
    let t = tangent.xyz - n * dot(n, tangent.xyz);
    if !(dot(t, t) > 0.0) {
        return n;
    }
    let tu = normalize(t);
    let b = cross(n, tu) * select(-1.0, 1.0, tangent.w >= 0.0);
    let mapped = normalize(local.x * tu + local.y * b + local.z * n);
    if !(dot(mapped, mapped) > 0.0) {
        return n;
    }
    return mapped;
}

// How wide the footprint of a sample is at p on a triangle of normal n: a cone of `spread` from
// the camera, as pbrt-v4 approximates the footprint of every ray by the camera's
// (Camera::Approximate_dp_dxy), stretched by the incidence. An orthographic camera's footprint
// is `spread` wide at any distance (world units: its rays are parallel).
fn footprint_width(p: vec3f, n: vec3f, direction: vec3f, spread: f32) -> f32 {
    var distance = length(p - scene.camera_position);
    if scene.projection == PROJECTION_ORTHOGRAPHIC {
        distance = 1.0;
    }
    return spread * distance / max(abs(dot(n, direction)), 1e-6);
}

// A texture's value at barycentrics (b1, b2) of a triangle of twice the area `double_area`, in the
// coordinates of the set it reads: trilinear over a footprint `width` wide (0: its finest
// level), which the triangle's texture-to-world density scales into those coordinates
// (Akenine-Moeller et al. 2019).
fn surface_texture(texture: u32, a: TriangleShading, b1: f32, b2: f32, width: f32, double_area: f32) -> vec4f {
    let uvs = texture_uvs(texture, a);
    var footprint = 0.0;
    if width > 0.0 {
        let e1 = uvs.c1 - uvs.c0;
        let e2 = uvs.c2 - uvs.c0;
        footprint = width * sqrt(abs(e1.x * e2.y - e1.y * e2.x) / double_area);
    }
    return sample_texture_footprint(texture, interpolate_uvs(uvs, b1, b2), footprint);
}

// The position is interpolated from the vertices rather than origin + t * direction: it lies on
// the triangle to within rounding of its own coordinates, whatever the ray's length. `time`
// places a moving triangle. `footprint_spread` (radians; 0: none) widens with the distance from
// the camera into the footprint that selects the colour and factor textures' mip levels.
fn surface_at(triangle: u32, b1: f32, b2: f32, direction: vec3f, time: f32, footprint_spread: f32) -> Surface {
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
    var interpolated = normalize(b0 * normals.v0 + b1 * normals.v1 + b2 * normals.v2);
    // A solid's index ratio: into it through its front faces (glTF's outward normals), out of it
    // through its back faces.
    let eta = select(1.0 / material.volume_ior, material.volume_ior, s.front_face);
    // KHR_materials_specular's colour tints f0 (clamped at 1 once its texture is read too).
    s.bsdf = Bsdf(material.base_color, material.metallic, material.roughness, material.specular, material.f0 * material.specular_color,
                  material.transmission, select(0.0, eta, material.volume_ior > 0.0), material.clearcoat, material.clearcoat_roughness);
    if attributes.colors != 0u {
        s.bsdf.base_color *= interpolate_corners(attributes.colors, b1, b2).xyz;
    }
    var emission = material.emission;
    if TEXTURES {
        // Colour and factors are filtered over the footprint; normals, which must not be averaged,
        // and emission, which light sampling reads where no footprint reaches, are not.
        let width = footprint_width(s.position, n, direction, footprint_spread);
        let double_area = length(c);
        if material.base_color_texture != NO_TEXTURE {
            s.bsdf.base_color *= surface_texture(material.base_color_texture, attributes, b1, b2, width, double_area).xyz;
        }
        if material.metallic_roughness_texture != NO_TEXTURE {
            let t = surface_texture(material.metallic_roughness_texture, attributes, b1, b2, width, double_area);
            s.bsdf.metallic *= t.z;
            s.bsdf.roughness *= t.y;
        }
        if material.normal_texture != NO_TEXTURE {
            let uvs = texture_uvs(material.normal_texture, attributes);
            let t = sample_texture(material.normal_texture, interpolate_uvs(uvs, b1, b2)).xyz * 2.0 - vec3f(1.0);
            let local = vec3f(t.xy * material.normal_scale, t.z);
            if attributes.tangents != 0u {
                let tangent = interpolate_corners(attributes.tangents, b1, b2);
                interpolated = apply_normal_map_with_tangent(interpolated, tangent, local);
            } else {
                interpolated = apply_normal_map(interpolated, TriangleCorners(p0, p1, p2), uvs, local);
            }
        }
        if material.emissive_texture != NO_TEXTURE {
            emission *= surface_texture(material.emissive_texture, attributes, b1, b2, 0.0, double_area).xyz;
        }
        if material.transmission_texture != NO_TEXTURE {
            s.bsdf.transmission *= surface_texture(material.transmission_texture, attributes, b1, b2, width, double_area).x;
        }
        if material.specular_texture != NO_TEXTURE {
            s.bsdf.specular *= surface_texture(material.specular_texture, attributes, b1, b2, width, double_area).w;
        }
        if material.clearcoat_texture != NO_TEXTURE {
            s.bsdf.clearcoat *= surface_texture(material.clearcoat_texture, attributes, b1, b2, width, double_area).x;
        }
        if material.clearcoat_roughness_texture != NO_TEXTURE {
            s.bsdf.clearcoat_roughness *= surface_texture(material.clearcoat_roughness_texture, attributes, b1, b2, width, double_area).y;
        }
        if material.specular_color_texture != NO_TEXTURE {
            s.bsdf.f0 *= surface_texture(material.specular_color_texture, attributes, b1, b2, width, double_area).xyz;
        }
    }
    s.bsdf.f0 = min(s.bsdf.f0, vec3f(1.0));
    var ns = side * interpolated;
    // A shading normal that faces away from the viewer (or is not finite) would let light through:
    // fall back to the geometric normal.
    if !(dot(ns, -direction) > 0.0) {
        ns = s.geometric_normal;
    }
    s.shading_normal = ns;
    let emits = s.front_face || material.double_sided != 0u;
    s.emission = select(vec3f(0.0), emission, emits);
    s.light = attributes.light;
    s.absorption = select(material.absorption, vec3f(0.0), s.front_face);
    return s;
}
