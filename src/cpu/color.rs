//! Twin of `shaders/lib/color.wgsl`: linear Rec. 709 RGB throughout.

use glam::Vec3;

/// Relative luminance Y of linear Rec. 709 RGB (ITU-R BT.709 weights).
pub fn luminance(c: Vec3) -> f32 {
    c.dot(Vec3::new(0.2126, 0.7152, 0.0722))
}
