//! Materials, converted when a triangle first uses them, and their textures' transforms.

use super::*;

impl Builder<'_> {
    /// The material's id and the coordinate sets its textures read (bits 1 << set).
    pub(super) fn material(&mut self, material: gltf::Material) -> Result<(u32, u32)> {
        if let Some(&ids) = self.material_ids.get(&material.index()) {
            return Ok(ids);
        }
        let converted = match material.index() {
            None => Material::gltf_default(),
            Some(index) => self.convert_material(&material, index)?,
        };
        let textures = [
            converted.base_color_texture,
            converted.metallic_roughness_texture,
            converted.normal_texture,
            converted.emissive_texture,
            converted.transmission_texture,
        ];
        let uv_sets = textures.iter().flatten().fold(0, |sets, &t| sets | 1 << self.textures[t as usize].uv_set);
        let id = self.materials.len() as u32;
        self.materials.push(converted);
        self.material_ids.insert(material.index(), (id, uv_sets));
        Ok((id, uv_sets))
    }

    pub(super) fn convert_material(&mut self, material: &gltf::Material, index: usize) -> Result<Material> {
        let label = indexed_element("material", "materials", index, material.name());
        let pbr = material.pbr_metallic_roughness();
        let [r, g, b, alpha] = pbr.base_color_factor();
        let base_color = Vec3::new(r, g, b);
        if !base_color.is_finite() {
            return Err(label.problem("baseColorFactor is not finite"));
        }
        let clamped = base_color.clamp(Vec3::ZERO, Vec3::ONE);
        if clamped != base_color {
            self.warnings.push(format!("{label}: baseColorFactor {base_color} clamped to [0, 1]"));
        }
        // KHR_materials_emissive_strength scales emissiveFactor (which glTF caps at 1).
        let strength = material.emissive_strength().unwrap_or(1.0);
        let emission = Vec3::from(material.emissive_factor()) * strength;
        if !emission.is_finite() || emission.min_element() < 0.0 {
            return Err(label.problem("emissiveFactor times emissiveStrength must be finite and non-negative"));
        }
        let unit = |name: &str, x: f32| {
            if x.is_finite() && (0.0..=1.0).contains(&x) { Ok(x) } else { Err(label.problem(format!("{name} {x} must lie in [0, 1]"))) }
        };
        let metallic = unit("metallicFactor", pbr.metallic_factor())?;
        let alpha = unit("baseColorFactor alpha", alpha)?;
        let alpha_mode = match material.alpha_mode() {
            gltf::material::AlphaMode::Opaque => AlphaMode::Opaque,
            gltf::material::AlphaMode::Mask => {
                let cutoff = material.alpha_cutoff().unwrap_or(0.5);
                if !(cutoff.is_finite() && cutoff >= 0.0) {
                    return Err(label.problem(format!("alphaCutoff {cutoff} must be 0 or more")));
                }
                AlphaMode::Mask { cutoff }
            }
            gltf::material::AlphaMode::Blend => AlphaMode::Blend,
        };
        let roughness = unit("roughnessFactor", pbr.roughness_factor())?;
        // KHR_materials_ior: 1 (no coat reflection) or more; glTF's default is 1.5.
        let ior = material.ior().unwrap_or(1.5);
        if !(ior.is_finite() && ior >= 1.0) {
            return Err(label.problem(format!("KHR_materials_ior ior {ior} must be 1 or more")));
        }
        let (transmission, transmission_texture) = match material.transmission() {
            Some(t) => (
                unit("KHR_materials_transmission transmissionFactor", t.transmission_factor())?,
                // The share transmitted in R, linear.
                match t.transmission_texture() {
                    Some(info) => Some(self.texture_reference(&info, false, &label)?),
                    None => None,
                },
            ),
            None => (0.0, None),
        };
        // KHR_materials_volume: a thickness makes the surface the boundary of a solid, which
        // refracts and absorbs along the path inside (Beer-Lambert: the attenuation colour is
        // what is left after the attenuation distance).
        let (thin_walled, absorption) = match material.volume() {
            Some(v) if v.thickness_factor() > 0.0 => {
                let distance = v.attenuation_distance();
                if distance.is_nan() || distance <= 0.0 {
                    return Err(label.problem(format!("KHR_materials_volume attenuationDistance is {distance}, not positive")));
                }
                let colour = v.attenuation_color();
                let mut absorption = [0.0f32; 3];
                for (a, c) in absorption.iter_mut().zip(colour) {
                    let c = unit("KHR_materials_volume attenuationColor", c)?;
                    // glTF's default distance, infinite, absorbs nothing; a colour of 0 absorbs
                    // everything (the largest finite coefficient).
                    if distance.is_finite() && c < 1.0 {
                        *a = (-(c as f64).ln() / distance as f64).min(f32::MAX as f64) as f32;
                    }
                }
                (false, Vec3::from(absorption))
            }
            _ => (true, Vec3::ZERO),
        };
        // KHR_materials_specular's strength: its factor, and its texture's alpha (linear).
        // Its colour on F0 (any non-negative factor; glTF clamps F0 at 1) and its texture (sRGB).
        let (specular, specular_texture, specular_color, specular_color_texture) = match material.specular() {
            Some(s) => {
                let colour = s.specular_color_factor();
                if !colour.iter().all(|c| c.is_finite() && *c >= 0.0) {
                    return Err(label.problem(format!("KHR_materials_specular specularColorFactor {colour:?} must be finite and not negative")));
                }
                let texture = |info: Option<gltf::texture::Info>, srgb: bool, this: &mut Self| match info {
                    Some(info) => this.texture_reference(&info, srgb, &label).map(Some),
                    None => Ok(None),
                };
                let strength = texture(s.specular_texture(), false, self)?;
                let colour_texture = texture(s.specular_color_texture(), true, self)?;
                (unit("KHR_materials_specular specularFactor", s.specular_factor())?, strength, Vec3::from(colour), colour_texture)
            }
            None => (1.0, None, Vec3::ONE, None),
        };
        let coat = self.clearcoat(material, &label)?;
        let base_color_texture = match pbr.base_color_texture() {
            Some(info) => Some(self.texture_reference(&info, true, &label)?),
            None => None,
        };
        // Metalness in B, roughness in G, linear.
        let metallic_roughness_texture = match pbr.metallic_roughness_texture() {
            Some(info) => Some(self.texture_reference(&info, false, &label)?),
            None => None,
        };
        let (normal_texture, normal_scale) = match material.normal_texture() {
            Some(info) if info.scale().is_finite() => {
                // The gltf crate has no accessor for a normal texture's KHR_texture_transform:
                // read it from the JSON.
                let json = self.document.as_json().materials[index].normal_texture.as_ref();
                let raw = json.and_then(|t| t.extensions.as_ref()).and_then(|e| e.others.get("KHR_texture_transform"));
                let (transform, tex_coord) = match raw {
                    None => (IDENTITY_TRANSFORM, info.tex_coord()),
                    Some(value) => {
                        let t: gltf::json::extensions::texture::TextureTransform = gltf::json::deserialize::from_value(value.clone())
                            .map_err(|e| label.problem(format!("normalTexture's KHR_texture_transform: {e}")))?;
                        (uv_transform(t.offset.0, t.rotation.0, t.scale.0, &label)?, t.tex_coord.unwrap_or(info.tex_coord()))
                    }
                };
                (Some(self.texture(&info.texture(), false, transform, tex_coord, &label)?), info.scale())
            }
            Some(info) => return Err(label.problem(format!("normalTexture scale {} is not finite", info.scale()))),
            None => (None, 1.0),
        };
        // An emissive texture matters only where the factor is not black.
        let emissive_texture = match material.emissive_texture() {
            Some(info) if emission != Vec3::ZERO => Some(self.texture_reference(&info, true, &label)?),
            _ => None,
        };
        Ok(Material {
            name: material.name().map_or_else(|| format!("material {index}"), str::to_owned),
            base_color: clamped,
            base_color_texture,
            metallic,
            metallic_roughness_texture,
            roughness,
            specular,
            specular_texture,
            specular_color,
            specular_color_texture,
            clearcoat: coat.clearcoat,
            clearcoat_roughness: coat.roughness,
            clearcoat_texture: coat.texture,
            clearcoat_roughness_texture: coat.roughness_texture,
            ior,
            transmission,
            transmission_texture,
            thin_walled,
            absorption,
            emission,
            emissive_texture,
            normal_texture,
            normal_scale,
            alpha_mode,
            alpha,
            double_sided: material.double_sided(),
        })
    }

    /// A material's texture, with its KHR_texture_transform (offset, rotation and scale as the
    /// extension composes them: scale, then rotate, then offset) and the coordinate set it reads.
    pub(super) fn texture_reference(&mut self, info: &gltf::texture::Info, srgb: bool, label: &Element) -> Result<u32> {
        let (transform, tex_coord) = match info.texture_transform() {
            None => (IDENTITY_TRANSFORM, info.tex_coord()),
            Some(t) => (uv_transform(t.offset(), t.rotation(), t.scale(), label)?, t.tex_coord().unwrap_or(info.tex_coord())),
        };
        self.texture(&info.texture(), srgb, transform, tex_coord, label)
    }

    /// KHR_materials_clearcoat's factor and roughness and their textures (the gltf crate reads
    /// none of them: from the JSON). Its normal texture is not read yet, which a warning says.
    fn clearcoat(&mut self, material: &gltf::Material, label: &Element) -> Result<ClearcoatFactors> {
        let Some(json) = material.extensions().and_then(|e| e.get("KHR_materials_clearcoat")) else { return Ok(ClearcoatFactors::default()) };
        let factor = |name: &str| -> Result<f32> {
            match json.get(name) {
                None => Ok(0.0),
                Some(value) => match value.as_f64() {
                    Some(x) if (0.0..=1.0).contains(&x) => Ok(x as f32),
                    _ => Err(label.problem(format!("KHR_materials_clearcoat {name} {value} must be a number from 0 to 1"))),
                },
            }
        };
        let (clearcoat, roughness) = (factor("clearcoatFactor")?, factor("clearcoatRoughnessFactor")?);
        if clearcoat > 0.0 && json.get("clearcoatNormalTexture").is_some() {
            self.warnings.push(format!("{label}: KHR_materials_clearcoat's clearcoatNormalTexture is not read yet: the coat follows the material's normal"));
        }
        let mut texture = |name: &str| -> Result<Option<u32>> {
            let Some(value) = json.get(name).filter(|_| clearcoat > 0.0) else { return Ok(None) };
            let info: gltf::json::texture::Info = gltf::json::deserialize::from_value(value.clone())
                .map_err(|e| label.problem(format!("KHR_materials_clearcoat {name}: {e}")))?;
            let texture = self.document.textures().nth(info.index.value()).ok_or_else(|| label.problem(format!("KHR_materials_clearcoat {name} names texture {}, which does not exist", info.index.value())))?;
            let (transform, tex_coord) = match info.extensions.as_ref().and_then(|e| e.texture_transform.as_ref()) {
                None => (IDENTITY_TRANSFORM, info.tex_coord),
                Some(t) => (uv_transform(t.offset.0, t.rotation.0, t.scale.0, label)?, t.tex_coord.unwrap_or(info.tex_coord)),
            };
            Ok(Some(self.texture(&texture, false, transform, tex_coord, label)?))
        };
        Ok(ClearcoatFactors { clearcoat, roughness, texture: texture("clearcoatTexture")?, roughness_texture: texture("clearcoatRoughnessTexture")? })
    }

    /// A texture decoded to linear values: from sRGB where it holds colour (base colour), as
    /// stored where it holds data (metallic and roughness).
    pub(super) fn texture(&mut self, texture: &gltf::Texture, srgb: bool, transform: [[f32; 3]; 2], tex_coord: u32, label: &Element) -> Result<u32> {
        // Triangles carry two coordinate sets, TEXCOORD_0 and TEXCOORD_1.
        let uv_set = if tex_coord > 1 {
            self.warnings.push(format!(
                "{label}: texture {} reads TEXCOORD_{tex_coord}; Strata reads two sets, and reads TEXCOORD_0 there",
                texture.index()
            ));
            0
        } else {
            tex_coord
        };
        let key = (texture.index(), srgb, bytemuck::cast::<[[f32; 3]; 2], [u32; 6]>(transform), uv_set);
        if let Some(&id) = self.texture_ids.get(&key) {
            return Ok(id);
        }
        let image = texture.source();
        let data = load_image(&image, self.document, self.base, self.buffers)?;
        let texels = decode_texels(&data, srgb).map_err(|e| e.within(&image_element(&image)))?;
        let sampler = texture.sampler();
        let uri = match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.starts_with("data:") => Some(uri),
            _ => None,
        };
        let name = texture
            .name()
            .or(image.name())
            .or(uri)
            .map_or_else(|| format!("texture {}", texture.index()), str::to_owned);
        let id = self.textures.len() as u32;
        self.textures.push(Texture {
            name,
            width: data.width,
            height: data.height,
            texels,
            wrap_s: convert_wrap(sampler.wrap_s()),
            wrap_t: convert_wrap(sampler.wrap_t()),
            transform,
            uv_set,
        });
        self.texture_ids.insert(key, id);
        Ok(id)
    }
}

