//! KHR_lights_punctual lights and the cameras, and which camera renders.

use super::*;

pub(super) fn light_label(light: &gltf::khr_lights_punctual::Light) -> Element {
    indexed_element("light", "extensions/KHR_lights_punctual/lights", light.index(), light.name())
}

/// KHR_lights_punctual: the light sits at the node's origin and points along its local -Z.
///
/// `range` is ignored: Strata's point and spot lights fall off with the physically based inverse
/// square law, and the extension allows a renderer to ignore the range (it exists to let
/// real-time engines cull lights, at the price of a non-physical cut-off).
pub(super) fn convert_light(
    light: &gltf::khr_lights_punctual::Light,
    node: &gltf::Node,
    world: &Affine3A,
) -> Result<PunctualLight> {
    let light_element = light_label(light);
    let what = || format!("{light_element} on {}", node_label(node));
    let color = Vec3::from(light.color());
    let intensity = light.intensity();
    if !color.is_finite() || color.min_element() < 0.0 || !intensity.is_finite() || intensity < 0.0 {
        return Err(light_element.error(format!("{}: colour and intensity must be finite and non-negative", what())));
    }
    let direction = Vec3::from(world.transform_vector3a(-Vec3A::Z))
        .try_normalize()
        .ok_or_else(|| node_label(node).error(format!("{}: the node's transform is degenerate (no direction)", what())))?;
    let kind = match light.kind() {
        gltf::khr_lights_punctual::Kind::Point => PunctualLightKind::Point,
        gltf::khr_lights_punctual::Kind::Directional => PunctualLightKind::Directional,
        gltf::khr_lights_punctual::Kind::Spot { inner_cone_angle, outer_cone_angle } => {
            let valid = inner_cone_angle >= 0.0
                && inner_cone_angle <= outer_cone_angle
                && outer_cone_angle <= std::f32::consts::FRAC_PI_2;
            if !valid {
                return Err(light_element.error(format!(
                    "{}: spot cone angles must satisfy 0 <= inner <= outer <= pi/2 (inner {inner_cone_angle}, \
                     outer {outer_cone_angle})",
                    what()
                )));
            }
            PunctualLightKind::Spot { inner_cone_angle, outer_cone_angle }
        }
    };
    Ok(PunctualLight {
        name: light.name().map_or_else(|| format!("light {}", light.index()), str::to_owned),
        kind,
        position: Vec3::from(world.translation),
        direction,
        intensity: color * intensity,
    })
}

/// Picks the camera: the one whose camera or node name is `name`, or `camera N` for the glTF
/// camera of index N (how an unnamed one is chosen), else the first camera in traversal order.
/// `None` means the caller should frame the scene.
pub(super) fn select_camera(document: &gltf::Document, cameras: &[CameraInstance], name: Option<&str>) -> Result<Option<Camera>> {
    let json = document.as_json();
    let camera_name = |c: &CameraInstance| json.cameras[c.camera].name.as_deref();
    let node_name = |c: &CameraInstance| json.nodes[c.node].name.as_deref();

    let chosen = match name {
        Some(name) => {
            let by_index = |c: &CameraInstance| name.strip_prefix("camera ").and_then(|n| n.parse::<usize>().ok()) == Some(c.camera);
            let found = cameras.iter().find(|c| camera_name(c) == Some(name) || node_name(c) == Some(name)).or_else(|| cameras.iter().find(|c| by_index(c)));
            match found {
                Some(c) => c,
                None => {
                    let available: Vec<String> = cameras
                        .iter()
                        .map(|c| match (camera_name(c), node_name(c)) {
                            (Some(cam), Some(node)) => format!("{cam:?} (node {node:?})"),
                            (Some(cam), None) => format!("{cam:?}"),
                            (None, Some(node)) => format!("{node:?} (node name)"),
                            (None, None) => {
                                format!("\"camera {}\" (unnamed, on node {})", c.camera, c.node)
                            }
                        })
                        .collect();
                    return Err(file_error(if available.is_empty() {
                        format!("no camera named {name:?}: the scene has no cameras")
                    } else {
                        format!("no camera named {name:?}; available: {}", available.join(", "))
                    }));
                }
            }
        }
        None => match cameras.first() {
            Some(c) => c,
            None => return Ok(None),
        },
    };
    convert_camera(&json.cameras[chosen.camera], chosen).map(Some)
}

/// A camera looking along the node's local -Z with +Y up; the node's scale (and any shear) is
/// removed so the frame is orthonormal (an orthographic camera's size is its xmag and ymag).
pub(super) fn convert_camera(json: &gltf::json::Camera, instance: &CameraInstance) -> Result<Camera> {
    use gltf::json::camera::Type;
    let label = indexed_element("camera", "cameras", instance.camera, json.name.as_deref());
    let positive = |value: f32, what: &str| {
        if value > 0.0 && value.is_finite() { Ok(value) } else { Err(label.problem(format!("{what} {value} must be positive"))) }
    };
    let (projection, aspect_ratio) = match (&json.type_, &json.perspective, &json.orthographic) {
        (Checked::Valid(Type::Perspective), Some(p), _) => {
            if !(p.yfov > 0.0 && p.yfov < std::f32::consts::PI) {
                return Err(label.problem(format!("yfov {} must lie strictly between 0 and pi", p.yfov)));
            }
            (Projection::Perspective { yfov: p.yfov }, p.aspect_ratio.map(|a| positive(a, "aspectRatio")).transpose()?)
        }
        (Checked::Valid(Type::Orthographic), _, Some(o)) => {
            let (xmag, ymag) = (positive(o.xmag, "xmag")?, positive(o.ymag, "ymag")?);
            (Projection::Orthographic { ymag }, Some(xmag / ymag))
        }
        (Checked::Valid(Type::Perspective), None, _) => {
            return Err(label.error(format!("{label} is of type perspective but has no perspective parameters")));
        }
        (Checked::Valid(Type::Orthographic), _, None) => {
            return Err(label.error(format!("{label} is of type orthographic but has no orthographic parameters")));
        }
        (Checked::Invalid, _, _) => return Err(label.error(format!("{label} has an unknown type"))),
    };
    let m = &instance.world;
    let forward = Vec3::from(m.transform_vector3a(-Vec3A::Z)).try_normalize();
    let up = Vec3::from(m.transform_vector3a(Vec3A::Y));
    let frame = forward.and_then(|f| Some((f, f.cross(up).try_normalize()?)));
    let Some((forward, right)) = frame else {
        return Err(label.problem(format!("the transform of node {} is degenerate", instance.node)));
    };
    Ok(Camera {
        name: json.name.clone().unwrap_or_else(|| format!("camera {}", instance.camera)),
        position: Vec3::from(m.translation),
        forward,
        up: right.cross(forward),
        right,
        projection,
        aspect_ratio,
    })
}
