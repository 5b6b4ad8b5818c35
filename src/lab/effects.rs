//! Scene variants that switch one effect on (or one feature), for measuring what each costs:
//! the bench times them (`strata bench --only effects`), the report adds what they cost in error
//! (`report::effect_costs`). Each variant is the scene as given with one change.

use crate::device_data::filters::FilterKind;
use crate::device_data::scene_data::SceneData;
use crate::render::RenderOutput;
use crate::device_data::scene_data::MaterialModel;
use crate::scene::{AlphaMode, Material, PunctualLight, PunctualLightKind, Scene};
use glam::{Vec2, Vec3};
use std::rc::Rc;

/// One variant: what it is, its scene data (shared by variants that differ only in depth), and
/// the path depth it renders at. The data samples independently (`SceneData`'s default).
pub struct Variant {
    pub name: String,
    pub data: Rc<SceneData>,
    pub max_depth: u32,
}

/// Seconds per sample of a render, without the first pass (device setup and pipelines): GPU
/// time from timestamp queries where the render has them, else the wall time of the passes
/// after the first (whose one sample per pixel is left out).
pub fn seconds_per_sample(out: &RenderOutput) -> f64 {
    let pixels = (out.width * out.height) as f64;
    match out.gpu_time {
        Some(gpu) => gpu.as_secs_f64() / (out.spp as f64 * pixels),
        None => (out.elapsed - out.time_to_first_pass).as_secs_f64() / ((out.spp.max(2) - 1) as f64 * pixels),
    }
}

/// The plain scene's data, with the pinhole, box filter and lights the scene has.
fn plain(scene: &Scene, width: u32, height: u32) -> SceneData {
    SceneData::new(scene, width, height)
}

/// A thin lens of 3% of the scene's radius, focused on what the image centre sees.
pub fn with_lens(scene: &Scene, width: u32, height: u32) -> SceneData {
    let mut data = plain(scene, width, height);
    let focus = crate::cpu::camera::autofocus_distance(&data).unwrap_or(1.0);
    let radius = 0.03 * data.params.scene_radius;
    data.choose(|c| (c.lens_radius, c.focus_distance) = (radius, focus));
    data
}

/// What stands inside the scene's box: off its walls and below its top (in a Cornell box, the
/// blocks); all of it where nothing does.
fn inside(scene: &Scene) -> impl Fn(&crate::scene::Triangle) -> bool {
    let (lo, hi) = scene.bounds();
    let margin = (hi - lo) * 0.01;
    let strictly = move |p: Vec3| p.x > lo.x + margin.x && p.x < hi.x - margin.x && p.z > lo.z + margin.z && p.z < hi.z - margin.z && p.y < hi.y - margin.y;
    let any = scene.triangles.iter().any(|t| t.positions.iter().all(|&p| strictly(p)));
    move |t| !any || t.positions.iter().all(|&p| strictly(p))
}

/// How far what moves for motion blur slides while the shutter is open: 5% of the scene's size.
fn slide(scene: &Scene) -> Vec3 {
    let (lo, hi) = scene.bounds();
    Vec3::X * 0.05 * (hi - lo).max_element()
}

/// What moves for motion blur: the triangles `inside` the scene, sliding.
pub fn with_moving_contents(scene: &Scene) -> Scene {
    with_motion(scene, slide(scene), inside(scene))
}

/// Hard shadows: each emitting triangle replaced by a delta light just off its centre (along
/// its normal, 0.1% of the scene's size): a spot facing where the triangle faces with a cone of
/// the whole hemisphere (no light behind it, as with the one-sided area light), and the area
/// light's radiant intensity along that normal (a Lambertian emitter's I = L A cos θ), so the
/// light below it is much the same.
pub fn with_point_lights(scene: &Scene) -> Scene {
    let (lo, hi) = scene.bounds();
    let offset = 1e-3 * (hi - lo).max_element();
    let mut out = scene.clone();
    out.triangles.clear();
    for t in &scene.triangles {
        let emission = scene.materials[t.material as usize].emission;
        if emission == Vec3::ZERO {
            out.triangles.push(t.clone());
            continue;
        }
        let cross = t.cross();
        let area = 0.5 * cross.length();
        let centre = (t.positions[0] + t.positions[1] + t.positions[2]) / 3.0;
        // The side the emitter faces: its shading normal's, where the winding disagrees.
        let normal = cross.normalize_or_zero() * (t.normals[0] + t.normals[1] + t.normals[2]).dot(cross).signum();
        out.lights.push(PunctualLight {
            name: "point light".into(),
            kind: PunctualLightKind::Spot { inner_cone_angle: 0.0, outer_cone_angle: std::f32::consts::FRAC_PI_2 },
            position: centre + normal * offset,
            direction: normal,
            intensity: emission * area,
        });
    }
    out
}

