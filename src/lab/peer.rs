//! The same scene in a peer renderer, for throughput and error side by side: Strata's scene
//! written for Mitsuba 3 (a PLY mesh per material and a Python script holding the scene dict),
//! rendered by the script in a Python that has Mitsuba, which prints what it measured as JSON.
//! Only what both render alike is exported: Lambertian materials, triangle area lights, a
//! pinhole camera, the box filter; Mitsuba's samplers by name (independent samples by default,
//! its stratified and low-discrepancy ones to compare best with best).
//!
//! And Embree's own tutorials (Debian's `embree-tools`), for traversal's anchor: its `viewer` and
//! `pathtracer` on its own Cornell box, their rays per second as their benchmark mode counts them.

use super::LabError;
use crate::scene::Scene;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What the script prints: a table per variant and sampler.
#[derive(Debug, serde::Deserialize)]
pub struct PeerResults {
    pub variant: Vec<PeerVariant>,
}

#[derive(Debug, serde::Deserialize)]
pub struct PeerVariant {
    pub name: String,
    /// The Mitsuba sampler it ran with.
    #[serde(default)]
    pub sampler: String,
    /// Why the variant could not run (no LLVM library, say).
    pub error: Option<String>,
    /// Seconds from the script's start (or the previous variant's end) to its first image.
    #[serde(default)]
    pub cold_start: f64,
    #[serde(default)]
    pub threads: u32,
    #[serde(default)]
    pub runs: Vec<PeerRun>,
}

/// One warm render: its sample count (asked for, and as the sampler rounded it), its time, its
/// image (EXR).
#[derive(Debug, serde::Deserialize)]
pub struct PeerRun {
    pub spp: u32,
    #[serde(default)]
    pub actual_spp: Option<u32>,
    pub seconds: f64,
    pub image: PathBuf,
}

impl PeerResults {
    pub fn parse(text: &str) -> Result<PeerResults, LabError> {
        toml::from_str(text).map_err(|e| super::program_error("the Mitsuba script", format!("its output: {e}")))
    }
}

/// What the peer is asked to render.
pub struct PeerRender {
    pub width: u32,
    pub height: u32,
    /// Strata's max depth (0: emitters seen directly); Mitsuba counts the camera segment too.
    pub max_depth: u32,
    /// Sample counts to time, each rendered warm (after a first render that compiles), each
    /// image kept.
    pub spp: Vec<u32>,
    /// Mitsuba variants, e.g. llvm_ad_rgb, scalar_rgb.
    pub variants: Vec<String>,
    /// Mitsuba samplers, each rendered with every variant: independent, stratified, multijitter,
    /// orthogonal, ldsampler (which round the sample count up to what they can stratify).
    pub samplers: Vec<String>,
}

