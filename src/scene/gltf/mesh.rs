//! Meshes: a primitive's attributes read once and instanced by every node that uses it.

use super::*;

pub(super) fn mode_name(mode: Mode) -> &'static str {
    match mode {
        Mode::Points => "POINTS",
        Mode::Lines => "LINES",
        Mode::LineLoop => "LINE_LOOP",
        Mode::LineStrip => "LINE_STRIP",
        Mode::Triangles => "TRIANGLES",
        Mode::TriangleStrip => "TRIANGLE_STRIP",
        Mode::TriangleFan => "TRIANGLE_FAN",
    }
}

pub(super) const FLOAT_VEC3: &[(DataType, Dimensions)] = &[(DataType::F32, Dimensions::Vec3)];
pub(super) const FLOAT_VEC4: &[(DataType, Dimensions)] = &[(DataType::F32, Dimensions::Vec4)];
pub(super) const TEXCOORD_TYPES: &[(DataType, Dimensions)] =
    &[(DataType::F32, Dimensions::Vec2), (DataType::U8, Dimensions::Vec2), (DataType::U16, Dimensions::Vec2)];

/// What KHR_mesh_quantization allows beside the core's types: positions and texture coordinates
/// of any 8- or 16-bit integer type, normalized or not; normals and tangents of normalized signed
/// ones.
macro_rules! of_types {
    ($dimensions:ident: $($data:ident),+) => { &[$((DataType::$data, Dimensions::$dimensions)),+] };
}
const QUANTIZED_POSITION: &[(DataType, Dimensions)] = of_types!(Vec3: F32, I8, U8, I16, U16);
const QUANTIZED_NORMAL: &[(DataType, Dimensions)] = of_types!(Vec3: F32, I8, I16);
const QUANTIZED_TANGENT: &[(DataType, Dimensions)] = of_types!(Vec4: F32, I8, I16);
const QUANTIZED_TEXCOORD: &[(DataType, Dimensions)] = of_types!(Vec2: F32, I8, U8, I16, U16);
const QUANTIZED_TARGET_POSITION: &[(DataType, Dimensions)] = of_types!(Vec3: F32, I8, I16);
const QUANTIZED_TARGET_DIRECTION: &[(DataType, Dimensions)] = of_types!(Vec3: F32, I8, I16);
const JOINT_TYPES: &[(DataType, Dimensions)] = of_types!(Vec4: U8, U16);
const WEIGHT_TYPES: &[(DataType, Dimensions)] = of_types!(Vec4: F32, U8, U16);
pub(super) const COLOR_TYPES: &[(DataType, Dimensions)] = &[
    (DataType::F32, Dimensions::Vec3),
    (DataType::U8, Dimensions::Vec3),
    (DataType::U16, Dimensions::Vec3),
    (DataType::F32, Dimensions::Vec4),
    (DataType::U8, Dimensions::Vec4),
    (DataType::U16, Dimensions::Vec4),
];
pub(super) const INDEX_TYPES: &[(DataType, Dimensions)] =
    &[(DataType::U8, Dimensions::Scalar), (DataType::U16, Dimensions::Scalar), (DataType::U32, Dimensions::Scalar)];

