//! The format-agnostic scene: what the renderer needs, whatever file it came from.
//!
//! Every importer (today: glTF 2.0 in [`gltf`]) produces a [`Scene`]; the BVH builder and both
//! renderers (GPU wavefront and CPU reference) consume it and nothing else.

pub mod animation;
pub mod environment;
pub mod gltf;

use glam::{Vec2, Vec3, Vec4};
use std::path::{Path, PathBuf};

/// The default scene, shipped in `scenes/` and embedded so `strata render` works anywhere.
pub const DEFAULT_SCENE_NAME: &str = "cornell-box";
pub const DEFAULT_SCENE_GLTF: &[u8] = include_bytes!("../../scenes/cornell-box.gltf");

/// A triangle with everything shading needs, in world space.
#[derive(Clone, Debug, PartialEq)]
pub struct Triangle {
    pub positions: [Vec3; 3],
    /// Shading normals (unit length); the geometric normal where the file has none.
    pub normals: [Vec3; 3],
    /// The texture coordinates TEXCOORD_0 (zero where the file has none or no texture reads them).
    pub uvs: [Vec2; 3],
    /// TEXCOORD_1, where one of the material's textures reads it.
    pub second_uvs: Option<[Vec2; 3]>,
    pub material: u32,
    /// The file's tangents (xyz unit, w the bitangent's sign: b = w n x t), for normal maps; from
    /// the texture coordinates where None. Moving triangles keep those of shutter open.
    pub tangents: Option<[Vec4; 3]>,
    /// The file's vertex colours (COLOR_0, linear RGBA), which multiply the material's base colour
    /// and its alpha; None is white.
    pub colors: Option<[Vec4; 3]>,
    /// Empty for a triangle that stays put. For one that moves while the shutter is open: its
    /// corners and normals at evenly spaced instants from shutter open (the first key, equal to
    /// `positions` and `normals`) to shutter close, linear in between.
    pub motion: Vec<TriangleKey>,
}

/// A moving triangle at one instant of the shutter interval.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleKey {
    pub positions: [Vec3; 3],
    pub normals: [Vec3; 3],
}

impl Triangle {
    /// Unnormalized geometric normal, (p1 - p0) x (p2 - p0): its length is twice the area.
    pub fn cross(&self) -> Vec3 {
        (self.positions[1] - self.positions[0]).cross(self.positions[2] - self.positions[0])
    }
    pub fn area(&self) -> f32 {
        0.5 * self.cross().length()
    }

    /// Every corner it takes while the shutter is open (just `positions` when it stays put).
    pub fn swept_positions(&self) -> impl Iterator<Item = Vec3> + '_ {
        self.positions.into_iter().chain(self.motion.iter().flat_map(|k| k.positions))
    }
}

/// When the camera's shutter is open, in seconds of the scene's animation timeline. Geometry
/// that moves in that interval is blurred; it is keyed at `segments + 1` evenly spaced instants
/// (or two where its motion is linear) and moves linearly between keys.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shutter {
    pub open: f32,
    pub close: f32,
    pub segments: u32,
}

impl Shutter {
    pub const DEFAULT_SEGMENTS: u32 = 8;
    pub const MAX_SEGMENTS: u32 = 64;

