//! glTF files of skins and morph targets whose posed vertices are known in closed form, built
//! here for the tests of `scene::gltf::pose` (tests/cpu/pose.rs) and the devices' equivalence.

use super::base64;
use glam::{Quat, Vec3};

/// A glTF buffer under construction: each `add` appends an accessor over its own bufferView.
#[derive(Default)]
struct Buffer {
    blob: Vec<u8>,
    views: Vec<String>,
    accessors: Vec<String>,
}

impl Buffer {
    /// Appends `bytes` as an accessor of `count` elements; returns its index.
    fn add(&mut self, bytes: Vec<u8>, component_type: u32, normalized: bool, count: usize, ty: &str, extra: &str) -> usize {
        self.blob.resize(self.blob.len().next_multiple_of(4), 0);
        self.views.push(format!(r#"{{"buffer":0,"byteOffset":{},"byteLength":{}}}"#, self.blob.len(), bytes.len()));
        self.blob.extend(bytes);
        self.accessors.push(format!(
            r#"{{"bufferView":{},"componentType":{component_type},"normalized":{normalized},"count":{count},"type":"{ty}"{extra}}}"#,
            self.views.len() - 1
        ));
        self.accessors.len() - 1
    }

    fn floats(&mut self, values: &[f32], width: usize, ty: &str) -> usize {
        self.add(values.iter().flat_map(|v| v.to_le_bytes()).collect(), 5126, false, values.len() / width, ty, "")
    }

    fn positions(&mut self, points: &[[f32; 3]]) -> usize {
        let (lo, hi) = points.iter().fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| ([0, 1, 2].map(|c| lo[c].min(p[c])), [0, 1, 2].map(|c| hi[c].max(p[c]))));
        let bytes = points.iter().flatten().flat_map(|v| v.to_le_bytes()).collect();
        self.add(bytes, 5126, false, points.len(), "VEC3", &format!(r#","min":{lo:?},"max":{hi:?}"#))
    }

    /// The JSON members "buffers", "bufferViews" and "accessors".
    fn members(&self) -> String {
        format!(
            r#""buffers":[{{"byteLength":{},"uri":"data:application/octet-stream;base64,{}"}}],"bufferViews":[{}],"accessors":[{}]"#,
            self.blob.len(),
            base64(&self.blob),
            self.views.join(","),
            self.accessors.join(",")
        )
    }
}

/// Two quads along x, from x = 0 to 2, bound to joint 0 at the origin and joint 1 at x = 1: the
/// vertices at x = 0 follow joint 0 alone, those at x = 2 joint 1 alone, those at x = 1 half
/// each. Joint 1 turns by `rest_angle` about z in the file (its bind pose is unturned, so its
/// inverse bind matrix is a translation by -1); with `animated`, its rotation is keyed from 0 at
/// t = 0 to 90 degrees at t = 1. The skinned node is moved by (100, 0, 0), which glTF says to
/// ignore.
pub fn skinned_strip(rest_angle: f32, animated: bool) -> String {
    let mut buffer = Buffer::default();
    let points: Vec<[f32; 3]> = (0..3).flat_map(|x| [[x as f32, 0.0, 0.0], [x as f32, 1.0, 0.0]]).collect();
    let position = buffer.positions(&points);
    let normal = buffer.floats(&[0.0, 0.0, 1.0].repeat(6), 3, "VEC3");
    let joints = buffer.add([0u8, 1, 0, 0].repeat(6), 5121, false, 6, "VEC4", "");
    let weights: Vec<f32> = [[1.0, 0.0], [1.0, 0.0], [0.5, 0.5], [0.5, 0.5], [0.0, 1.0], [0.0, 1.0]].iter().flat_map(|[a, b]| [*a, *b, 0.0, 0.0]).collect();
    let weights = buffer.floats(&weights, 4, "VEC4");
    let indices = buffer.add([0u16, 2, 1, 1, 2, 3, 2, 4, 3, 3, 4, 5].iter().flat_map(|i| i.to_le_bytes()).collect(), 5123, false, 12, "SCALAR", "");
    let inverse_binds: Vec<f32> = [glam::Mat4::IDENTITY, glam::Mat4::from_translation(-Vec3::X)].iter().flat_map(|m| m.to_cols_array()).collect();
    let inverse_binds = buffer.floats(&inverse_binds, 16, "MAT4");
    let mut animations = String::new();
    if animated {
        let times = buffer.floats(&[0.0, 1.0], 1, "SCALAR");
        let quarter = Quat::from_rotation_z(std::f32::consts::FRAC_PI_2);
        let rotations = buffer.floats(&[0.0, 0.0, 0.0, 1.0, quarter.x, quarter.y, quarter.z, quarter.w], 4, "VEC4");
        animations = format!(r#","animations":[{{"channels":[{{"sampler":0,"target":{{"node":2,"path":"rotation"}}}}],"samplers":[{{"input":{times},"output":{rotations},"interpolation":"LINEAR"}}]}}]"#);
    }
    let rest = Quat::from_rotation_z(rest_angle);
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0,1]}}],
"nodes":[{{"mesh":0,"skin":0,"translation":[100,0,0]}},{{"name":"root","children":[2]}},{{"name":"tip","translation":[1,0,0],"rotation":[{},{},{},{}]}}],
"skins":[{{"joints":[1,2],"inverseBindMatrices":{inverse_binds}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":{position},"NORMAL":{normal},"JOINTS_0":{joints},"WEIGHTS_0":{weights}}},"indices":{indices}}}]}}],
{}{animations}}}"#,
        rest.x,
        rest.y,
        rest.z,
        rest.w,
        buffer.members()
    )
}

