// Colour: linear Rec. 709 RGB throughout. Rust twin: src/cpu/color.rs.

// Relative luminance Y of linear Rec. 709 RGB (ITU-R BT.709 weights).
fn luminance(c: vec3f) -> f32 {
    return dot(c, vec3f(0.2126, 0.7152, 0.0722));
}
