//! Skins and morph targets: where an instance's vertices are at each time key. Morph targets
//! displace the mesh's vertices first (weights from the node's animation, else the node, else
//! the mesh); a skin then moves each vertex by its joints' matrices blended by its weights
//! (linear blend skinning, glTF 2.0 section 3.7.3), the skinned node's own transform ignored as
//! glTF asks. Any other instance moves rigidly with its node. Posing is done here on the host,
//! once per time key, for both devices: the renderer reads keyed triangles either way.

use super::*;
use std::borrow::Cow;

/// Displacements of a primitive's vertices (glTF's morph target attributes).
pub(super) struct MorphTarget {
    pub positions: Option<Vec<Vec3>>,
    pub normals: Option<Vec<Vec3>>,
    pub tangents: Option<Vec<Vec3>>,
}

/// Each vertex's joints (indices into its skin's joint list) and their weights, which sum to
/// one (zero weights left out).
pub(super) type Influences = Vec<Vec<(u32, f32)>>;

/// What an instance's node poses its mesh with at each key: morph target weights, and for a
/// skinned node its joints' matrices (the joint's world transform times its inverse bind
/// matrix), else its own world transform.
pub(super) struct InstancePose {
    /// One list per key (a single one holds at every key); empty where the mesh has no targets.
    pub weights: Vec<Vec<f32>>,
    pub placement: Placement,
}

pub(super) enum Placement {
    /// The node's world transform at each key (`motion_keys`).
    Rigid(Vec<Affine3A>),
    /// Per key, each joint's matrix.
    Skinned(Vec<Vec<Affine3A>>),
}

impl InstancePose {
    pub(super) fn keys(&self) -> usize {
        let placement = match &self.placement {
            Placement::Rigid(world) => world.len(),
            Placement::Skinned(joints) => joints.len(),
        };
        placement.max(self.weights.len())
    }
}

/// A primitive's vertices at one key: morphed (in the mesh's space), and each vertex's matrix.
pub(super) struct KeyPose<'a> {
    positions: Cow<'a, [Vec3]>,
    normals: Option<Cow<'a, [Vec3]>>,
    tangents: Option<Cow<'a, [glam::Vec4]>>,
    matrices: Matrices,
}

enum Matrices {
    One { matrix: Affine3A, normal: Mat3A },
    PerVertex { matrices: Vec<Affine3A>, normals: Vec<Mat3A> },
}

/// Normals transform by the inverse transpose (zero where the matrix flattens space).
fn normal_matrix(m: &Affine3A) -> Mat3A {
    let linear = m.matrix3;
    if linear.determinant() != 0.0 { linear.inverse().transpose() } else { Mat3A::ZERO }
}

impl KeyPose<'_> {
    fn matrix(&self, i: usize) -> &Affine3A {
        match &self.matrices {
            Matrices::One { matrix, .. } => matrix,
            Matrices::PerVertex { matrices, .. } => &matrices[i],
        }
    }

    pub(super) fn position(&self, i: u32) -> Vec3 {
        Vec3::from(self.matrix(i as usize).transform_point3a(self.positions[i as usize].into()))
    }

    /// The vertex's unit normal, where the file gives one that survives the transform.
    pub(super) fn normal(&self, i: u32) -> Option<Vec3> {
        let n = Vec3A::from(self.normals.as_ref()?[i as usize]);
        let matrix = match &self.matrices {
            Matrices::One { normal, .. } => normal,
            Matrices::PerVertex { normals, .. } => &normals[i as usize],
        };
        Vec3::from(*matrix * n).try_normalize()
    }

    /// The vertex's unit tangent (a vector of the surface: it transforms by the matrix itself)
    /// and the file's bitangent sign, flipped where `flip`.
    pub(super) fn tangent(&self, i: u32, flip: bool) -> Option<glam::Vec4> {
        let t = self.tangents.as_ref()?[i as usize];
        let xyz = Vec3::from(self.matrix(i as usize).transform_vector3a(t.truncate().into())).try_normalize()?;
        let sign = if flip { -1.0 } else { 1.0 };
        (t.w.is_finite() && t.w != 0.0).then(|| xyz.extend(sign * t.w.signum()))
    }

    /// Whether the vertex's matrix mirrors space (its determinant is negative).
    pub(super) fn mirrors(&self, i: u32) -> bool {
        self.matrix(i as usize).matrix3.determinant() < 0.0
    }
}