/// Joint 1 turned by `angle` about z at (1, 0, 0): the closed form of a point bound to it alone.
pub fn about_tip(p: Vec3, angle: f32) -> Vec3 {
    Vec3::X + Quat::from_rotation_z(angle) * (p - Vec3::X)
}

/// A unit quad facing +z, its tangents +x, with two morph targets: target 0 lifts every vertex by
/// (0, 0, 1), tilts its normal by (1, 0, 0) and turns its tangent by (0, 1, 0); target 1 moves
/// vertex 0 by (1, 0, 0). `weights` is the JSON
/// of the mesh's and node's weights; `animation`, where given, keys the node's weights (the
/// interpolation, its key times and its output values).
pub fn morphing_quad(members: &str, animation: Option<(&str, &[f32], &[f32])>) -> String {
    let mut buffer = Buffer::default();
    let position = buffer.positions(&[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]]);
    let normal = buffer.floats(&[0.0, 0.0, 1.0].repeat(4), 3, "VEC3");
    let tangent = buffer.floats(&[1.0, 0.0, 0.0, 1.0].repeat(4), 4, "VEC4");
    let lift = buffer.positions(&[[0.0, 0.0, 1.0]; 4]);
    let tilt = buffer.floats(&[1.0, 0.0, 0.0].repeat(4), 3, "VEC3");
    let turn = buffer.floats(&[0.0, 1.0, 0.0].repeat(4), 3, "VEC3");
    let slide = buffer.positions(&[[1.0, 0.0, 0.0], [0.0; 3], [0.0; 3], [0.0; 3]]);
    let indices = buffer.add([0u16, 1, 2, 0, 2, 3].iter().flat_map(|i| i.to_le_bytes()).collect(), 5123, false, 6, "SCALAR", "");
    let animations = match animation {
        Some((interpolation, times, values)) => {
            let (input, output) = (buffer.floats(times, 1, "SCALAR"), buffer.floats(values, 1, "SCALAR"));
            format!(r#","animations":[{{"channels":[{{"sampler":0,"target":{{"node":0,"path":"weights"}}}}],"samplers":[{{"input":{input},"output":{output},"interpolation":"{interpolation}"}}]}}]"#)
        }
        None => String::new(),
    };
    format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],
"nodes":[{{"mesh":0{members}}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":{position},"NORMAL":{normal},"TANGENT":{tangent}}},"indices":{indices},
  "targets":[{{"POSITION":{lift},"NORMAL":{tilt},"TANGENT":{turn}}},{{"POSITION":{slide}}}]}}]{mesh_weights}}}],
{}{animations}}}"#,
        buffer.members(),
        mesh_weights = r#","weights":[0.5,0.25]"#,
    )
}
