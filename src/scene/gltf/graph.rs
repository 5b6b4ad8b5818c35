//! The node hierarchy: transforms, instances, animations keyed through the shutter, and the
//! triangle limit.

use super::*;

/// "kind index \"name\"" (the name where the file gives one), at "/kinds/index".
pub(super) fn indexed_element(kind: &str, array: &str, index: usize, name: Option<&str>) -> Element {
    let pointer = format!("/{array}/{index}");
    match name {
        Some(name) => Element::new(format!("{kind} {index} {name:?}"), pointer),
        None => Element::new(format!("{kind} {index}"), pointer),
    }
}

pub(super) fn mesh_label(index: usize, name: Option<&str>) -> Element {
    indexed_element("mesh", "meshes", index, name)
}

pub(super) fn primitive_element(mesh: usize, name: Option<&str>, primitive: usize) -> Element {
    mesh_label(mesh, name).child(&format!("primitive {primitive}"), &format!("primitives/{primitive}"))
}

pub(super) fn node_label(node: &gltf::Node) -> Element {
    indexed_element("node", "nodes", node.index(), node.name())
}

/// The node's local transform. A matrix must be affine; a quaternion is normalized (glTF asks
/// for unit quaternions, exporters round).
pub(super) fn local_transform(node: &gltf::Node) -> Result<Affine3A> {
    let matrix = match node.transform() {
        gltf::scene::Transform::Matrix { matrix } => {
            let m = Mat4::from_cols_array_2d(&matrix);
            if !m.is_finite() {
                return Err(node_label(node).error(format!("{} has a non-finite matrix", node_label(node))));
            }
            if (m.row(3) - glam::Vec4::W).abs().max_element() > 1e-5 {
                return Err(node_label(node).error(format!("{} has a projective matrix (last row {})", node_label(node), m.row(3))));
            }
            m
        }
        gltf::scene::Transform::Decomposed { translation, rotation, scale } => {
            let q = Quat::from_array(rotation);
            let length = q.length();
            if !(length.is_finite() && length > 1e-6) {
                return Err(node_label(node).error(format!("{} has an invalid rotation quaternion {rotation:?}", node_label(node))));
            }
            let (t, s) = (Vec3::from(translation), Vec3::from(scale));
            if !t.is_finite() || !s.is_finite() {
                return Err(node_label(node).error(format!("{} has a non-finite translation or scale", node_label(node))));
            }
            Mat4::from_scale_rotation_translation(s, q / length, t)
        }
    };
    Ok(Affine3A::from_mat4(matrix))
}

/// The node's local transform at each of `times` (its rest pose, once, where it has no
/// animation or there are no times).
pub(super) fn local_transforms(node: &gltf::Node, animation: Option<&NodeAnimation>, times: &[f32]) -> Result<Vec<Affine3A>> {
    let moves = |a: &&NodeAnimation| a.translation.is_some() || a.rotation.is_some() || a.scale.is_some();
    let Some(animation) = animation.filter(|a| !times.is_empty() && moves(a)) else {
        return Ok(vec![local_transform(node)?]);
    };
    let gltf::scene::Transform::Decomposed { translation, rotation, scale } = node.transform() else {
        return Err(node_label(node).error(format!("{} is animated but has a matrix: glTF animates translation, rotation and scale only", node_label(node))));
    };
    local_transform(node)?; // checks the rest pose
    let rotation = Quat::from_array(rotation).normalize();
    let transforms: Vec<Affine3A> =
        times.iter().map(|&t| animation.transform_at(t, translation.into(), rotation, scale.into())).collect();
    if !transforms.iter().all(|m| m.is_finite()) {
        return Err(node_label(node).error(format!("{}: its animated transform is not finite", node_label(node))));
    }
    Ok(transforms)
}

/// Entry `k` of a list kept per time key, where a single entry holds at every key.
pub(super) fn at_key<T>(list: &[T], k: usize) -> &T {
    &list[k.min(list.len() - 1)]
}

/// The transforms of a child: the parent's at each key times the child's own (a single entry
/// on either side holds at every key).
pub(super) fn compose(parent: &[Affine3A], local: &[Affine3A]) -> Vec<Affine3A> {
    let keys = parent.len().max(local.len());
    let world: Vec<Affine3A> = (0..keys).map(|k| *at_key(parent, k) * *at_key(local, k)).collect();
    // A transform that does not change over the shutter is kept once: its instance stays put.
    if world.iter().all(|m| *m == world[0]) { vec![world[0]] } else { world }
}

