//! The scene flattened into the arrays both renderers read: the GPU uploads them as bind group 0
//! (`shaders/lib/scene.wgsl`), the CPU reference reads the very same arrays. `DeviceScene` is the
//! scene's part, built once (the BVH is most of its cost); `RenderChoices` is the render's
//! (sampler, filter, lens, models); `SceneData` joins them into what the kernels read.

use crate::bvh::{Bvh, NO_NODE, SplitBvh, TREE_ALPHA, TREE_MOVING, TreeBuilder};
use crate::device_data::albedo_tables::albedo_table_words;
use crate::device_data::distributions::{alias_table_words, discrete_cdf_words, piecewise_constant_2d_words};
use crate::device_data::filters::{FILTER_TABULATED, FilterKind, filter_table_words};
use crate::device_data::sampler_data::SamplerData;
use crate::device_data::layouts::{self, Light, SceneParams, TextureInfo, TriangleShading};
use crate::bvh::wide::WideBvhNode;
use crate::scene::environment::EnvironmentMap;
use crate::scene::{AlphaMode, PunctualLightKind, Scene, Wrap};
use glam::Vec3;
use std::f32::consts::PI;

/// The scene as the devices read it: geometry, materials, lights, the BVH and the textures.
pub struct DeviceScene {
    /// The uniform's scene part: the camera, the scene's radius, the environment, the trees'
    /// roots (`SceneData` adds the choices' part and the tables' offsets).
    params: SceneParams,
    /// The eight-wide tree (`bvh::wide`), every kind's (`params.tree_roots`).
    pub nodes: Vec<WideBvhNode>,
    /// Three vertices per triangle, in BVH order; then the keys of the moving ones
    /// (`shaders/lib/motion.wgsl` says how the w components point at them).
    pub triangle_vertices: Vec<[f32; 4]>,
    pub triangle_shading: Vec<TriangleShading>,
    /// After the triangles' shading texels: three (one per corner) for each triangle the file
    /// gives tangents for, and three for each it gives vertex colours for.
    pub corner_attributes: Vec<[f32; 4]>,
    pub materials: Vec<layouts::Material>,
    pub lights: Vec<Light>,
    pub textures: Vec<TextureInfo>,
    pub texels: Vec<[f32; 4]>,
    pub bvh_depth: usize,
    /// Emitted power of each light, for the light CDF (the first distribution table).
    light_powers: Vec<f64>,
    /// The environment map's sampling table (after the light CDF), empty without a map.
    environment_words: Vec<u32>,
}

crate::choices! {
    /// How next-event estimation picks a light.
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum LightSelection {
        /// In proportion to emitted power, by Walker's alias table (O(1): one entry, one compare;
        /// `strata bench --only lights` measures it at least as fast as the CDF).
        #[default]
        Power = "power",
        /// In proportion to emitted power, by binary search in a discrete CDF (O(log n)).
        PowerCdf = "power-cdf",
        /// Every light alike.
        Uniform = "uniform",
    }
}

crate::choices! {
    /// How the glTF materials scatter (`--material-model`, `integrator.material_model`).
    #[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
    pub enum MaterialModel {
        /// A white surface reflects everything it receives: the coat's albedo scales the base, and
        /// GGX lobes scatter between their microfacets (Kulla and Conty 2017), as Cycles and OpenPBR do.
        #[default]
        EnergyPreserving = "energy-preserving",
        /// glTF's appendix B as written, as the Khronos sample viewer renders it: loses light at
        /// rough and grazing reflections (up to two thirds on a rough metal).
        GltfSpec = "gltf-spec",
    }
}

/// What a render chooses besides the scene, as both devices read it.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderChoices {
    /// The sampler the render draws its samples from.
    pub sampler: SamplerData,
    /// The pixel filter (its table follows the light tables in the distributions) and its
    /// radius in pixels.
    pub filter: FilterKind,
    pub filter_radius: f32,
    /// A thin lens of this radius (0: a pinhole), focused at `focus_distance` along the view axis.
    pub lens_radius: f32,
    pub focus_distance: f32,
    /// Russian roulette ends paths of low throughput (`ROULETTE` in `shaders/wavefront/shade.wgsl`).
    pub russian_roulette: bool,
    /// Colour and factor textures read at the mip level of each sample's footprint; false: at
    /// their finest level (`SceneData::footprint_spread`).
    pub mipmaps: bool,
    pub material_model: MaterialModel,
    pub light_selection: LightSelection,
}