/// `base` displaced by each target's `attribute` times its weight.
fn morphed<'a, T: Copy + std::ops::Add<Output = T> + std::ops::Mul<f32, Output = T>>(
    base: &'a [T],
    targets: &[MorphTarget],
    weights: &[f32],
    attribute: impl Fn(&MorphTarget) -> Option<&Vec<T>>,
) -> Cow<'a, [T]> {
    let mut moved: Option<Vec<T>> = None;
    for (target, &w) in targets.iter().zip(weights) {
        if let Some(offsets) = attribute(target).filter(|_| w != 0.0) {
            let values = moved.get_or_insert_with(|| base.to_vec());
            for (v, &d) in values.iter_mut().zip(offsets) {
                *v = *v + d * w;
            }
        }
    }
    moved.map_or(Cow::Borrowed(base), Cow::Owned)
}

/// The primitive's vertices at every key of the instance.
pub(super) fn key_poses<'a>(primitive: &'a PreparedPrimitive, pose: &InstancePose) -> Vec<KeyPose<'a>> {
    (0..pose.keys())
        .map(|k| {
            let weights: &[f32] = if pose.weights.is_empty() { &[] } else { at_key(&pose.weights, k).as_slice() };
            let targets = &primitive.targets;
            let positions = morphed(&primitive.positions, targets, weights, |t| t.positions.as_ref());
            let normals = primitive.normals.as_deref().map(|n| morphed(n, targets, weights, |t| t.normals.as_ref()));
            // Tangent targets displace xyz; w (the bitangent's sign) stays.
            let tangents = primitive.tangents.as_deref().map(|t| {
                if !targets.iter().zip(weights).any(|(target, &w)| w != 0.0 && target.tangents.is_some()) {
                    return Cow::Borrowed(t);
                }
                let xyz: Vec<Vec3> = t.iter().map(|t| t.truncate()).collect();
                match morphed(&xyz, targets, weights, |t| t.tangents.as_ref()) {
                    Cow::Borrowed(_) => Cow::Borrowed(t),
                    Cow::Owned(moved) => Cow::Owned(moved.iter().zip(t).map(|(m, t)| m.extend(t.w)).collect()),
                }
            });
            let matrices = match &pose.placement {
                Placement::Rigid(world) => {
                    let matrix = *at_key(world, k);
                    Matrices::One { matrix, normal: normal_matrix(&matrix) }
                }
                Placement::Skinned(joints) => {
                    let joints = at_key(joints, k);
                    let influences = primitive.influences.as_ref().expect("a skinned instance's primitives carry joints (checked)");
                    let blend = |list: &Vec<(u32, f32)>| {
                        if list.is_empty() {
                            return Affine3A::IDENTITY; // no weight: where the mesh has it
                        }
                        list.iter().fold(Affine3A { matrix3: Mat3A::ZERO, translation: Vec3A::ZERO }, |sum, &(j, w)| {
                            let m = joints[j as usize];
                            Affine3A { matrix3: sum.matrix3 + m.matrix3 * w, translation: sum.translation + m.translation * w }
                        })
                    };
                    let matrices: Vec<Affine3A> = influences.iter().map(blend).collect();
                    let normals = matrices.iter().map(normal_matrix).collect();
                    Matrices::PerVertex { matrices, normals }
                }
            };
            KeyPose { positions, normals, tangents, matrices }
        })
        .collect()
}