    /// The instant of key `k` (of `segments + 1`).
    pub fn key_time(&self, k: u32) -> f32 {
        if k == self.segments {
            return self.close;
        }
        self.open + (self.close - self.open) * (k as f32 / self.segments as f32)
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Wrap {
    Repeat,
    ClampToEdge,
    MirroredRepeat,
}

/// A texture decoded to linear RGBA (sRGB colour textures are decoded on import).
#[derive(Clone, Debug)]
pub struct Texture {
    pub name: String,
    pub width: u32,
    pub height: u32,
    /// Row-major from the top-left texel, linear RGBA.
    pub texels: Vec<[f32; 4]>,
    pub wrap_s: Wrap,
    pub wrap_t: Wrap,
    /// Where a material reads it (KHR_texture_transform): (u', v') = (r0 . (u, v, 1),
    /// r1 . (u, v, 1)) before the lookup. Materials reading one image under different
    /// transforms get a texture each.
    pub transform: [[f32; 3]; 2],
    /// Which of the triangle's coordinate sets it reads: 0 (`Triangle::uvs`) or 1
    /// (`Triangle::second_uvs`).
    pub uv_set: u32,
}

/// The transform of a texture read where its coordinates say.
pub const IDENTITY_TRANSFORM: [[f32; 3]; 2] = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

/// glTF's alpha modes. Rays pass where a surface is not there: below the cutoff (MASK), or with
/// probability 1 - alpha (BLEND, as stochastic transparency).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum AlphaMode {
    Opaque,
    Mask { cutoff: f32 },
    Blend,
}

/// glTF's metallic-roughness material (the BSDF of `shaders/lib/bsdf.wgsl`) with optional
/// emission.
#[derive(Clone, Debug, PartialEq)]
pub struct Material {
    pub name: String,
    /// Linear albedo (of the diffuse base, or a metal's reflectance); multiplied by the texture
    /// where there is one.
    pub base_color: Vec3,
    pub base_color_texture: Option<u32>,
    /// 0: a dielectric (a diffuse base under a specular coat), 1: a metal.
    pub metallic: f32,
    /// Multiplies metallic by its blue channel and roughness by its green (linear).
    pub metallic_roughness_texture: Option<u32>,
    /// Perceptual roughness; GGX's alpha is its square.
    pub roughness: f32,
    /// The dielectric coat's strength (KHR_materials_specular; 1 in core glTF, 0: the diffuse
    /// base alone, a Lambertian surface).
    pub specular: f32,
    /// KHR_materials_specular's specularTexture: its alpha scales `specular`.
    pub specular_texture: Option<u32>,
    /// KHR_materials_specular's colour on the coat's F0 (white: none), and its texture.
    pub specular_color: Vec3,
    pub specular_color_texture: Option<u32>,
    /// KHR_materials_clearcoat: a second GGX lobe over the material, its strength (0: none) and
    /// perceptual roughness.
    pub clearcoat: f32,
    pub clearcoat_roughness: f32,
    /// Its textures: the factor in R, the roughness in G (linear).
    pub clearcoat_texture: Option<u32>,
    pub clearcoat_roughness_texture: Option<u32>,
    /// The dielectric's index of refraction (KHR_materials_ior), which sets the coat's
    /// reflectance at normal incidence.
    pub ior: f32,
    /// KHR_materials_transmission: the share of the dielectric's diffuse base that passes
    /// through, as through a thin wall.
    pub transmission: f32,
    /// Multiplies the transmission by its red channel (linear).
    pub transmission_texture: Option<u32>,
    /// Whether what is transmitted passes a thin wall unbent (glTF's default), or enters a solid
    /// the surface encloses and refracts by `ior` (KHR_materials_volume with a thickness).
    pub thin_walled: bool,
    /// A solid's absorption coefficient per unit length, per channel (KHR_materials_volume:
    /// -ln(attenuationColor) / attenuationDistance); zero for clear glass and thin walls.
    pub absorption: Vec3,
    /// Emitted radiance (emissiveFactor times KHR_materials_emissive_strength).
    pub emission: Vec3,
    /// Multiplies the emission (sRGB colour).
    pub emissive_texture: Option<u32>,
    /// A tangent-space normal map (linear), its x and y scaled by `normal_scale`.
    pub normal_texture: Option<u32>,
    pub normal_scale: f32,
    /// How the base colour's alpha (`alpha` times the texture's) covers the surface.
    pub alpha_mode: AlphaMode,
    pub alpha: f32,
    /// Emits from both faces when true, from the front face (counter-clockwise winding) only otherwise.
    pub double_sided: bool,
}

impl Default for Material {
    /// A white Lambertian surface (no specular coat), not emissive, single-sided: what the
    /// analytic tests assume.
    fn default() -> Self {
        Material {
            name: "default".into(),
            base_color: Vec3::ONE,
            base_color_texture: None,
            metallic: 0.0,
            metallic_roughness_texture: None,
            roughness: 1.0,
            specular: 0.0,
            specular_texture: None,
            specular_color: Vec3::ONE,
            specular_color_texture: None,
            clearcoat: 0.0,
            clearcoat_roughness: 0.0,
            clearcoat_texture: None,
            clearcoat_roughness_texture: None,
            ior: 1.5,
            transmission: 0.0,
            transmission_texture: None,
            thin_walled: true,
            absorption: Vec3::ZERO,
            emission: Vec3::ZERO,
            emissive_texture: None,
            normal_texture: None,
            normal_scale: 1.0,
            alpha_mode: AlphaMode::Opaque,
            alpha: 1.0,
            double_sided: false,
        }
    }
}

impl Material {
    /// glTF's default material: white, fully metallic and rough (the specification's defaults).
    pub fn gltf_default() -> Material {
        Material { metallic: 1.0, specular: 1.0, ..Material::default() }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PunctualLightKind {
    Point,
    /// Cone angles in radians, measured from the axis; glTF's smooth falloff between them.
    Spot { inner_cone_angle: f32, outer_cone_angle: f32 },
    /// Light travelling along `direction`, from infinitely far away.
    Directional,
}

/// KHR_lights_punctual: a delta light. `intensity` is colour times intensity (W/sr for point and
/// spot, irradiance W/m^2 for directional, in Strata's unitless RGB).
#[derive(Clone, Debug, PartialEq)]
pub struct PunctualLight {
    pub name: String,
    pub kind: PunctualLightKind,
    pub position: Vec3,
    /// The direction the light points (spot axis, directional travel), unit length.
    pub direction: Vec3,
    pub intensity: Vec3,
}

/// A camera: looks along `forward`; `up` and `right` complete the frame.
#[derive(Clone, Debug, PartialEq)]
pub struct Camera {
    pub name: String,
    pub position: Vec3,
    pub forward: Vec3,
    pub up: Vec3,
    pub right: Vec3,
    pub projection: Projection,
    /// Width over height, where the file gives one (an orthographic camera's xmag over ymag).
    pub aspect_ratio: Option<f32>,
}

/// How a camera maps the film to rays.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Rays leave the camera's position (a pinhole, or a thin lens about it), the film spanning
    /// `yfov` radians vertically.
    Perspective { yfov: f32 },
    /// Parallel rays along `forward`, leaving the plane through the position: the film spans
    /// 2 `ymag` world units vertically (glTF's half height; the width follows the film's shape).
    Orthographic { ymag: f32 },
}

impl Projection {
    /// Half the film's height where it meets the view axis at distance 1: tan(yfov / 2) for a
    /// perspective camera, ymag (world units, at any distance) for an orthographic one.
    pub fn half_height(self) -> f32 {
        match self {
            Projection::Perspective { yfov } => (yfov * 0.5).tan(),
            Projection::Orthographic { ymag } => ymag,
        }
    }
}

impl Camera {
    /// A camera that frames an axis-aligned box from its +z side, as glTF viewers do.
    pub fn framing(bounds_min: Vec3, bounds_max: Vec3) -> Camera {
        let (center, radius) = if bounds_min.cmple(bounds_max).all() {
            ((bounds_min + bounds_max) * 0.5, ((bounds_max - bounds_min).length() * 0.5).max(1e-3))
        } else {
            (Vec3::ZERO, 1.0)
        };
        let yfov = 45f32.to_radians();
        let distance = radius / (yfov * 0.5).sin() * 1.1;
        Camera::look_at("framing", center + Vec3::Z * distance, center, Vec3::Y, yfov)
    }