impl Builder<'_> {
    /// Adds the world-space triangles of one mesh instance: posed at shutter open, and keyed
    /// through the shutter interval where the instance moves (`pose`: rigidly, morphing, or by
    /// its skin).
    pub(super) fn instantiate(&mut self, instance: &MeshInstance, node_worlds: &[Vec<Affine3A>]) -> Result<()> {
        if !self.meshes.contains_key(&instance.mesh) {
            let mesh = self.document.meshes().nth(instance.mesh).ok_or_else(|| file_error("a node refers to a missing mesh"))?;
            let prepared = self.prepare_mesh(&mesh)?;
            self.meshes.insert(instance.mesh, prepared);
        }
        let pose = self.instance_pose(instance, node_worlds)?;
        let meshes = std::mem::take(&mut self.meshes);
        let result = meshes[&instance.mesh].iter().try_for_each(|primitive| self.instantiate_primitive(primitive, &pose));
        self.meshes = meshes;
        result
    }

    fn instantiate_primitive(&mut self, primitive: &PreparedPrimitive, pose: &InstancePose) -> Result<()> {
        if let Placement::Skinned(joints) = &pose.placement {
            let Some(influences) = &primitive.influences else {
                return Err(primitive.label.problem("its node has a skin, but it has no JOINTS_0 and WEIGHTS_0"));
            };
            let count = joints[0].len();
            if let Some((v, j)) = influences.iter().enumerate().find_map(|(v, list)| list.iter().find(|(j, _)| *j as usize >= count).map(|(j, _)| (v, *j))) {
                return Err(primitive.label.problem(format!("vertex {v} names joint {j}, but its node's skin has {count} joints")));
            }
        }
        let keys = key_poses(primitive, pose);
        for &[a, b, c] in &primitive.triangles {
            // A mirroring transform (negative determinant) turns counter-clockwise
            // triangles clockwise: swapping two vertices keeps the front face in front (the
            // sign at shutter open decides for the whole shutter).
            let flip = keys[0].mirrors(a);
            let corners = if flip { [a, c, b] } else { [a, b, c] };
            let mut pose = Vec::with_capacity(keys.len());
            let mut seen_area = false;
            for key in &keys {
                let positions = corners.map(|i| key.position(i));
                if !positions.iter().all(|p| p.is_finite()) {
                    return Err(primitive.label.problem("a transformed position is not finite (overflow)"));
                }
                // A key where the triangle has no area (scaled to nothing) keeps a unit
                // normal; the triangle is skipped only if it never has an area.
                let geometric = (positions[1] - positions[0]).cross(positions[2] - positions[0]).try_normalize();
                seen_area |= geometric.is_some();
                let geometric = geometric.unwrap_or(Vec3::Z);
                let normals = corners.map(|i| key.normal(i).unwrap_or(geometric));
                pose.push(TriangleKey { positions, normals });
            }
            if !seen_area {
                self.degenerate_triangles += 1;
                continue;
            }
            let [uvs, second_uvs] = primitive.uvs.each_ref().map(|set| set.as_ref().map(|uv| corners.map(|i| uv[i as usize])));
            // Tangents are vectors of the surface; a mirroring transform flips the
            // bitangent's sign.
            let tangent = |i: u32| keys[0].tangent(i, flip);
            let tangents = primitive.tangents.as_ref().and_then(|_| Some([tangent(corners[0])?, tangent(corners[1])?, tangent(corners[2])?]));
            let TriangleKey { positions, normals } = pose[0];
            let motion = if pose.len() > 1 { pose } else { Vec::new() };
            let colors = primitive.colors.as_ref().map(|file| corners.map(|i| file[i as usize]));
            self.triangles.push(Triangle {
                positions,
                normals,
                uvs: uvs.unwrap_or_default(),
                second_uvs,
                material: primitive.material,
                tangents,
                colors,
                motion,
            });
        }
        Ok(())
    }

    pub(super) fn prepare_mesh(&mut self, mesh: &gltf::Mesh) -> Result<Vec<PreparedPrimitive>> {
        let mesh_name = mesh_label(mesh.index(), mesh.name());
        let mut prepared = Vec::new();
        for primitive in mesh.primitives() {
            let label = mesh_name.child(&format!("primitive {}", primitive.index()), &format!("primitives/{}", primitive.index()));
            let mode = primitive.mode();
            if triangle_count(mode, 3) == 0 {
                self.warnings.push(format!("{label}: mode {} is not a surface; skipped", mode_name(mode)));
                self.skipped_primitives += 1;
                continue;
            }
            let (material, uv_sets) = self.material(primitive.material())?;
            prepared.push(self.prepare_primitive(&primitive, label, mode, material, uv_sets)?);
        }
        Ok(prepared)
    }

    pub(super) fn prepare_primitive(
        &mut self,
        primitive: &gltf::Primitive,
        label: Element,
        mode: Mode,
        material: u32,
        uv_sets: u32,
    ) -> Result<PreparedPrimitive> {
        let buffers = self.buffers;
        let reader = primitive.reader(|buffer| buffers.get(buffer.index()).map(|data| data.0.as_slice()));
        let what = |attribute: &str| label.child(attribute, &if attribute == "indices" { attribute.to_string() } else { format!("attributes/{attribute}") });
        let quantized = self.document.extensions_used().any(|e| e == "KHR_mesh_quantization");
        // The core's types, or KHR_mesh_quantization's where the file uses it; integers that must
        // be normalized (normals and tangents always; texture coordinates without the extension).
        let check_attribute = |accessor: &gltf::Accessor, what: &Element, core: &[(DataType, Dimensions)], extended: &[(DataType, Dimensions)], normalized_ints: bool| {
            let ty = (accessor.data_type(), accessor.dimensions());
            if !quantized && !core.contains(&ty) && extended.contains(&ty) {
                return Err(what.problem(format!("{:?} of {:?} needs KHR_mesh_quantization, which the file does not list in extensionsUsed", ty.1, ty.0)));
            }
            check_accessor(accessor, buffers, what, if quantized { extended } else { core })?;
            if normalized_ints && accessor.data_type() != DataType::F32 && !accessor.normalized() {
                return Err(what.problem("integers here must be normalized"));
            }
            Ok(())
        };

        let position_accessor =
            primitive.get(&Semantic::Positions).ok_or_else(|| label.error(format!("{label} has no POSITION")))?;
        check_attribute(&position_accessor, &what("POSITION"), FLOAT_VEC3, QUANTIZED_POSITION, false)?;
        let vertex_count = position_accessor.count();
        let positions: Vec<Vec3> = read_vectors(&position_accessor, buffers, &what("POSITION"))?.into_iter().map(Vec3::from).collect();
        if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(what("POSITION").error(format!("{label}: vertex {i} has a non-finite position {p}")));
        }

        let normals = match primitive.get(&Semantic::Normals) {
            Some(accessor) => {
                check_attribute(&accessor, &what("NORMAL"), FLOAT_VEC3, QUANTIZED_NORMAL, true)?;
                check_same_count(&accessor, vertex_count, &what("NORMAL"))?;
                let normals: Vec<Vec3> = read_vectors(&accessor, buffers, &what("NORMAL"))?.into_iter().map(Vec3::from).collect();
                let degenerate = normals.iter().filter(|n| n.try_normalize().is_none()).count();
                if degenerate > 0 {
                    self.warnings.push(format!(
                        "{label}: {degenerate} normals are zero or not finite; those corners use the geometric normal"
                    ));
                }
                Some(normals)
            }
            None => None,
        };

        let tangents = match primitive.get(&Semantic::Tangents) {
            Some(accessor) => {
                check_attribute(&accessor, &what("TANGENT"), FLOAT_VEC4, QUANTIZED_TANGENT, true)?;
                check_same_count(&accessor, vertex_count, &what("TANGENT"))?;
                let tangents: Vec<glam::Vec4> = read_vectors(&accessor, buffers, &what("TANGENT"))?.into_iter().map(glam::Vec4::from).collect();
                // Unusable ones (zero, not finite) leave their triangles to the coordinates' frame.
                Some(tangents)
            }
            None => None,
        };
        let colors = match primitive.get(&Semantic::Colors(0)) {
            Some(accessor) => {
                let name = what("COLOR_0");
                check_accessor(&accessor, buffers, &name, COLOR_TYPES)?;
                check_same_count(&accessor, vertex_count, &name)?;
                if accessor.data_type() != DataType::F32 && !accessor.normalized() {
                    return Err(name.problem("integer colours must be normalized"));
                }
                let colors =
                    collect_exact(reader.read_colors(0).map(|c| c.into_rgba_f32()), vertex_count, &name, glam::Vec4::from)?;
                if let Some((i, c)) = colors.iter().enumerate().find(|(_, c)| !(c.is_finite() && c.min_element() >= 0.0)) {
                    return Err(name.problem(format!("vertex {i} has the colour {c}, not finite and non-negative")));
                }
                Some(colors)
            }
            None => None,
        };
        let mut read_uvs = |set: u32| -> Result<Option<Vec<Vec2>>> {
            if uv_sets & 1 << set == 0 {
                return Ok(None);
            }
            let name = what(&format!("TEXCOORD_{set}"));
            let Some(accessor) = primitive.get(&Semantic::TexCoords(set)) else {
                self.warnings.push(format!(
                    "{label}: its material's textures read TEXCOORD_{set}, which the primitive lacks; those \
                     coordinates are zero"
                ));
                return Ok(None);
            };
            check_attribute(&accessor, &name, TEXCOORD_TYPES, QUANTIZED_TEXCOORD, !quantized)?;
            check_same_count(&accessor, vertex_count, &name)?;
            let uvs: Vec<Vec2> = read_vectors(&accessor, buffers, &name)?.into_iter().map(Vec2::from).collect();
            if uvs.iter().any(|uv| !uv.is_finite()) {
                return Err(name.problem("texture coordinates are not finite"));
            }
            Ok(Some(uvs))
        };
        let uvs = [read_uvs(0)?, read_uvs(1)?];

        // Morph targets: displacements, of the types KHR_mesh_quantization allows where the file
        // uses it (positions may be unnormalized integers there, directions normalized ones).
        let mut targets = Vec::new();
        for (t, target) in primitive.morph_targets().enumerate() {
            let attribute = |accessor: Option<gltf::Accessor>, name: &str, extended: &[(DataType, Dimensions)], normalized_ints: bool| -> Result<Option<Vec<Vec3>>> {
                let Some(accessor) = accessor else { return Ok(None) };
                let what = label.child(&format!("morph target {t} {name}"), &format!("targets/{t}/{name}"));
                check_attribute(&accessor, &what, FLOAT_VEC3, extended, normalized_ints)?;
                check_same_count(&accessor, vertex_count, &what)?;
                let values: Vec<Vec3> = read_vectors(&accessor, buffers, &what)?.into_iter().map(Vec3::from).collect();
                if !values.iter().all(|v| v.is_finite()) {
                    return Err(what.problem("displacements must be finite"));
                }
                Ok(Some(values))
            };
            targets.push(MorphTarget {
                positions: attribute(target.positions(), "POSITION", QUANTIZED_TARGET_POSITION, false)?,
                normals: attribute(target.normals(), "NORMAL", QUANTIZED_TARGET_DIRECTION, true)?,
                tangents: attribute(target.tangents(), "TANGENT", QUANTIZED_TARGET_DIRECTION, true)?,
            });
        }
        let influences = self.read_influences(primitive, &label, vertex_count)?;

        let indices: Vec<u32> = match primitive.indices() {
            Some(accessor) => {
                check_accessor(&accessor, buffers, &what("indices"), INDEX_TYPES)?;
                let indices = collect_exact(
                    reader.read_indices().map(|i| i.into_u32()),
                    accessor.count(),
                    &what("indices"),
                    |i| i,
                )?;
                if let Some((k, i)) = indices.iter().enumerate().find(|(_, i)| **i as usize >= vertex_count) {
                    return Err(what("indices").error(format!(
                        "{label}: index {i} (entry {k}) is out of range: the primitive has {vertex_count} vertices"
                    )));
                }
                indices
            }
            // check_accessor bounds vertex_count by u32::MAX.
            None => (0..vertex_count as u32).collect(),
        };

        let triangles: Vec<[u32; 3]> = match mode {
            Mode::TriangleStrip => (0..indices.len().saturating_sub(2))
                .map(|i| {
                    // Every other triangle of a strip is wound the other way round; glTF's
                    // definition keeps them all counter-clockwise.
                    if i % 2 == 0 {
                        [indices[i], indices[i + 1], indices[i + 2]]
                    } else {
                        [indices[i], indices[i + 2], indices[i + 1]]
                    }
                })
                .collect(),
            Mode::TriangleFan => {
                (1..indices.len().saturating_sub(1)).map(|i| [indices[i], indices[i + 1], indices[0]]).collect()
            }
            _ => {
                if !indices.len().is_multiple_of(3) {
                    self.warnings.push(format!(
                        "{label}: {} vertex references are not a multiple of three; the last {} are ignored",
                        indices.len(),
                        indices.len() % 3
                    ));
                }
                indices.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect()
            }
        };
        Ok(PreparedPrimitive { label, positions, normals, uvs, tangents, colors, triangles, material, targets, influences })
    }
}