impl Default for RenderChoices {
    /// The independent sampler, the box filter, a pinhole, roulette and mipmaps on.
    fn default() -> RenderChoices {
        RenderChoices {
            sampler: SamplerData::default(),
            filter: FilterKind::Box,
            filter_radius: FilterKind::Box.default_radius(),
            lens_radius: 0.0,
            focus_distance: 1.0,
            russian_roulette: true,
            mipmaps: true,
            material_model: MaterialModel::default(),
            light_selection: LightSelection::default(),
        }
    }
}

impl RenderChoices {
    /// Whether the camera samples a lens (`LENS` in `shaders/lib/camera.wgsl`).
    pub fn has_lens(&self) -> bool {
        self.lens_radius > 0.0
    }
}

/// The scene and the render's choices, joined as the kernels read them.
pub struct SceneData {
    pub scene: DeviceScene,
    /// Changed only through `choose`, which derives `params` and `distributions` again.
    choices: RenderChoices,
    /// The uniform both devices read (`SceneParams`): the scene's part and the choices'.
    pub params: SceneParams,
    /// Distribution tables (`device_data::distributions`), back to back: the light CDF by
    /// emitted power, the environment map's table, the pixel filter's, the GGX albedo table.
    pub distributions: Vec<u32>,
}

fn wrap_code(w: Wrap) -> u32 {
    match w {
        Wrap::Repeat => layouts::WRAP_REPEAT,
        Wrap::ClampToEdge => layouts::WRAP_CLAMP,
        Wrap::MirroredRepeat => layouts::WRAP_MIRROR,
    }
}

/// A texture's mip levels, level 0 first, down to 1 x 1: each level is max(1, w / 2) x
/// max(1, h / 2) texels of the one before, each texel the exact area average of the region it
/// covers (2 x 2 texels for even sizes; 2.5 texels wide, its edge texels weighted by their
/// overlap, for odd ones), so every level keeps the image's mean.
pub fn mip_chain(width: u32, height: u32, texels: &[[f32; 4]]) -> Vec<Vec<[f32; 4]>> {
    let (mut w, mut h) = (width as usize, height as usize);
    let mut levels = vec![texels.to_vec()];
    while w > 1 || h > 1 {
        let (w2, h2) = ((w / 2).max(1), (h / 2).max(1));
        let last = levels.last().unwrap();
        // Separable: along x, then along y.
        let mut rows = vec![[0.0f32; 4]; w2 * h];
        for y in 0..h {
            for (x2, weights) in box_weights(w, w2).iter().enumerate() {
                rows[y * w2 + x2] = blend(weights.iter().map(|&(x, k)| (last[y * w + x], k)));
            }
        }
        let mut next = vec![[0.0f32; 4]; w2 * h2];
        for (y2, weights) in box_weights(h, h2).iter().enumerate() {
            for x2 in 0..w2 {
                next[y2 * w2 + x2] = blend(weights.iter().map(|&(y, k)| (rows[y * w2 + x2], k)));
            }
        }
        levels.push(next);
        (w, h) = (w2, h2);
    }
    levels
}

/// For each of n2 texels covering n source texels, the source texels it overlaps and the share
/// of its width each covers.
fn box_weights(n: usize, n2: usize) -> Vec<Vec<(usize, f64)>> {
    let ratio = n as f64 / n2 as f64;
    (0..n2)
        .map(|i| {
            let (lo, hi) = (i as f64 * ratio, (i + 1) as f64 * ratio);
            (lo.floor() as usize..(hi.ceil() as usize).min(n))
                .map(|s| (s, ((s + 1) as f64).min(hi) - (s as f64).max(lo)))
                .filter(|&(_, k)| k > 0.0)
                .map(|(s, k)| (s, k / ratio))
                .collect()
        })
        .collect()
}

fn blend(parts: impl Iterator<Item = ([f32; 4], f64)>) -> [f32; 4] {
    let mut sum = [0.0f64; 4];
    for (t, k) in parts {
        for c in 0..4 {
            sum[c] += t[c] as f64 * k;
        }
    }
    sum.map(|s| s as f32)
}