/// The scene with a UV sphere of about `triangles` triangles (of its first material) on its
/// floor, a fifth of the scene's size across, halfway across and near its low-z side (in a
/// Cornell box: in front of the blocks): geometry to scale the BVH and the traversal with, seen
/// and lit as the rest.
pub fn with_tessellated_sphere(scene: &Scene, triangles: usize) -> Scene {
    let (lo, hi) = scene.bounds();
    let radius = 0.1 * (hi - lo).max_element();
    let centre = Vec3::new(0.5 * (lo.x + hi.x), lo.y + radius, lo.z + 1.2 * radius);
    let mut out = scene.clone();
    out.triangles.extend(uv_sphere(centre, radius, triangles, 0));
    out
}

/// A closed UV sphere of about `triangles` triangles, wound counter-clockwise seen from outside
/// (its normals point out), with smooth normals.
pub fn uv_sphere(centre: Vec3, radius: f32, triangles: usize, material: u32) -> Vec<crate::scene::Triangle> {
    let rings = ((triangles as f64 / 4.0).sqrt().round() as usize).max(2);
    let segments = 2 * rings;
    let point = |ring: usize, segment: usize| {
        let (theta, phi) = (std::f32::consts::PI * ring as f32 / rings as f32, std::f32::consts::TAU * segment as f32 / segments as f32);
        Vec3::new(theta.sin() * phi.cos(), theta.cos(), theta.sin() * phi.sin())
    };
    let mut out = Vec::new();
    for ring in 0..rings {
        for segment in 0..segments {
            let [a, b, c, d] = [point(ring, segment), point(ring + 1, segment), point(ring + 1, segment + 1), point(ring, segment + 1)];
            // The poles' degenerate halves are left out.
            for corners in [[a, c, b], [a, d, c]] {
                if (corners[1] - corners[0]).cross(corners[2] - corners[0]).length_squared() > 0.0 {
                    out.push(crate::scene::Triangle {
                        positions: corners.map(|n| centre + radius * n),
                        normals: corners,
                        uvs: [Vec2::ZERO; 3],
                        material,
                        motion: Vec::new(),
                        tangents: None, colors: None, second_uvs: None,
                    });
                }
            }
        }
    }
    out
}

/// An effect's cost: the variant with it against the one without (indices into the variants).
pub struct Comparison {
    pub effect: String,
    pub with: usize,
    pub without: usize,
}

/// The effects a scene may call for, each against the scene without it: depth of field, motion
/// blur, soft shadows (area lights against point lights), and each extra bounce (depth k + 1
/// against k, up to `depth`). The variants are rendered once each; the plain scene at `depth` is
/// the first.
pub fn effect_comparisons(scene: &Scene, width: u32, height: u32, depth: u32) -> (Vec<Variant>, Vec<Comparison>) {
    let variant = |name: &str, data: SceneData, max_depth: u32| Variant { name: name.into(), data: Rc::new(data), max_depth };
    let moving = with_moving_contents(scene);
    let moving_count = moving.triangles.iter().filter(|t| !t.motion.is_empty()).count();
    let mut variants = vec![
        variant("plain", plain(scene, width, height), depth),
        variant("depth of field", with_lens(scene, width, height), depth),
        variant("motion blur", SceneData::new(&moving, width, height), depth),
        variant("point lights", SceneData::new(&with_point_lights(scene), width, height), depth),
    ];
    let compare = |effect: String, with, without| Comparison { effect, with, without };
    let mut comparisons = vec![
        compare("depth of field (lens radius 3% of the scene)".into(), 1, 0),
        compare(format!("motion blur ({moving_count} of {} triangles slide)", scene.triangles.len()), 2, 0),
    ];
    if scene.triangles.iter().any(|t| scene.materials[t.material as usize].emission != Vec3::ZERO) {
        comparisons.push(compare("soft shadows (area lights, against points)".into(), 0, 3));
    }
    let first_depth = variants.len();
    for k in 1..depth {
        variants.push(Variant { name: format!("depth {k}"), data: variants[0].data.clone(), max_depth: k });
        let shallow = first_depth + k as usize - 1;
        let deeper = if k + 1 == depth { 0 } else { shallow + 1 };
        comparisons.push(compare(format!("bounce {} (depth {k} to {})", k + 1, k + 1), deeper, shallow));
    }
    (variants, comparisons)
}