/// KHR_texture_transform's matrix: scale, then rotate, then offset, as the extension composes
/// them (its rotation matrix has columns (cos, sin) and (-sin, cos)).
fn uv_transform([ox, oy]: [f32; 2], rotation: f32, [sx, sy]: [f32; 2], label: &Element) -> Result<[[f32; 3]; 2]> {
    if ![ox, oy, rotation, sx, sy].iter().all(|x| x.is_finite()) {
        return Err(label.problem("KHR_texture_transform values must be finite"));
    }
    let (sin, cos) = rotation.sin_cos();
    Ok([[cos * sx, -sin * sy, ox], [sin * sx, cos * sy, oy]])
}

fn convert_wrap(mode: gltf::texture::WrappingMode) -> Wrap {
    match mode {
        gltf::texture::WrappingMode::Repeat => Wrap::Repeat,
        gltf::texture::WrappingMode::ClampToEdge => Wrap::ClampToEdge,
        gltf::texture::WrappingMode::MirroredRepeat => Wrap::MirroredRepeat,
    }
}

/// KHR_materials_clearcoat as read: its factors, and its factor (R) and roughness (G) textures.
#[derive(Default)]
struct ClearcoatFactors {
    clearcoat: f32,
    roughness: f32,
    texture: Option<u32>,
    roughness_texture: Option<u32>,
}