/// Walks the scene's node trees depth-first, accumulating world transforms (at each key time
/// of the shutter, for what the animations move). The walk is iterative (a deep hierarchy
/// cannot overflow the stack) and visits each node once: glTF requires the hierarchy to be
/// disjoint trees, and a cycle would otherwise never end. Cameras and lights are posed at
/// shutter open; their own motion is not simulated.
pub(super) fn traverse(
    scene: &gltf::Scene,
    document: &gltf::Document,
    animations: &HashMap<usize, NodeAnimation>,
    times: &[f32],
    warnings: &mut Vec<String>,
) -> Result<SceneGraph> {
    let mut graph = SceneGraph { instances: Vec::new(), cameras: Vec::new(), lights: Vec::new(), node_worlds: vec![Vec::new(); document.nodes().len()] };
    let mut visited = vec![false; document.nodes().len()];
    let mut stack: Vec<(gltf::Node, Vec<Affine3A>)> = scene.nodes().map(|n| (n, vec![Affine3A::IDENTITY])).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        if std::mem::replace(&mut visited[node.index()], true) {
            return Err(node_label(&node).error(format!(
                "{} is reached twice in the node hierarchy (a cycle, or a node with two parents); \
                 glTF requires disjoint trees",
                node_label(&node)
            )));
        }
        let world = compose(&parent, &local_transforms(&node, animations.get(&node.index()), times)?);
        if let Some(mesh) = node.mesh() {
            graph.instances.push(MeshInstance { mesh: mesh.index(), node: node.index(), world: world.clone() });
        }
        graph.node_worlds[node.index()] = world.clone();
        let moving = world.len() > 1;
        if let Some(camera) = node.camera() {
            if moving {
                warnings.push(format!("{} moves while the shutter is open: camera motion is not simulated (it stays where it is at shutter open)", node_label(&node)));
            }
            graph.cameras.push(CameraInstance { camera: camera.index(), node: node.index(), world: world[0] });
        }
        if let Some(light) = node.light() {
            if moving {
                warnings.push(format!("{} moves while the shutter is open: light motion is not simulated (it stays where it is at shutter open)", node_label(&node)));
            }
            graph.lights.push(convert_light(&light, &node, &world[0])?);
        }
        let first_child = stack.len();
        stack.extend(node.children().map(|child| (child, world.clone())));
        stack[first_child..].reverse();
    }
    Ok(graph)
}

/// The transforms a moving instance is keyed at: every key, or only the first and last where
/// the transform moves linearly (then its vertices do too, and one segment is exact).
pub(super) fn motion_keys(world: &[Affine3A]) -> Vec<Affine3A> {
    let last = world.len() - 1;
    if last == 0 {
        return world.to_vec();
    }
    let (first, end) = (Mat4::from(world[0]), Mat4::from(world[last]));
    let scale = first.abs().to_cols_array().into_iter().chain(end.abs().to_cols_array()).fold(1.0f32, f32::max);
    let linear = world.iter().enumerate().all(|(k, m)| {
        let s = k as f32 / last as f32;
        let expected = first * (1.0 - s) + end * s;
        (Mat4::from(*m) - expected).abs().to_cols_array().into_iter().all(|d| d <= 1e-6 * scale)
    });
    if linear { vec![world[0], world[last]] } else { world.to_vec() }
}

pub(super) const ANIMATION_INPUT: &[(DataType, Dimensions)] = &[(DataType::F32, Dimensions::Scalar)];
pub(super) const ROTATION_TYPES: &[(DataType, Dimensions)] = &[
    (DataType::F32, Dimensions::Vec4),
    (DataType::I8, Dimensions::Vec4),
    (DataType::U8, Dimensions::Vec4),
    (DataType::I16, Dimensions::Vec4),
    (DataType::U16, Dimensions::Vec4),
];

pub(super) const WEIGHT_TYPES: &[(DataType, Dimensions)] = &[
    (DataType::F32, Dimensions::Scalar),
    (DataType::I8, Dimensions::Scalar),
    (DataType::U8, Dimensions::Scalar),
    (DataType::I16, Dimensions::Scalar),
    (DataType::U16, Dimensions::Scalar),
];

