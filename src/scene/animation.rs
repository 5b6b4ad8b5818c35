//! Keyframe animation of a node's translation, rotation, scale and morph target weights,
//! evaluated at any instant as
//! glTF 2.0 defines it (section 3.11 and its appendix C): step, linear (spherical linear for
//! rotations) and cubic Hermite spline interpolation, the first and last keys held outside the
//! keyed interval.

use glam::{Affine3A, Quat, Vec3, Vec4};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Interpolation {
    Step,
    Linear,
    /// Each key holds an in-tangent, a value and an out-tangent.
    CubicSpline,
}

/// A value that can be keyed: interpolated linearly, and as four numbers for the spline.
pub trait Keyframe: Copy {
    fn linear(a: Self, b: Self, s: f32) -> Self;
    fn to_vec4(self) -> Vec4;
    fn from_vec4(v: Vec4) -> Self;
}

impl Keyframe for Vec3 {
    fn linear(a: Self, b: Self, s: f32) -> Self {
        a.lerp(b, s)
    }
    fn to_vec4(self) -> Vec4 {
        self.extend(0.0)
    }
    fn from_vec4(v: Vec4) -> Self {
        v.truncate()
    }
}

/// A morph target's weight.
impl Keyframe for f32 {
    fn linear(a: Self, b: Self, s: f32) -> Self {
        a + (b - a) * s
    }
    fn to_vec4(self) -> Vec4 {
        Vec4::new(self, 0.0, 0.0, 0.0)
    }
    fn from_vec4(v: Vec4) -> Self {
        v.x
    }
}

impl Keyframe for Quat {
    fn linear(a: Self, b: Self, s: f32) -> Self {
        a.slerp(b, s)
    }
    fn to_vec4(self) -> Vec4 {
        Vec4::from(self)
    }
    /// The spline's result is renormalized (glTF asks for it).
    fn from_vec4(v: Vec4) -> Self {
        Quat::from_vec4(v.normalize_or(Vec4::W))
    }
}

/// Keys at strictly increasing times.
#[derive(Clone, Debug, PartialEq)]
pub struct Track<T> {
    pub times: Vec<f32>,
    /// One value per key; three per key (in-tangent, value, out-tangent) for a cubic spline.
    pub values: Vec<T>,
    pub interpolation: Interpolation,
}

impl<T: Keyframe> Track<T> {
    fn value(&self, key: usize) -> T {
        match self.interpolation {
            Interpolation::CubicSpline => self.values[3 * key + 1],
            _ => self.values[key],
        }
    }

    /// The value at `time`.
    pub fn sample(&self, time: f32) -> T {
        let last = self.times.len() - 1;
        if time <= self.times[0] {
            return self.value(0);
        }
        if time >= self.times[last] {
            return self.value(last);
        }
        let k = self.times.partition_point(|&t| t <= time) - 1;
        let dt = self.times[k + 1] - self.times[k];
        let s = (time - self.times[k]) / dt;
        match self.interpolation {
            Interpolation::Step => self.value(k),
            Interpolation::Linear => T::linear(self.value(k), self.value(k + 1), s),
            Interpolation::CubicSpline => {
                let (s2, s3) = (s * s, s * s * s);
                let p0 = self.value(k).to_vec4();
                let m0 = self.values[3 * k + 2].to_vec4() * dt;
                let p1 = self.value(k + 1).to_vec4();
                let m1 = self.values[3 * (k + 1)].to_vec4() * dt;
                T::from_vec4(
                    (2.0 * s3 - 3.0 * s2 + 1.0) * p0
                        + (s3 - 2.0 * s2 + s) * m0
                        + (-2.0 * s3 + 3.0 * s2) * p1
                        + (s3 - s2) * m1,
                )
            }
        }
    }
}

/// A node's animated properties; the others keep the node's own values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct NodeAnimation {
    pub translation: Option<Track<Vec3>>,
    pub rotation: Option<Track<Quat>>,
    pub scale: Option<Track<Vec3>>,
    /// One track per morph target of the node's mesh, on one timeline.
    pub weights: Option<Vec<Track<f32>>>,
}

impl NodeAnimation {
    /// The local transform at `time` of a node whose rest pose is (translation, rotation, scale).
    pub fn transform_at(&self, time: f32, translation: Vec3, rotation: Quat, scale: Vec3) -> Affine3A {
        let t = self.translation.as_ref().map_or(translation, |k| k.sample(time));
        let r = self.rotation.as_ref().map_or(rotation, |k| k.sample(time).normalize());
        let s = self.scale.as_ref().map_or(scale, |k| k.sample(time));
        Affine3A::from_scale_rotation_translation(s, r, t)
    }

    /// The morph target weights at `time`, where they are animated.
    pub fn weights_at(&self, time: f32) -> Option<Vec<f32>> {
        Some(self.weights.as_ref()?.iter().map(|track| track.sample(time)).collect())
    }
}