impl Builder<'_> {
    /// How `instance`'s node poses its mesh: its morph weights at each key and its placement
    /// (its skin's joint matrices, or its world transform).
    pub(super) fn instance_pose(&self, instance: &MeshInstance, graph_worlds: &[Vec<Affine3A>]) -> Result<InstancePose> {
        let node = self.document.nodes().nth(instance.node).ok_or_else(|| file_error("a mesh instance refers to a missing node"))?;
        let mesh = node.mesh().ok_or_else(|| file_error("a mesh instance's node has no mesh"))?;
        let label = node_label(&node);
        let targets = mesh.primitives().map(|p| p.morph_targets().len()).max().unwrap_or(0);
        let weights = if targets == 0 {
            Vec::new()
        } else {
            let stated = node.weights().or(mesh.weights());
            let rest = match stated {
                Some(w) if w.len() != targets => {
                    return Err(label.problem(format!("{} morph target weights for a mesh of {targets} targets", w.len())));
                }
                Some(w) if !w.iter().all(|x| x.is_finite()) => return Err(label.problem("morph target weights must be finite")),
                Some(w) => w.to_vec(),
                None => vec![0.0; targets],
            };
            match self.animations.get(&instance.node).and_then(|a| a.weights.as_ref().map(|_| a)) {
                Some(animation) if !self.times.is_empty() => {
                    let keyed: Vec<Vec<f32>> = self.times.iter().map(|&t| animation.weights_at(t).unwrap_or_default()).collect();
                    if keyed[0].len() != targets {
                        return Err(label.problem(format!("its animation keys {} morph target weights for a mesh of {targets} targets", keyed[0].len())));
                    }
                    keyed
                }
                _ => vec![rest],
            }
        };
        let placement = match node.skin() {
            None if weights.len() > 1 => {
                // Morphing: every key, the node's transform held where it stays put.
                Placement::Rigid(instance.world.clone())
            }
            None => Placement::Rigid(motion_keys(&instance.world)),
            Some(skin) => Placement::Skinned(self.joint_matrices(&skin, graph_worlds)?),
        };
        Ok(InstancePose { weights, placement })
    }

    /// Each key's joint matrices: the joint's world transform times its inverse bind matrix
    /// (identity where the skin gives none).
    fn joint_matrices(&self, skin: &gltf::Skin, graph_worlds: &[Vec<Affine3A>]) -> Result<Vec<Vec<Affine3A>>> {
        let label = indexed_element("skin", "skins", skin.index(), skin.name());
        let joints: Vec<gltf::Node> = skin.joints().collect();
        if joints.is_empty() {
            return Err(label.problem("it has no joints"));
        }
        let inverse_binds = match skin.inverse_bind_matrices() {
            Some(accessor) => {
                let what = label.child("inverseBindMatrices", "inverseBindMatrices");
                check_accessor(&accessor, self.buffers, &what, &[(DataType::F32, Dimensions::Mat4)])?;
                if accessor.count() < joints.len() {
                    return Err(what.problem(format!("{} matrices for {} joints", accessor.count(), joints.len())));
                }
                let reader = skin.reader(|b| self.buffers.get(b.index()).map(|d| d.0.as_slice()));
                let matrices = collect_exact(reader.read_inverse_bind_matrices(), accessor.count(), &what, |m| Mat4::from_cols_array_2d(&m))?;
                if let Some(k) = matrices.iter().position(|m| !m.is_finite() || (m.row(3) - glam::Vec4::W).abs().max_element() > 1e-5) {
                    return Err(what.problem(format!("matrix {k} is not a finite affine matrix")));
                }
                matrices.into_iter().map(Affine3A::from_mat4).collect()
            }
            None => vec![Affine3A::IDENTITY; joints.len()],
        };
        let worlds: Vec<&Vec<Affine3A>> = joints
            .iter()
            .map(|j| {
                let world = &graph_worlds[j.index()];
                if world.is_empty() {
                    Err(label.problem(format!("joint {} is not in the scene being rendered", node_label(j))))
                } else {
                    Ok(world)
                }
            })
            .collect::<Result<_>>()?;
        let keys = worlds.iter().map(|w| w.len()).max().unwrap_or(1);
        Ok((0..keys).map(|k| worlds.iter().zip(&inverse_binds).map(|(w, ibm)| *at_key(w, k) * *ibm).collect()).collect())
    }
}