/// Writes the scene and `render.py` under `dir`; returns the script. An error names what the
/// export cannot carry over (a material that is not Lambertian, a texture, a delta light).
pub fn export_mitsuba(scene: &Scene, request: &PeerRender, dir: &Path) -> Result<PathBuf, LabError> {
    std::fs::create_dir_all(dir).map_err(super::file_error(dir))?;
    if !scene.lights.is_empty() || scene.environment != glam::Vec3::ZERO || scene.environment_map.is_some() {
        return Err(LabError::Unsuitable(format!("{}: only area lights carry over to Mitsuba (the scene has punctual lights or an environment)", scene.name)));
    }
    let vector = |v: glam::Vec3| format!("[{}, {}, {}]", v.x, v.y, v.z);
    let mut shapes = String::new();
    for (index, material) in scene.materials.iter().enumerate() {
        let triangles: Vec<_> = scene.triangles.iter().filter(|t| t.material as usize == index).collect();
        if triangles.is_empty() {
            continue;
        }
        let textured = material.base_color_texture.is_some() || material.emissive_texture.is_some();
        if material.metallic != 0.0 || material.specular != 0.0 || material.transmission != 0.0 || textured {
            return Err(LabError::Unsuitable(format!("{}: material {:?} is not Lambertian and untextured, which the Mitsuba export needs", scene.name, material.name)));
        }
        let file = format!("material{index}.ply");
        let mut ply = format!("ply\nformat ascii 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n", 3 * triangles.len());
        let _ = write!(ply, "element face {}\nproperty list uchar int vertex_indices\nend_header\n", triangles.len());
        for p in triangles.iter().flat_map(|t| t.positions) {
            let _ = writeln!(ply, "{} {} {}", p.x, p.y, p.z);
        }
        for i in 0..triangles.len() {
            let _ = writeln!(ply, "3 {} {} {}", 3 * i, 3 * i + 1, 3 * i + 2);
        }
        std::fs::write(dir.join(&file), ply).map_err(super::file_error(&dir.join(&file)))?;
        let emitter = if material.emission != glam::Vec3::ZERO {
            format!(", 'emitter': {{'type': 'area', 'radiance': {{'type': 'rgb', 'value': {}}}}}", vector(material.emission))
        } else {
            String::new()
        };
        let _ = writeln!(
            shapes,
            "    'material{index}': {{'type': 'ply', 'filename': os.path.join(here, '{file}'), 'face_normals': True, 'bsdf': {{'type': 'twosided', 'bsdf': {{'type': 'diffuse', 'reflectance': {{'type': 'rgb', 'value': {}}}}}}}{emitter}}},",
            vector(material.base_color)
        );
    }
    let c = &scene.camera;
    let crate::scene::Projection::Perspective { yfov } = c.projection else {
        return Err(LabError::Unsuitable(format!("{}: the Mitsuba export writes perspective cameras only (this one is orthographic)", scene.name)));
    };
    let target = c.position + c.forward;
    let script = format!(
        r#"# Written by Strata (src/lab/peer.rs): the scene {name:?} for Mitsuba 3, timed. Prints a TOML table
# per variant: the time to the first image (imports, scene load, JIT compilation), and each
# sample count's warm render time and image.
import json, os, sys, time
start = time.perf_counter()
import drjit as dr
import mitsuba as mi
here = os.path.dirname(os.path.abspath(__file__))
for variant, sampler in [(v, s) for v in {variants:?} for s in {samplers:?}]:
    try:
        mi.set_variant(variant)
        # Its warnings (a sample count rounded up to what a sampler stratifies) would go to
        # stdout, among the tables.
        mi.set_log_level(mi.LogLevel.Error)
    except Exception as e:
        print(f"[[variant]]\nname = {{json.dumps(variant)}}\nsampler = {{json.dumps(sampler)}}\nerror = {{json.dumps(str(e))}}\n", flush=True)
        continue
    scene = mi.load_dict({{
    'type': 'scene',
    # Mitsuba's depth counts the camera segment: Strata's {depth} bounces. Russian roulette from
    # the second bounce on, as Strata plays it (Mitsuba's default starts at the fifth surface
    # hit: longer, costlier samples of lower variance).
    'integrator': {{'type': 'path', 'max_depth': {mitsuba_depth}, 'rr_depth': 2}},
    'sensor': {{
        'type': 'perspective', 'fov': {fov}, 'fov_axis': 'y',
        'to_world': mi.ScalarTransform4f().look_at(origin={origin}, target={target}, up={up}),
        'film': {{'type': 'hdrfilm', 'width': {width}, 'height': {height}, 'rfilter': {{'type': 'box'}}, 'pixel_format': 'rgb'}},
        'sampler': {{'type': sampler, 'sample_count': 1}},
    }},
{shapes}    }})
    def timed(spp, seed):
        t = time.perf_counter()
        image = mi.render(scene, spp=spp, seed=seed)
        dr.eval(image)
        dr.sync_thread()
        return time.perf_counter() - t, image
    first, _ = timed(1, 0)
    cold = time.perf_counter() - start
    runs = []
    for i, spp in enumerate({spps:?}):
        # Twice: the first may compile a kernel for this sample count.
        timed(spp, 100 + i)
        seconds, image = timed(spp, 1 + i)
        path = os.path.join(here, f"{{variant}}-{{sampler}}-{{spp}}spp.exr")
        mi.util.write_bitmap(path, image)
        # The count the sampler renders for this one asked for (a square, a prime's square, ...).
        counter = scene.sensors()[0].sampler().fork()
        counter.set_sample_count(spp)
        runs.append({{'spp': spp, 'actual_spp': counter.sample_count(), 'seconds': seconds, 'image': path}})
    print(f"[[variant]]\nname = {{json.dumps(variant)}}\nsampler = {{json.dumps(sampler)}}\ncold_start = {{cold}}\nthreads = {{dr.thread_count()}}", flush=True)
    for run in runs:
        print(f"[[variant.runs]]\nspp = {{run['spp']}}\nactual_spp = {{run['actual_spp']}}\nseconds = {{run['seconds']}}\nimage = {{json.dumps(run['image'])}}", flush=True)
    print(flush=True)
    start = time.perf_counter()
"#,
        name = scene.name,
        variants = request.variants,
        samplers = request.samplers,
        depth = request.max_depth,
        mitsuba_depth = request.max_depth + 1,
        fov = yfov.to_degrees(),
        origin = vector(c.position),
        target = vector(target),
        up = vector(c.up),
        width = request.width,
        height = request.height,
        spps = request.spp,
    );
    let path = dir.join("render.py");
    std::fs::write(&path, script).map_err(super::file_error(&path))?;
    Ok(path)
}

/// Where Debian's `embree-tools` puts the Cornell box its tutorials render.
pub const EMBREE_CORNELL_BOX: &str = "/usr/share/doc/embree3/models/cornell_box.ecs";

/// Embree tutorial `tool` (`viewer`: primary rays, eye-light shading; `pathtracer`: one sample a
/// pixel, paths of up to 8 segments with a shadow ray each) on its Cornell box at `width` x
/// `height`, in its benchmark mode (4 frames skipped, 16 timed): the mean of the timed frames'
/// million rays per second, every closest-hit and shadow ray counted.
pub fn embree_mrays_per_second(tool: &str, width: u32, height: u32) -> Result<f64, LabError> {
    if !Path::new(EMBREE_CORNELL_BOX).is_file() {
        return Err(LabError::Unsuitable(format!("{EMBREE_CORNELL_BOX} is missing (apt-get install embree-tools)")));
    }
    let (w, h) = (width.to_string(), height.to_string());
    let output = std::process::Command::new(tool)
        .args(["-c", EMBREE_CORNELL_BOX, "--size", &w, &h, "--benchmark", "4", "16"])
        .output()
        .map_err(|e| super::program_error(tool, format!("{e} (apt-get install embree-tools)")))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    if !output.status.success() {
        return Err(super::program_error(tool, format!("exited with {}: {}", output.status, String::from_utf8_lossy(&output.stderr).trim())));
    }
    let line = stdout.lines().find_map(|l| l.strip_prefix("BENCHMARK_RENDER_MRAYPS_AVG "));
    line.and_then(|v| v.trim().parse().ok()).ok_or_else(|| super::program_error(tool, "printed no BENCHMARK_RENDER_MRAYPS_AVG line"))
}