/// Every effect and feature the bench times, the plain scene first and last (so the table
/// shows the run-to-run spread): lens, filters, many lights, motion blur, glossy materials (in
/// both material models), alpha tests, textures with and without mipmaps, and shallower paths.
pub fn bench_variants(scene: &Scene, width: u32, height: u32, depth: u32) -> Vec<Variant> {
    let variant = |name: String, data: SceneData, max_depth: u32| Variant { name, data: Rc::new(data), max_depth };
    let mut variants = vec![variant(format!("plain (depth {depth})"), plain(scene, width, height), depth)];
    let plain_data = variants[0].data.clone();
    let shared = |name: String, max_depth: u32| Variant { name, data: plain_data.clone(), max_depth };
    variants.push(variant("depth of field".into(), with_lens(scene, width, height), depth));
    for kind in [FilterKind::Tent, FilterKind::Gaussian, FilterKind::Mitchell, FilterKind::Lanczos] {
        let mut data = plain(scene, width, height);
        data.choose(|c| (c.filter, c.filter_radius) = (kind, kind.default_radius()));
        variants.push(variant(format!("{} filter", kind.name()), data, depth));
    }
    let lights = plain_data.scene.lights.len();
    let split = SceneData::new(&split_emitters(scene, 3), width, height);
    variants.push(variant(format!("{} lights in place of {lights}", split.scene.lights.len()), split, depth));
    let blocks = with_moving_contents(scene);
    let moving = blocks.triangles.iter().filter(|t| !t.motion.is_empty()).count();
    variants.push(variant(format!("motion blur ({moving} triangles slide)"), SceneData::new(&blocks, width, height), depth));
    let everything = with_motion(scene, slide(scene), |_| true);
    variants.push(variant(format!("motion blur (all {} triangles slide)", everything.triangles.len()), SceneData::new(&everything, width, height), depth));
    variants.push(variant("hard shadows: point lights in place of area lights".into(), SceneData::new(&with_point_lights(scene), width, height), depth));
    let mut glossy = scene.clone();
    for m in glossy.materials.iter_mut().filter(|m| m.emission == Vec3::ZERO) {
        (m.metallic, m.roughness, m.specular) = (0.5, 0.3, 1.0);
    }
    variants.push(variant("glossy: every surface a half-metal of roughness 0.3".into(), SceneData::new(&glossy, width, height), depth));
    let mut single_scattering = SceneData::new(&glossy, width, height);
    single_scattering.choose(|c| c.material_model = MaterialModel::GltfSpec);
    variants.push(variant("glossy, as glTF's appendix writes it (--material-model gltf-spec)".into(), single_scattering, depth));
    let mut coated = glossy.clone();
    for m in coated.materials.iter_mut().filter(|m| m.emission == Vec3::ZERO) {
        (m.clearcoat, m.clearcoat_roughness) = (1.0, 0.1);
    }
    variants.push(variant("glossy under a clearcoat of roughness 0.1".into(), SceneData::new(&coated, width, height), depth));
    let mut tinted = glossy.clone();
    for m in tinted.materials.iter_mut().filter(|m| m.emission == Vec3::ZERO) {
        m.specular_color = Vec3::new(1.0, 0.5, 0.25);
    }
    variants.push(variant("glossy with a tinted coat (KHR_materials_specular's colour)".into(), SceneData::new(&tinted, width, height), depth));
    let mut masked = scene.clone();
    for m in masked.materials.iter_mut().filter(|m| m.emission == Vec3::ZERO) {
        m.alpha_mode = AlphaMode::Mask { cutoff: 0.5 };
    }
    variants.push(variant("alpha: every surface alpha-tested (and kept)".into(), SceneData::new(&masked, width, height), depth));
    // What stands inside alone alpha-tested: a material of its own.
    let mut inside_masked = scene.clone();
    let material = inside_masked.materials.len() as u32;
    inside_masked.materials.push(Material { alpha_mode: AlphaMode::Mask { cutoff: 0.5 }, ..scene.materials[0].clone() });
    let is_inside = inside(scene);
    for t in inside_masked.triangles.iter_mut().filter(|t| is_inside(t)) {
        t.material = material;
    }
    variants.push(variant("alpha: the blocks alpha-tested (and kept)".into(), SceneData::new(&inside_masked, width, height), depth));
    let textured = with_checker_texture(scene, 512);
    variants.push(variant("textures: every surface a 512x512 checker, mipmaps".into(), SceneData::new(&textured, width, height), depth));
    let mut finest = SceneData::new(&textured, width, height);
    finest.choose(|c| c.mipmaps = false);
    variants.push(variant("textures: the same at the finest level".into(), finest, depth));
    for k in 1..depth {
        variants.push(shared(format!("depth {k}"), k));
    }
    variants.push(shared(format!("plain (depth {depth}), again"), depth));
    variants
}

