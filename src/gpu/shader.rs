//! WGSL has no includes: this composer expands `#import "lib/x.wgsl"` lines (each file once per
//! composition, imports first) and keeps a line map, so an error in the composed source is
//! reported at `shaders/lib/x.wgsl:42`, not at line 1800 of a blob. Sources are embedded in
//! the binary; `ShaderFiles::from_dir` reads them from disk instead. Code that needs subgroup
//! operations (wgpu's SUBGROUP feature) sits between `#if SUBGROUPS`, `#else` and `#endif` lines,
//! the code for adapters without them after `#else`; `Composed::specialized` keeps one of the two.

use std::borrow::Cow;
use std::collections::HashSet;
use std::path::{Path, PathBuf};

macro_rules! embed {
    ($($path:literal),* $(,)?) => {
        &[$(($path, include_str!(concat!("../../shaders/", $path)))),*]
    };
}

/// Every shader file, by its path under `shaders/`.
pub static EMBEDDED: &[(&str, &str)] = embed![
    "lib/alpha.wgsl",
    "lib/bsdf.wgsl",
    "lib/bvh.wgsl",
    "lib/camera.wgsl",
    "lib/color.wgsl",
    "lib/distribution.wgsl",
    "lib/environment.wgsl",
    "lib/film.wgsl",
    "lib/filter.wgsl",
    "lib/intersect.wgsl",
    "lib/light.wgsl",
    "lib/motion.wgsl",
    "lib/rng.wgsl",
    "lib/sampler.wgsl",
    "lib/sampling.wgsl",
    "lib/scene.wgsl",
    "lib/surface.wgsl",
    "lib/texture.wgsl",
    "lib/words.wgsl",
    "lib/workgroup.wgsl",
    "wavefront/accumulate.wgsl",
    "wavefront/dispatch.wgsl",
    "wavefront/generate_camera_rays.wgsl",
    "wavefront/handle_escaped_rays.wgsl",
    "wavefront/intersect_closest.wgsl",
    "wavefront/megakernel.wgsl",
    "wavefront/prepare_shading.wgsl",
    "wavefront/prepare_tracing.wgsl",
    "wavefront/queue.wgsl",
    "wavefront/shade.wgsl",
    "wavefront/state.wgsl",
    "wavefront/trace_shadow_rays.wgsl",
    "test/bsdf_test.wgsl",
    "test/distribution_test.wgsl",
    "test/film_test.wgsl",
    "test/light_test.wgsl",
    "test/platform_probe.wgsl",
    "test/sampler_bench.wgsl",
    "test/sampler_test.wgsl",
    "test/sampling_test.wgsl",
    "test/texture_test.wgsl",
    "test/trace_test.wgsl",
];

/// Where shader sources come from.
#[derive(Clone, Debug)]
pub enum ShaderFiles {
    Embedded,
    Directory(PathBuf),
}

impl ShaderFiles {
    pub fn from_dir(dir: impl Into<PathBuf>) -> Self {
        ShaderFiles::Directory(dir.into())
    }

    /// The folder the files are named from in messages: the given one, or `shaders` for the
    /// copies of the source tree's built into the binary.
    pub fn folder(&self) -> PathBuf {
        match self {
            ShaderFiles::Embedded => PathBuf::from("shaders"),
            ShaderFiles::Directory(dir) => dir.clone(),
        }
    }

    pub fn read(&self, path: &str) -> Option<Cow<'static, str>> {
        match self {
            ShaderFiles::Embedded => EMBEDDED.iter().find(|(p, _)| *p == path).map(|(_, s)| Cow::Borrowed(*s)),
            ShaderFiles::Directory(dir) => std::fs::read_to_string(dir.join(path)).ok().map(Cow::Owned),
        }
    }
}

/// A composed shader: one WGSL source and, per line, the file and line it came from.
#[derive(Clone, Debug)]
pub struct Composed {
    pub source: String,
    pub line_origins: Vec<(String, u32)>,
    /// Every file that went into it (for hot reload: which pipelines a file change touches).
    pub files: Vec<String>,
    /// Where they were read (`ShaderFiles::folder`).
    pub folder: PathBuf,
}

/// A shader that could not be composed or does not validate, located in its own file (`file`,
/// relative to `folder`, the folder it was read from).
#[derive(Debug, thiserror::Error)]
#[error("{}:{line}:{column}: {message}", folder.join(file).display())]
pub struct ShaderError {
    pub folder: PathBuf,
    pub file: String,
    pub line: u32,
    pub column: u32,
    pub message: String,
}

/// Expands `entry`'s imports, each file once (the first import places it); an import of a file
/// that is still being expanded (a cycle) is an error at that import.
pub fn compose(files: &ShaderFiles, entry: &str) -> Result<Composed, ShaderError> {
    let mut composed = Composed { source: String::new(), line_origins: Vec::new(), files: Vec::new(), folder: files.folder() };
    let mut seen = HashSet::new();
    append(files, entry, None, &mut seen, &mut Vec::new(), &mut composed)?;
    Ok(composed)
}