    pub fn look_at(name: &str, eye: Vec3, target: Vec3, up: Vec3, yfov: f32) -> Camera {
        let forward = (target - eye).normalize();
        let right = forward.cross(up).normalize();
        let up = right.cross(forward);
        Camera { name: name.into(), position: eye, forward, up, right, projection: Projection::Perspective { yfov }, aspect_ratio: None }
    }
}

/// Everything a render needs.
#[derive(Clone, Debug)]
pub struct Scene {
    pub name: String,
    pub triangles: Vec<Triangle>,
    pub materials: Vec<Material>,
    pub textures: Vec<Texture>,
    pub lights: Vec<PunctualLight>,
    pub camera: Camera,
    /// Radiance of a uniform environment seen by rays that leave the scene (black if none); with
    /// a map, the factor its radiance is scaled by.
    pub environment: Vec3,
    /// A latitude-longitude map of the radiance rays that leave the scene see, sampled as a light.
    pub environment_map: Option<std::sync::Arc<environment::EnvironmentMap>>,
}

impl Scene {
    /// Lights the scene with `map`, its radiance times `scale`, in place of the uniform
    /// environment.
    pub fn set_environment_map(&mut self, map: std::sync::Arc<environment::EnvironmentMap>, scale: Vec3) {
        (self.environment, self.environment_map) = (scale, Some(map));
    }

