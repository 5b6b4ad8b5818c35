//! Image-based environments: a latitude-longitude (equirectangular) map of radiance from an EXR
//! file, seen by rays that leave the scene and sampled as a light (`shaders/lib/environment.wgsl`).
//! Row 0 is straight up (+y), the image centre looks along -z (where a glTF camera looks by
//! default), and u grows toward +x: direction (sin theta sin phi, cos theta, -sin theta cos phi)
//! with theta = pi v and phi = 2 pi (u - 1/2).

use super::SceneError;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, PartialEq)]
pub struct EnvironmentMap {
    pub source: PathBuf,
    pub width: u32,
    pub height: u32,
    /// Linear RGB radiance, row-major from the top row (alpha unused).
    pub texels: Vec<[f32; 4]>,
}

impl EnvironmentMap {
    /// Reads an EXR file; every texel must be finite and non-negative (radiance).
    pub fn load(path: &Path) -> Result<EnvironmentMap, SceneError> {
        let image = crate::image::read_exr(path).map_err(|e| SceneError::new(path, format!("cannot read the environment map: {}", e.message)))?;
        let map = EnvironmentMap {
            source: path.to_path_buf(),
            width: image.width,
            height: image.height,
            texels: image.pixels.iter().map(|p| [p[0], p[1], p[2], 0.0]).collect(),
        };
        map.check()?;
        Ok(map)
    }

    pub fn check(&self) -> Result<(), SceneError> {
        if self.width == 0 || self.height == 0 || self.texels.len() != (self.width * self.height) as usize {
            return Err(SceneError::new(&self.source, format!("the environment map is {}x{} with {} texels", self.width, self.height, self.texels.len())));
        }
        if let Some(i) = self.texels.iter().position(|t| t[..3].iter().any(|c| !(c.is_finite() && *c >= 0.0))) {
            let (x, y) = (i as u32 % self.width, i as u32 / self.width);
            return Err(SceneError::new(
                &self.source,
                format!("the environment map's texel ({x}, {y}) is {:?}: radiance must be finite and non-negative", &self.texels[i][..3]),
            ));
        }
        Ok(())
    }
}