/// The reflectance at normal incidence of a dielectric of index `ior` in air.
pub fn f0_of_ior(ior: f32) -> f32 {
    ((ior - 1.0) / (ior + 1.0)).powi(2)
}

fn average(v: Vec3) -> f32 {
    (v.x + v.y + v.z) / 3.0
}

impl DeviceScene {
    /// Builds the BVH and the light list for rendering `scene` at width x height.
    pub fn new(scene: &Scene, width: u32, height: u32) -> DeviceScene {
        DeviceScene::with_bvh_builder(scene, width, height, &Bvh::build_over_boxes)
    }

    /// The same with each tree built by `build` (the bench compares builders).
    pub fn with_bvh_builder(scene: &Scene, width: u32, height: u32, build: &TreeBuilder<'_>) -> DeviceScene {
        // A moving triangle's box holds it at every key, so it holds it at every instant between.
        let boxes: Vec<(Vec3, Vec3)> = scene
            .triangles
            .iter()
            .map(|t| t.swept_positions().fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), p| (lo.min(p), hi.max(p))))
            .collect();
        let kinds: Vec<usize> = scene
            .triangles
            .iter()
            .map(|t| {
                let alpha = scene.materials[t.material as usize].alpha_mode != AlphaMode::Opaque;
                (if t.motion.is_empty() { 0 } else { TREE_MOVING }) | (if alpha { TREE_ALPHA } else { 0 })
            })
            .collect();
        let SplitBvh { bvh, roots } = SplitBvh::build(&boxes, &kinds, build);
        let (nodes, roots) = crate::bvh::wide::collapse(&bvh.nodes, roots);
        let scene_radius = scene
            .triangles
            .iter()
            .flat_map(|t| t.swept_positions())
            .chain(scene.lights.iter().filter(|l| l.kind != PunctualLightKind::Directional).map(|l| l.position))
            .map(|p| p.length())
            .fold(1.0f32, f32::max);

        let mut triangle_vertices = Vec::with_capacity(3 * bvh.triangle_order.len());
        let mut motion_keys = Vec::new();
        let mut corner_attributes = Vec::new();
        // Where a triangle's three corner texels start in the shading texture (0: none).
        let first_shading_texel = 5 * scene.triangles.len();
        let corners_at = |attributes: &mut Vec<[f32; 4]>, corners: [glam::Vec4; 3]| {
            let first = (first_shading_texel + attributes.len()) as u32;
            attributes.extend(corners.map(|c| c.to_array()));
            first
        };
        // An emissive texture scales its material's emission by its mean (only the light CDF's
        // proportions use it), computed once per material.
        let emissive_means: Vec<f32> = scene
            .materials
            .iter()
            .map(|m| {
                m.emissive_texture.map_or(1.0, |i| {
                    let texels = &scene.textures[i as usize].texels;
                    texels.iter().map(|t| average(Vec3::from_slice(&t[..3]))).sum::<f32>() / texels.len() as f32
                })
            })
            .collect();
        let mut triangle_shading = Vec::with_capacity(bvh.triangle_order.len());
        let mut lights = Vec::new();
        let mut powers = Vec::new();
        for (slot, &original) in bvh.triangle_order.iter().enumerate() {
            let t = &scene.triangles[original as usize];
            let mut vertices = t.positions.map(|p| p.extend(0.0).to_array());
            if scene.materials[t.material as usize].alpha_mode != AlphaMode::Opaque {
                vertices[2][3] = f32::from_bits(t.material + 1);
            }
            if !t.motion.is_empty() {
                let first_key = (3 * scene.triangles.len() + motion_keys.len()) as u32;
                vertices[0][3] = f32::from_bits(first_key);
                vertices[1][3] = f32::from_bits(t.motion.len() as u32 - 1);
                for key in &t.motion {
                    motion_keys.extend(key.positions.iter().chain(&key.normals).map(|p| p.extend(0.0).to_array()));
                }
            }
            triangle_vertices.extend(vertices);
            let material = &scene.materials[t.material as usize];
            let mut light = layouts::NO_LIGHT;
            if material.emission != Vec3::ZERO {
                light = lights.len() as u32;
                lights.push(Light {
                    kind: layouts::LIGHT_TRIANGLE,
                    intensity: material.emission.to_array(),
                    triangle: slot as u32,
                    two_sided: material.double_sided as u32,
                    emissive_texture: material.emissive_texture.unwrap_or(layouts::NO_TEXTURE),
                    ..Default::default()
                });
                let sides = if material.double_sided { 2.0 } else { 1.0 };
                powers.push(sides * PI * t.area() * average(material.emission) * emissive_means[t.material as usize]);
            }
            triangle_shading.push(TriangleShading {
                normal0: t.normals[0].to_array(),
                normal1: t.normals[1].to_array(),
                normal2: t.normals[2].to_array(),
                material: t.material,
                light,
                uv0: t.uvs[0].to_array(),
                uv1: t.uvs[1].to_array(),
                uv2: t.uvs[2].to_array(),
                tangents: t.tangents.map_or(0, |tangents| corners_at(&mut corner_attributes, tangents)),
                colors: t.colors.map_or(0, |colors| corners_at(&mut corner_attributes, colors)),
                second_uvs: t.second_uvs.map_or(0, |uvs| corners_at(&mut corner_attributes, uvs.map(|uv| uv.extend(0.0).extend(0.0)))),
            });
        }
        triangle_vertices.extend(motion_keys);
        for l in &scene.lights {
            let (kind, cos_inner, cos_outer, power) = match l.kind {
                PunctualLightKind::Point => (layouts::LIGHT_POINT, 1.0, -1.0, 4.0 * PI * average(l.intensity)),
                PunctualLightKind::Spot { inner_cone_angle, outer_cone_angle } => {
                    let (ci, co) = (inner_cone_angle.cos(), outer_cone_angle.cos());
                    // pbrt's estimate of a smooth-edged spot's power.
                    (layouts::LIGHT_SPOT, ci, co, 2.0 * PI * (1.0 - 0.5 * (ci + co)) * average(l.intensity))
                }
                PunctualLightKind::Directional => {
                    (layouts::LIGHT_DIRECTIONAL, 1.0, 1.0, PI * scene_radius * scene_radius * average(l.intensity))
                }
            };
            lights.push(Light {
                position: l.position.to_array(),
                kind,
                intensity: l.intensity.to_array(),
                triangle: 0,
                direction: l.direction.to_array(),
                cos_outer,
                cos_inner,
                ..Default::default()
            });
            powers.push(power);
        }
        let light_powers: Vec<f64> = powers.iter().map(|&p| p as f64).collect();

        let mut textures = Vec::new();
        let mut texels = Vec::new();
        for t in &scene.textures {
            let chain = mip_chain(t.width, t.height, &t.texels);
            textures.push(TextureInfo {
                offset: texels.len() as u32,
                width: t.width,
                height: t.height,
                wrap: wrap_code(t.wrap_s) | wrap_code(t.wrap_t) << 8,
                transform_u: t.transform[0],
                levels: chain.len() as u32,
                transform_v: t.transform[1],
                uv_set: t.uv_set,
            });
            texels.extend(chain.into_iter().flatten());
        }
        let materials = scene
            .materials
            .iter()
            .map(|m| layouts::Material {
                base_color: m.base_color.to_array(),
                base_color_texture: m.base_color_texture.unwrap_or(layouts::NO_TEXTURE),
                emission: m.emission.to_array(),
                double_sided: m.double_sided as u32,
                metallic: m.metallic,
                roughness: m.roughness,
                specular: m.specular,
                metallic_roughness_texture: m.metallic_roughness_texture.unwrap_or(layouts::NO_TEXTURE),
                normal_texture: m.normal_texture.unwrap_or(layouts::NO_TEXTURE),
                normal_scale: m.normal_scale,
                emissive_texture: m.emissive_texture.unwrap_or(layouts::NO_TEXTURE),
                alpha_mode: match m.alpha_mode {
                    AlphaMode::Opaque => layouts::ALPHA_OPAQUE,
                    AlphaMode::Mask { .. } => layouts::ALPHA_MASK,
                    AlphaMode::Blend => layouts::ALPHA_BLEND,
                },
                alpha: m.alpha,
                alpha_cutoff: if let AlphaMode::Mask { cutoff } = m.alpha_mode { cutoff } else { 0.0 },
                f0: f0_of_ior(m.ior),
                transmission: m.transmission,
                transmission_texture: m.transmission_texture.unwrap_or(layouts::NO_TEXTURE),
                specular_texture: m.specular_texture.unwrap_or(layouts::NO_TEXTURE),
                specular_color: m.specular_color.to_array(),
                specular_color_texture: m.specular_color_texture.unwrap_or(layouts::NO_TEXTURE),
                clearcoat: m.clearcoat,
                clearcoat_roughness: m.clearcoat_roughness,
                clearcoat_texture: m.clearcoat_texture.unwrap_or(layouts::NO_TEXTURE),
                clearcoat_roughness_texture: m.clearcoat_roughness_texture.unwrap_or(layouts::NO_TEXTURE),
                volume_ior: if m.thin_walled { 0.0 } else { m.ior },
                absorption: if m.thin_walled { [0.0; 3] } else { m.absorption.to_array() },
                ..Default::default()
            })
            .collect();

        let camera = &scene.camera;
        let half_height = camera.projection.half_height();
        let aspect = width as f32 / height as f32;
        let params = SceneParams {
            camera_position: camera.position.to_array(),
            light_count: 0,
            camera_forward: camera.forward.to_array(),
            triangle_count: scene.triangles.len() as u32,
            camera_horizontal: (camera.right * half_height * aspect).to_array(),
            lens_radius: 0.0,
            camera_vertical: (camera.up * half_height).to_array(),
            focus_distance: 1.0,
            environment: scene.environment.to_array(),
            scene_radius,
            camera_right: camera.right.to_array(),
            filter_table: 0,
            camera_up: camera.up.to_array(),
            light_selection: layouts::LIGHT_SELECTION_POWER,
            environment_texture: layouts::NO_TEXTURE,
            environment_light: layouts::NO_LIGHT,
            environment_table: 0,
            tree_roots: roots,
            projection: match camera.projection {
                crate::scene::Projection::Perspective { .. } => layouts::PROJECTION_PERSPECTIVE,
                crate::scene::Projection::Orthographic { .. } => layouts::PROJECTION_ORTHOGRAPHIC,
            },
            ..Default::default()
        };
        let mut device_scene = DeviceScene {
            params,
            nodes,
            triangle_vertices,
            triangle_shading,
            corner_attributes,
            materials,
            lights,
            light_powers,
            environment_words: Vec::new(),
            textures,
            texels,
            bvh_depth: bvh.depth,
        };
        if let Some(map) = &scene.environment_map {
            device_scene.add_environment_map(map, scene.environment);
        }
        device_scene
    }

    /// Lights the scene with an environment map, its radiance times `scale`, in place of the
    /// uniform environment; it joins the light list (sampled by luminance times sin(theta))
    /// unless it is black.
    fn add_environment_map(&mut self, map: &EnvironmentMap, scale: Vec3) {
        self.params.environment_texture = self.textures.len() as u32;
        let [transform_u, transform_v] = crate::scene::IDENTITY_TRANSFORM;
        self.textures.push(TextureInfo { offset: self.texels.len() as u32, width: map.width, height: map.height, transform_u, levels: 1, transform_v, ..Default::default() });
        self.texels.extend_from_slice(&map.texels);
        self.params.environment = scale.to_array();
        let (w, h) = (map.width as usize, map.height as usize);
        let luminance = |t: &[f32; 4]| average(Vec3::from_slice(&t[..3]) * scale) as f64;
        let weights: Vec<f64> = map
            .texels
            .iter()
            .enumerate()
            .map(|(i, t)| luminance(t) * (std::f64::consts::PI * ((i / w) as f64 + 0.5) / h as f64).sin())
            .collect();
        // Power as pbrt estimates an infinite light's: pi R^2 times the radiance integrated over
        // the sphere (each texel's solid angle exactly, 2 pi / w (cos theta0 - cos theta1)).
        let integral: f64 = map
            .texels
            .iter()
            .enumerate()
            .map(|(i, t)| {
                let (t0, t1) = (std::f64::consts::PI * (i / w) as f64 / h as f64, std::f64::consts::PI * (i / w + 1) as f64 / h as f64);
                luminance(t) * 2.0 * std::f64::consts::PI / w as f64 * (t0.cos() - t1.cos())
            })
            .sum();
        let radius = self.params.scene_radius as f64;
        if integral > 0.0 {
            self.params.environment_light = self.lights.len() as u32;
            self.lights.push(Light { kind: layouts::LIGHT_ENVIRONMENT, intensity: scale.to_array(), ..Default::default() });
            self.light_powers.push(PI as f64 * radius * radius * integral);
        }
        self.environment_words = piecewise_constant_2d_words(&weights, w, h);
    }

    /// Whether rays that leave the scene look up a map (`ENVIRONMENT_MAP` in
    /// `shaders/lib/environment.wgsl`).
    pub fn has_environment_map(&self) -> bool {
        self.params.environment_texture != layouts::NO_TEXTURE
    }

    /// Whether some triangle moves while the shutter is open (`MOTION` in
    /// `shaders/lib/motion.wgsl`): they have trees of their own, their keys follow the
    /// triangles' vertices.
    pub fn has_motion(&self) -> bool {
        self.params.tree_roots[TREE_MOVING] != NO_NODE || self.params.tree_roots[TREE_MOVING | TREE_ALPHA] != NO_NODE
    }
}