fn append(
    files: &ShaderFiles,
    path: &str,
    imported_at: Option<(&str, u32)>,
    seen: &mut HashSet<String>,
    open: &mut Vec<String>,
    out: &mut Composed,
) -> Result<(), ShaderError> {
    let (at_file, at_line) = imported_at.unwrap_or((path, 0));
    if let Some(first) = open.iter().position(|p| p == path) {
        let cycle = open[first..].iter().chain([&path.to_string()]).map(String::as_str).collect::<Vec<_>>().join(" -> ");
        return Err(ShaderError { folder: files.folder(), file: at_file.into(), line: at_line, column: 1, message: format!("import cycle: {cycle}") });
    }
    if !seen.insert(path.to_string()) {
        return Ok(());
    }
    let Some(text) = files.read(path) else {
        return Err(ShaderError { folder: files.folder(), file: at_file.into(), line: at_line, column: 1, message: format!("cannot read {}", files.folder().join(path).display()) });
    };
    out.files.push(path.to_string());
    open.push(path.to_string());
    for (i, line) in text.lines().enumerate() {
        let number = i as u32 + 1;
        let trimmed = line.trim();
        if let Some(rest) = trimmed.strip_prefix("#import") {
            let target = rest.trim().trim_matches('"');
            append(files, target, Some((path, number)), seen, open, out)?;
            continue;
        }
        out.source.push_str(line);
        out.source.push('\n');
        out.line_origins.push((path.to_string(), number));
    }
    open.pop();
    Ok(())
}

impl Composed {
    /// Maps a 1-based line of the composed source back to its file and line.
    fn locate(&self, location: Option<naga::SourceLocation>, message: String) -> ShaderError {
        let (line, column) = location.map_or((0, 0), |l| (l.line_number, l.line_position));
        match self.line_origins.get(line.wrapping_sub(1) as usize) {
            Some((file, original)) => ShaderError { folder: self.folder.clone(), file: file.clone(), line: *original, column, message },
            None => ShaderError { folder: self.folder.clone(), file: "<composed>".into(), line, column, message },
        }
    }

    /// The source for an adapter with subgroup operations or without: each `#if SUBGROUPS` block's
    /// first part or its `#else` part, the marker lines dropped (blocks do not nest).
    pub fn specialized(&self, subgroups: bool) -> Result<Composed, ShaderError> {
        let mut out = Composed { source: String::new(), line_origins: Vec::new(), files: self.files.clone(), folder: self.folder.clone() };
        // None outside a block; Some(keep) inside one.
        let mut block: Option<bool> = None;
        for (line, origin) in self.source.lines().zip(&self.line_origins) {
            let marker_error = |message: &str| ShaderError { folder: self.folder.clone(), file: origin.0.clone(), line: origin.1, column: 1, message: message.into() };
            match (line.trim(), block) {
                ("#if SUBGROUPS", None) => block = Some(subgroups),
                // A block's part after #else is kept where its first part is not (one #else).
                ("#else", Some(keep)) if keep == subgroups => block = Some(!subgroups),
                ("#endif", Some(_)) => block = None,
                ("#if SUBGROUPS" | "#else" | "#endif", _) => return Err(marker_error("an #if SUBGROUPS / #else / #endif out of place (blocks do not nest)")),
                (_, Some(false)) => {}
                _ => {
                    out.source.push_str(line);
                    out.source.push('\n');
                    out.line_origins.push(origin.clone());
                }
            }
        }
        if block.is_some() {
            let last = self.line_origins.last().cloned().unwrap_or_default();
            return Err(ShaderError { folder: self.folder.clone(), file: last.0, line: last.1, column: 1, message: "an #if SUBGROUPS block without its #endif".into() });
        }
        Ok(out)
    }

    /// Parses and validates with naga on the host, so errors come with file and line: both
    /// specializations where the source has `#if SUBGROUPS` blocks (returning the module without
    /// subgroup operations), else the source as it is.
    pub fn validate(&self) -> Result<naga::Module, ShaderError> {
        if self.source.lines().any(|l| l.trim() == "#if SUBGROUPS") {
            self.specialized(true)?.validate()?;
            return self.specialized(false)?.validate();
        }
        let module = naga::front::wgsl::parse_str(&self.source)
            .map_err(|e| self.locate(e.location(&self.source), e.message().to_string()))?;
        let mut validator =
            naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::all());
        validator.validate(&module).map_err(|e| {
            let mut message = e.as_inner().to_string();
            let mut source: Option<&dyn std::error::Error> = std::error::Error::source(e.as_inner());
            while let Some(s) = source {
                message.push_str(": ");
                message.push_str(&s.to_string());
                source = s.source();
            }
            self.locate(e.location(&self.source), message)
        })?;
        Ok(module)
    }
}

/// The entry-point files: one per wavefront stage, and the WGSL test harnesses.
pub fn entry_files(files: &ShaderFiles) -> Vec<String> {
    let mut entries: Vec<String> = match files {
        ShaderFiles::Embedded => EMBEDDED.iter().map(|(p, _)| p.to_string()).collect(),
        ShaderFiles::Directory(dir) => list_wgsl(dir),
    };
    entries.retain(|p| {
        files.read(p).is_some_and(|s| s.contains("@compute"))
    });
    entries.sort();
    entries
}

fn list_wgsl(dir: &Path) -> Vec<String> {
    let mut out = Vec::new();
    for sub in ["lib", "wavefront", "test"] {
        if let Ok(read) = std::fs::read_dir(dir.join(sub)) {
            for entry in read.flatten() {
                let name = entry.file_name().to_string_lossy().to_string();
                if name.ends_with(".wgsl") {
                    out.push(format!("{sub}/{name}"));
                }
            }
        }
    }
    out
}