/// The scene with every surface's base colour a `size` x `size` checker of one-texel squares,
/// projected along each triangle's dominant axis and repeated four times across the scene.
pub fn with_checker_texture(scene: &crate::scene::Scene, size: u32) -> crate::scene::Scene {
    let mut out = scene.clone();
    let texel = |i: u32| if (i % size + i / size).is_multiple_of(2) { [0.9, 0.9, 0.9, 1.0] } else { [0.3, 0.3, 0.3, 1.0] };
    let texture = out.textures.len() as u32;
    out.textures.push(crate::scene::Texture {
        name: "checker".into(),
        width: size,
        height: size,
        texels: (0..size * size).map(texel).collect(),
        wrap_s: crate::scene::Wrap::Repeat,
        wrap_t: crate::scene::Wrap::Repeat,
        transform: crate::scene::IDENTITY_TRANSFORM,
        uv_set: 0,
    });
    for m in out.materials.iter_mut().filter(|m| m.emission == Vec3::ZERO) {
        m.base_color_texture = Some(texture);
    }
    let (lo, hi) = scene.bounds();
    let repeat = 4.0 / (hi - lo).max_element();
    for t in &mut out.triangles {
        let axis = t.cross().abs().max_position();
        let project = |p: Vec3| {
            let q = (p - lo) * repeat;
            match axis {
                0 => Vec2::new(q.y, q.z),
                1 => Vec2::new(q.x, q.z),
                _ => Vec2::new(q.x, q.y),
            }
        };
        t.uvs = t.positions.map(project);
    }
    out
}

/// The scene with the triangles `select` picks moving by `offset` while the shutter is open
/// (linearly: two keys).
pub fn with_motion(scene: &crate::scene::Scene, offset: Vec3, select: impl Fn(&crate::scene::Triangle) -> bool) -> crate::scene::Scene {
    let mut out = scene.clone();
    for t in out.triangles.iter_mut().filter(|t| select(t)) {
        let open = crate::scene::TriangleKey { positions: t.positions, normals: t.normals };
        t.motion = vec![open, crate::scene::TriangleKey { positions: t.positions.map(|p| p + offset), ..open }];
    }
    out
}

/// The scene with every emitting triangle split into 4^levels (midpoint subdivision): the same
/// light, from many more lights to choose among.
pub fn split_emitters(scene: &crate::scene::Scene, levels: u32) -> crate::scene::Scene {
    let mut out = scene.clone();
    out.triangles.clear();
    for t in &scene.triangles {
        let mut pieces = vec![t.clone()];
        if scene.materials[t.material as usize].emission != Vec3::ZERO {
            for _ in 0..levels {
                pieces = pieces.iter().flat_map(split_triangle).collect();
            }
        }
        out.triangles.extend(pieces);
    }
    out
}

pub fn split_triangle(t: &crate::scene::Triangle) -> [crate::scene::Triangle; 4] {
    let mid = |a: usize, b: usize| {
        ((t.positions[a] + t.positions[b]) / 2.0, ((t.normals[a] + t.normals[b]) / 2.0).normalize_or_zero(), (t.uvs[a] + t.uvs[b]) / 2.0)
    };
    let corner = |a: usize| (t.positions[a], t.normals[a], t.uvs[a]);
    let make = |v: [(Vec3, Vec3, Vec2); 3]| crate::scene::Triangle {
        positions: v.map(|x| x.0),
        normals: v.map(|x| x.1),
        uvs: v.map(|x| x.2),
        material: t.material,
        motion: Vec::new(),
        tangents: None, colors: None, second_uvs: None,
    };
    let (m01, m12, m20) = (mid(0, 1), mid(1, 2), mid(2, 0));
    [make([corner(0), m01, m20]), make([m01, corner(1), m12]), make([m20, m12, corner(2)]), make([m01, m12, m20])]
}