impl SceneData {
    /// The scene built for rendering at width x height, with the default choices.
    pub fn new(scene: &Scene, width: u32, height: u32) -> SceneData {
        SceneData::with_choices(DeviceScene::new(scene, width, height), RenderChoices::default())
    }

    pub fn with_choices(scene: DeviceScene, choices: RenderChoices) -> SceneData {
        let mut data = SceneData { params: scene.params, scene, choices, distributions: Vec::new() };
        data.derive();
        data
    }

    pub fn choices(&self) -> &RenderChoices {
        &self.choices
    }

    /// Changes some choices, and derives what the devices read from them again.
    pub fn choose(&mut self, change: impl FnOnce(&mut RenderChoices)) {
        change(&mut self.choices);
        self.derive();
    }

    /// The uniform and the distribution tables, from the scene and the choices. The tables go
    /// back to back: the light CDF, the environment map's table, the pixel filter's table, the
    /// GGX albedo table (from a texel's start: it is read a texel at a time). Lights that
    /// cannot emit anything are not lights at all.
    fn derive(&mut self) {
        let (scene, choices) = (&self.scene, &self.choices);
        let mut params = scene.params;
        params.lens_radius = choices.lens_radius;
        params.focus_distance = choices.focus_distance;
        params.material_model = match choices.material_model {
            MaterialModel::EnergyPreserving => layouts::MATERIAL_ENERGY_PRESERVING,
            MaterialModel::GltfSpec => layouts::MATERIAL_GLTF_SPEC,
        };
        params.light_selection = match choices.light_selection {
            LightSelection::Power => layouts::LIGHT_SELECTION_POWER,
            LightSelection::PowerCdf => layouts::LIGHT_SELECTION_POWER_CDF,
            LightSelection::Uniform => layouts::LIGHT_SELECTION_UNIFORM,
        };
        let light_cdf = match choices.light_selection {
            LightSelection::PowerCdf => discrete_cdf_words(&scene.light_powers),
            _ => alias_table_words(&scene.light_powers),
        }
        .ok();
        params.light_count = if light_cdf.is_some() { scene.lights.len() as u32 } else { 0 };
        let mut distributions = light_cdf.unwrap_or_else(|| vec![0, 0]);
        params.environment_table = distributions.len() as u32;
        distributions.extend_from_slice(&scene.environment_words);
        params.filter_table = distributions.len() as u32;
        if choices.filter.code() == FILTER_TABULATED {
            distributions.extend(filter_table_words(choices.filter, choices.filter_radius));
        } else {
            distributions.extend([choices.filter_radius.to_bits(), 1f32.to_bits()]);
        }
        distributions.resize(distributions.len().next_multiple_of(4), 0);
        params.albedo_table = distributions.len() as u32;
        distributions.extend_from_slice(albedo_table_words());
        (self.params, self.distributions) = (params, distributions);
    }

    /// The angle a sample's footprint subtends at the camera, which selects texture mip levels:
    /// a pixel's, scaled by max(1/8, 1/sqrt(spp)) as pbrt-v4 scales its camera ray differentials
    /// (the pixel filter integrates the rest of the pixel by sampling). 0 without mipmaps.
    pub fn footprint_spread(&self, height: u32, spp: u32) -> f32 {
        if !self.choices.mipmaps {
            return 0.0;
        }
        let pixel = 2.0 * Vec3::from(self.params.camera_vertical).length() / height as f32;
        pixel * (1.0 / (spp as f32).sqrt()).max(0.125)
    }

}