impl Builder<'_> {
    /// JOINTS_n and WEIGHTS_n, every set the primitive has, as each vertex's joints and weights
    /// (zero weights dropped, the rest scaled to sum to one; a vertex with none stays where the
    /// mesh has it, with a warning).
    fn read_influences(&mut self, primitive: &gltf::Primitive, label: &Element, vertex_count: usize) -> Result<Option<Influences>> {
        let buffers = self.buffers;
        let reader = primitive.reader(|buffer| buffers.get(buffer.index()).map(|data| data.0.as_slice()));
        let mut influences: Option<Influences> = None;
        for set in 0.. {
            let (Some(joints), Some(weights)) = (primitive.get(&Semantic::Joints(set)), primitive.get(&Semantic::Weights(set))) else {
                if primitive.get(&Semantic::Joints(set)).is_some() || primitive.get(&Semantic::Weights(set)).is_some() {
                    return Err(label.problem(format!("JOINTS_{set} and WEIGHTS_{set} come in pairs; one is missing")));
                }
                break;
            };
            let (joint_name, weight_name) = (label.child(&format!("JOINTS_{set}"), &format!("attributes/JOINTS_{set}")), label.child(&format!("WEIGHTS_{set}"), &format!("attributes/WEIGHTS_{set}")));
            check_accessor(&joints, buffers, &joint_name, JOINT_TYPES)?;
            check_accessor(&weights, buffers, &weight_name, WEIGHT_TYPES)?;
            check_same_count(&joints, vertex_count, &joint_name)?;
            check_same_count(&weights, vertex_count, &weight_name)?;
            if weights.data_type() != DataType::F32 && !weights.normalized() {
                return Err(weight_name.problem("integer weights must be normalized"));
            }
            let joints = collect_exact(reader.read_joints(set).map(|j| j.into_u16()), vertex_count, &joint_name, |j| j)?;
            let weights = collect_exact(reader.read_weights(set).map(|w| w.into_f32()), vertex_count, &weight_name, |w| w)?;
            if !weights.iter().flatten().all(|w| w.is_finite() && *w >= 0.0) {
                return Err(weight_name.problem("weights must be finite and not negative"));
            }
            let lists = influences.get_or_insert_with(|| vec![Vec::new(); vertex_count]);
            for ((list, j), w) in lists.iter_mut().zip(joints).zip(weights) {
                list.extend(j.into_iter().zip(w).filter(|(_, w)| *w > 0.0).map(|(j, w)| (j as u32, w)));
            }
        }
        let Some(mut lists) = influences else { return Ok(None) };
        let mut unweighted = 0;
        for list in &mut lists {
            let total: f32 = list.iter().map(|(_, w)| w).sum();
            if total > 0.0 {
                list.iter_mut().for_each(|(_, w)| *w /= total);
            } else {
                unweighted += 1;
            }
        }
        if unweighted > 0 {
            self.warnings.push(format!("{label}: {unweighted} vertices have no joint weight; they stay where the mesh has them"));
        }
        Ok(Some(lists))
    }
}

/// glTF requires every attribute of a primitive to have the same count.
pub(super) fn check_same_count(accessor: &gltf::Accessor, vertex_count: usize, what: &Element) -> Result<()> {
    if accessor.count() != vertex_count {
        return Err(what.problem(format!("{} elements, but POSITION has {vertex_count}", accessor.count())));
    }
    Ok(())
}
