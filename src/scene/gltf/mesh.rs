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
    /// through the shutter interval where the instance moves.
    pub(super) fn instantiate(&mut self, instance: &MeshInstance) -> Result<()> {
        if !self.meshes.contains_key(&instance.mesh) {
            let mesh = self.document.meshes().nth(instance.mesh).ok_or_else(|| file_error("a node refers to a missing mesh"))?;
            let prepared = self.prepare_mesh(&mesh)?;
            self.meshes.insert(instance.mesh, prepared);
        }
        let keys = motion_keys(&instance.world);
        // Normals transform by the inverse transpose. A mirroring transform (negative
        // determinant) turns counter-clockwise triangles clockwise: swapping two vertices keeps
        // the front face in front (the sign at shutter open decides for the whole shutter).
        let normal_matrix = |m: &Affine3A| {
            let linear = m.matrix3;
            if linear.determinant() != 0.0 { linear.inverse().transpose() } else { Mat3A::ZERO }
        };
        let normal_matrices: Vec<Mat3A> = keys.iter().map(normal_matrix).collect();
        let flip = keys[0].matrix3.determinant() < 0.0;
        for primitive in &self.meshes[&instance.mesh] {
            for &[a, b, c] in &primitive.triangles {
                let corners = if flip { [a, c, b] } else { [a, b, c] };
                let mut pose = Vec::with_capacity(keys.len());
                let mut seen_area = false;
                for (world, normal_matrix) in keys.iter().zip(&normal_matrices) {
                    let positions =
                        corners.map(|i| Vec3::from(world.transform_point3a(primitive.positions[i as usize].into())));
                    if !positions.iter().all(|p| p.is_finite()) {
                        return Err(primitive.label.problem("a transformed position is not finite (overflow)"));
                    }
                    // A key where the triangle has no area (scaled to nothing) keeps a unit
                    // normal; the triangle is skipped only if it never has an area.
                    let geometric = (positions[1] - positions[0]).cross(positions[2] - positions[0]).try_normalize();
                    seen_area |= geometric.is_some();
                    let geometric = geometric.unwrap_or(Vec3::Z);
                    let normals = corners.map(|i| {
                        primitive
                            .normals
                            .as_ref()
                            .and_then(|n| Vec3::from(*normal_matrix * Vec3A::from(n[i as usize])).try_normalize())
                            .unwrap_or(geometric)
                    });
                    pose.push(TriangleKey { positions, normals });
                }
                if !seen_area {
                    self.degenerate_triangles += 1;
                    continue;
                }
                let [uvs, second_uvs] = primitive.uvs.each_ref().map(|set| set.as_ref().map(|uv| corners.map(|i| uv[i as usize])));
                // Tangents are vectors of the surface: they transform by the matrix itself; a
                // mirroring transform flips the bitangent's sign.
                let tangents = primitive.tangents.as_ref().and_then(|file| {
                    let sign = if flip { -1.0 } else { 1.0 };
                    let one = |i: u32| {
                        let t = file[i as usize];
                        let xyz = Vec3::from(keys[0].transform_vector3a(t.truncate().into())).try_normalize()?;
                        (t.w.is_finite() && t.w != 0.0).then(|| xyz.extend(sign * t.w.signum()))
                    };
                    Some([one(corners[0])?, one(corners[1])?, one(corners[2])?])
                });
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
            if primitive.morph_targets().len() > 0 {
                self.warnings.push(format!("{label}: morph targets are ignored (the base shape is used)"));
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

        let position_accessor =
            primitive.get(&Semantic::Positions).ok_or_else(|| label.error(format!("{label} has no POSITION")))?;
        check_accessor(&position_accessor, buffers, &what("POSITION"), FLOAT_VEC3)?;
        let vertex_count = position_accessor.count();
        let positions = collect_exact(reader.read_positions(), vertex_count, &what("POSITION"), Vec3::from)?;
        if let Some((i, p)) = positions.iter().enumerate().find(|(_, p)| !p.is_finite()) {
            return Err(what("POSITION").error(format!("{label}: vertex {i} has a non-finite position {p}")));
        }

        let normals = match primitive.get(&Semantic::Normals) {
            Some(accessor) => {
                check_accessor(&accessor, buffers, &what("NORMAL"), FLOAT_VEC3)?;
                check_same_count(&accessor, vertex_count, &what("NORMAL"))?;
                let normals = collect_exact(reader.read_normals(), vertex_count, &what("NORMAL"), Vec3::from)?;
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
                check_accessor(&accessor, buffers, &what("TANGENT"), FLOAT_VEC4)?;
                check_same_count(&accessor, vertex_count, &what("TANGENT"))?;
                let tangents = collect_exact(reader.read_tangents(), vertex_count, &what("TANGENT"), glam::Vec4::from)?;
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
            check_accessor(&accessor, buffers, &name, TEXCOORD_TYPES)?;
            check_same_count(&accessor, vertex_count, &name)?;
            if accessor.data_type() != DataType::F32 && !accessor.normalized() {
                return Err(name.problem("integer texture coordinates must be normalized"));
            }
            let uvs = collect_exact(reader.read_tex_coords(set).map(|t| t.into_f32()), vertex_count, &name, Vec2::from)?;
            if uvs.iter().any(|uv| !uv.is_finite()) {
                return Err(name.problem("texture coordinates are not finite"));
            }
            Ok(Some(uvs))
        };
        let uvs = [read_uvs(0)?, read_uvs(1)?];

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
        Ok(PreparedPrimitive { label, positions, normals, uvs, tangents, colors, triangles, material })
    }
}

/// glTF requires every attribute of a primitive to have the same count.
pub(super) fn check_same_count(accessor: &gltf::Accessor, vertex_count: usize, what: &Element) -> Result<()> {
    if accessor.count() != vertex_count {
        return Err(what.problem(format!("{} elements, but POSITION has {vertex_count}", accessor.count())));
    }
    Ok(())
}