    pub fn bounds(&self) -> (Vec3, Vec3) {
        let mut lo = Vec3::splat(f32::INFINITY);
        let mut hi = Vec3::splat(f32::NEG_INFINITY);
        for t in &self.triangles {
            for p in t.swept_positions() {
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        (lo, hi)
    }

    /// True when something emits: an emissive material on some triangle, or a punctual light.
    pub fn has_lights(&self) -> bool {
        !self.lights.is_empty()
            || self.triangles.iter().any(|t| self.materials[t.material as usize].emission != Vec3::ZERO)
    }

    /// True when some triangle moves while the shutter is open.
    pub fn has_motion(&self) -> bool {
        self.triangles.iter().any(|t| !t.motion.is_empty())
    }
}

/// A scene and what the importer wants the user to know (skipped primitives, the fallback light).
#[derive(Debug)]
pub struct LoadedScene {
    pub scene: Scene,
    pub warnings: Vec<String>,
}

/// Why a scene could not be loaded, or its settings not used; always names the file.
#[derive(Debug, thiserror::Error)]
pub enum SceneError {
    /// The glTF importer's error, with the JSON pointer of the element it failed at.
    #[error("{}: {source}", path.display())]
    Gltf { path: PathBuf, source: gltf::GltfError },
    /// A settings file, an environment map or a value out of range.
    #[error("{}: {message}", path.display())]
    Invalid { path: PathBuf, message: String },
}

impl SceneError {
    pub fn new(path: &Path, message: impl Into<String>) -> Self {
        SceneError::Invalid { path: path.to_path_buf(), message: message.into() }
    }

    pub fn gltf(path: &Path, source: gltf::GltfError) -> Self {
        SceneError::Gltf { path: path.to_path_buf(), source }
    }

    /// The file the error is about.
    pub fn path(&self) -> &Path {
        match self {
            SceneError::Gltf { path, .. } | SceneError::Invalid { path, .. } => path,
        }
    }
}

/// Loads a scene file by extension (.gltf or .glb), posed at shutter open (in its rest pose
/// without a shutter) and with what moves while the shutter is open keyed for motion blur.
pub fn load(path: &Path, camera: Option<&str>, shutter: Option<Shutter>) -> Result<LoadedScene, SceneError> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("gltf") | Some("glb") => gltf::load_file(path, camera, shutter),
        _ => Err(SceneError::new(path, "unknown scene format: expected a .gltf or .glb file")),
    }
}

/// The embedded default scene (the Cornell box).
pub fn load_default(camera: Option<&str>) -> Result<LoadedScene, SceneError> {
    gltf::load_slice(DEFAULT_SCENE_GLTF, Path::new("scenes/cornell-box.gltf"), camera, None)
}