/// The file's node animations (transforms and morph target weights), all played together on
/// one timeline (glTF viewers that play every animation at once show the same).
pub(super) fn read_animations(document: &gltf::Document, buffers: &[gltf::buffer::Data]) -> Result<HashMap<usize, NodeAnimation>> {
    let mut animations: HashMap<usize, NodeAnimation> = HashMap::new();
    for animation in document.animations() {
        for channel in animation.channels() {
            let label = Element::new(format!("animation {} channel {}", animation.index(), channel.index()), format!("/animations/{}/channels/{}", animation.index(), channel.index()));
            // The gltf crate's validation passes unknown target paths and interpolations, and
            // its accessors unwrap them: they are read from the JSON here.
            let json = &document.as_json().animations[animation.index()];
            let Checked::Valid(property) = json.channels[channel.index()].target.path else {
                return Err(label.problem("the target path is not one glTF knows (translation, rotation, scale or weights)"));
            };
            let sampler = channel.sampler();
            let (input, output) = (sampler.input(), sampler.output());
            check_accessor(&input, buffers, &label.child("input", "sampler"), ANIMATION_INPUT)?;
            let output_types = match property {
                gltf::animation::Property::Rotation => ROTATION_TYPES,
                gltf::animation::Property::MorphTargetWeights => WEIGHT_TYPES,
                _ => FLOAT_VEC3,
            };
            check_accessor(&output, buffers, &label.child("output", "sampler"), output_types)?;
            if output.data_type() != DataType::F32 && !output.normalized() {
                return Err(label.error(format!("{label} output: integer rotations and weights must be normalized")));
            }
            let interpolation = match json.samplers.get(sampler.index()).map(|s| s.interpolation) {
                Some(Checked::Valid(gltf::animation::Interpolation::Step)) => Interpolation::Step,
                Some(Checked::Valid(gltf::animation::Interpolation::Linear)) => Interpolation::Linear,
                Some(Checked::Valid(gltf::animation::Interpolation::CubicSpline)) => Interpolation::CubicSpline,
                _ => return Err(label.problem("the sampler's interpolation is not one glTF knows (STEP, LINEAR or CUBICSPLINE)")),
            };
            let per_key = if interpolation == Interpolation::CubicSpline { 3 } else { 1 };
            let reader = channel.reader(|buffer| buffers.get(buffer.index()).map(|data| data.0.as_slice()));
            let times = collect_exact(reader.read_inputs(), input.count(), &label.child("input", "sampler"), |t| t)?;
            if !times.iter().all(|t| t.is_finite()) || !times.windows(2).all(|w| w[0] < w[1]) {
                return Err(label.problem("key times must be finite and strictly increasing"));
            }
            // Weights: one value per morph target at each key (three with the spline's tangents).
            let per_value = if property == gltf::animation::Property::MorphTargetWeights { output.count() / (per_key * times.len()).max(1) } else { 1 };
            if per_value == 0 || output.count() != per_value * per_key * times.len() {
                return Err(label.problem(format!(
                    "{} output values for {} keys ({per_key} per key expected{})",
                    output.count(),
                    times.len(),
                    if per_value == 1 { "" } else { ", for each morph target" }
                )));
            }
            let what = label.child("output", "sampler");
            let entry = animations.entry(channel.target().node().index()).or_default();
            use gltf::animation::util::ReadOutputs;
            let finite = |ok: bool| if ok { Ok(()) } else { Err(what.problem("values must be finite")) };
            match reader.read_outputs() {
                Some(ReadOutputs::Translations(values)) => {
                    let values = collect_exact(Some(values), output.count(), &what, Vec3::from)?;
                    finite(values.iter().all(|v| v.is_finite()))?;
                    entry.translation = Some(Track { times, values, interpolation });
                }
                Some(ReadOutputs::Scales(values)) => {
                    let values = collect_exact(Some(values), output.count(), &what, Vec3::from)?;
                    finite(values.iter().all(|v| v.is_finite()))?;
                    entry.scale = Some(Track { times, values, interpolation });
                }
                Some(ReadOutputs::Rotations(values)) => {
                    let mut values = collect_exact(Some(values.into_f32()), output.count(), &what, Quat::from_array)?;
                    finite(values.iter().all(|q| q.is_finite()))?;
                    // Unit quaternions, as glTF asks (exporters round): slerp between
                    // unnormalized keys turns at the wrong rate. Spline tangents stay as given.
                    for (i, q) in values.iter_mut().enumerate() {
                        if per_key == 1 || i % 3 == 1 {
                            let v = glam::Vec4::from(*q).try_normalize();
                            let v = v.ok_or_else(|| what.problem(format!("rotation key {} is a zero quaternion", i / per_key)))?;
                            *q = Quat::from_vec4(v);
                        }
                    }
                    entry.rotation = Some(Track { times, values, interpolation });
                }
                Some(ReadOutputs::MorphTargetWeights(values)) => {
                    let values = collect_exact(Some(values.into_f32()), output.count(), &what, |w| w)?;
                    finite(values.iter().all(|w| w.is_finite()))?;
                    // Key-major in the file (every target's value at a key, in turn); a track
                    // per target here.
                    let track = |target: usize| Track { times: times.clone(), values: values.iter().skip(target).step_by(per_value).copied().collect(), interpolation };
                    entry.weights = Some((0..per_value).map(track).collect());
                }
                _ => return Err(what.problem("the accessor data cannot be read")),
            }
        }
    }
    Ok(animations)
}

pub(super) fn triangle_count(mode: Mode, elements: usize) -> usize {
    match mode {
        Mode::Triangles => elements / 3,
        Mode::TriangleStrip | Mode::TriangleFan => elements.saturating_sub(2),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => 0,
    }
}

/// Counts the triangles the scene would produce before any of them is built, so that an
/// instancing bomb fails at once instead of exhausting memory.
pub(super) fn check_triangle_limit(graph: &SceneGraph, document: &gltf::Document) -> Result<()> {
    let mut total: u64 = 0;
    for instance in &graph.instances {
        let Some(mesh) = document.meshes().nth(instance.mesh) else {
            continue;
        };
        for primitive in mesh.primitives() {
            let elements = match primitive.indices() {
                Some(indices) => indices.count(),
                None => primitive.get(&Semantic::Positions).map_or(0, |a| a.count()),
            };
            total = total.saturating_add(triangle_count(primitive.mode(), elements) as u64);
        }
    }
    if total > MAX_TRIANGLES {
        return Err(file_error(format!("the scene has {total} triangles, more than Strata's limit of {MAX_TRIANGLES} (2^27, what the BVH's leaves can address)")));
    }
    Ok(())
}
