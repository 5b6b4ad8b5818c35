//! Debian 12's newest lavapipe: Mesa from `bookworm-backports` (25.0.7, where Debian 12's own is
//! 22.3.6; measured 1.5x faster for Strata with the same LLVM 15, docs/perf.md). The suite is added
//! to apt's sources from the Debian archive the machine already uses, then Mesa is installed from it
//! (`apt-get install -t bookworm-backports`, which takes the libdrm2 it needs from there too).
//!
//! The parsing and the decisions are pure functions over file texts, tested below; only
//! [`read_sources`], [`installed_mesa`] and [`install`] touch the machine.

use std::path::Path;
use std::process::Stdio;

use crate::proc::{self, Failure};

pub const CODENAME: &str = "bookworm";
pub const SUITE: &str = "bookworm-backports";
/// The sources file this adds, in deb822 form.
pub const SOURCE_FILE: &str = "/etc/apt/sources.list.d/strata-bookworm-backports.sources";
/// The first Mesa release the backport brings, and what it was measured to buy.
pub const BACKPORT_MAJOR: u32 = 25;
pub const WHAT_IT_BUYS: &str = "1.5x Strata's samples per second on lavapipe, the same LLVM 15 (docs/perf.md)";

/// An apt source: the archive's URI, its suites and the keyring that signs it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Source {
    pub uri: String,
    pub suites: Vec<String>,
    pub signed_by: Option<String>,
}

/// `VERSION_CODENAME` from the text of /etc/os-release.
pub fn codename(os_release: &str) -> Option<&str> {
    os_release.lines().find_map(|l| l.strip_prefix("VERSION_CODENAME=")).map(|v| v.trim().trim_matches('"'))
}

/// The `deb` sources of a deb822 `.sources` file (stanzas separated by blank lines).
pub fn parse_deb822(text: &str) -> Vec<Source> {
    let mut sources = Vec::new();
    for stanza in text.split("\n\n") {
        let field = |name: &str| {
            stanza.lines().filter(|l| !l.starts_with('#')).find_map(|l| {
                let (key, value) = l.split_once(':')?;
                key.trim().eq_ignore_ascii_case(name).then(|| value.trim().to_string())
            })
        };
        let (Some(types), Some(uris), Some(suites)) = (field("Types"), field("URIs"), field("Suites")) else { continue };
        if !types.split_whitespace().any(|t| t == "deb") || field("Enabled").is_some_and(|e| e.eq_ignore_ascii_case("no")) {
            continue;
        }
        for uri in uris.split_whitespace() {
            sources.push(Source { uri: uri.to_string(), suites: suites.split_whitespace().map(str::to_string).collect(), signed_by: field("Signed-By") });
        }
    }
    sources
}

/// The `deb` lines of a one-line-style `.list` file: `deb [options] URI suite components...`.
pub fn parse_list(text: &str) -> Vec<Source> {
    text.lines()
        .filter_map(|line| {
            let line = line.split('#').next()?.trim();
            let rest = line.strip_prefix("deb ")?.trim_start();
            let (options, rest) = match rest.strip_prefix('[') {
                Some(r) => r.split_once(']').map(|(o, r)| (o, r.trim_start()))?,
                None => ("", rest),
            };
            let mut words = rest.split_whitespace();
            let (uri, suite) = (words.next()?, words.next()?);
            let signed_by = options.split_whitespace().find_map(|o| o.strip_prefix("signed-by=")).map(str::to_string);
            Some(Source { uri: uri.to_string(), suites: vec![suite.to_string()], signed_by })
        })
        .collect()
}

/// The archive that serves Debian 12 itself (its suite `bookworm`).
pub fn archive(sources: &[Source]) -> Option<&Source> {
    sources.iter().find(|s| s.suites.iter().any(|x| x == CODENAME))
}

pub fn has_backports(sources: &[Source]) -> bool {
    sources.iter().any(|s| s.suites.iter().any(|x| x == SUITE))
}

/// The deb822 stanza that adds the backports suite from `archive`.
pub fn backports_source(archive: &Source) -> String {
    let mut text = format!("# Added by `cargo xtask driver --backport` (Strata): Mesa's newest lavapipe for Debian 12.\nTypes: deb\nURIs: {}\nSuites: {SUITE}\nComponents: main\n", archive.uri);
    if let Some(key) = &archive.signed_by {
        text += &format!("Signed-By: {key}\n");
    }
    text
}

/// Mesa's upstream (major, minor, patch) from a Debian package version such as
/// "22.3.6-1+deb12u2" or "25.0.7-2~bpo12+1".
pub fn mesa_version(package_version: &str) -> Option<(u32, u32, u32)> {
    let upstream = package_version.split_once(':').map_or(package_version, |(_, v)| v);
    let upstream = upstream.split(['-', '~', '+']).next()?;
    let mut parts = upstream.split('.').map(|p| p.parse::<u32>().ok());
    Some((parts.next()??, parts.next().flatten().unwrap_or(0), parts.next().flatten().unwrap_or(0)))
}

/// Whether a Mesa package of this version is older than the backport.
pub fn older_than_backport(package_version: &str) -> bool {
    mesa_version(package_version).is_some_and(|(major, _, _)| major < BACKPORT_MAJOR)
}

/// Whether this machine runs Debian 12.
pub fn on_bookworm() -> bool {
    std::fs::read_to_string("/etc/os-release").ok().as_deref().and_then(codename) == Some(CODENAME)
}

/// The installed version of `mesa-vulkan-drivers`, if any.
pub fn installed_mesa() -> Option<String> {
    let out = proc::command("dpkg-query").args(["-W", "-f=${Version}", crate::driver::MESA_PACKAGE]).stderr(Stdio::null()).output().ok()?;
    let version = String::from_utf8_lossy(&out.stdout).trim().to_string();
    (out.status.success() && !version.is_empty()).then_some(version)
}

/// Every `deb` source in /etc/apt/sources.list and /etc/apt/sources.list.d.
pub fn read_sources() -> Vec<Source> {
    let mut sources = std::fs::read_to_string("/etc/apt/sources.list").map(|t| parse_list(&t)).unwrap_or_default();
    let mut files: Vec<_> = std::fs::read_dir("/etc/apt/sources.list.d").into_iter().flatten().flatten().map(|e| e.path()).collect();
    files.sort();
    for path in files {
        let Ok(text) = std::fs::read_to_string(&path) else { continue };
        match path.extension().and_then(|e| e.to_str()) {
            Some("sources") => sources.extend(parse_deb822(&text)),
            Some("list") => sources.extend(parse_list(&text)),
            _ => {}
        }
    }
    sources
}

/// What a person runs to do what [`install`] does.
pub fn instructions() -> String {
    format!(
        "sudo cargo xtask driver --backport\n  which adds {SUITE} to apt's sources (from the Debian archive already in use, in {SOURCE_FILE}), then runs\n      apt-get update && apt-get install -y -t {SUITE} {}",
        crate::driver::MESA_PACKAGE
    )
}

/// Adds the backports suite where it is missing, then installs `packages` from it.
pub fn install(packages: &[&str]) -> Result<(), Failure> {
    let sources = read_sources();
    if !has_backports(&sources) {
        let Some(archive) = archive(&sources) else {
            return Err(Failure::new(format!("no apt source for Debian {CODENAME} in /etc/apt/sources.list or /etc/apt/sources.list.d, to add {SUITE} beside"), 1));
        };
        std::fs::write(Path::new(SOURCE_FILE), backports_source(archive)).map_err(|e| Failure::new(format!("{SOURCE_FILE}: {e}"), 1))?;
        println!("xtask: added {SUITE} from {} in {SOURCE_FILE}", archive.uri);
    }
    crate::driver::apt_install(packages, &["-t", SUITE])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codename_is_read_from_os_release() {
        let text = "PRETTY_NAME=\"Debian GNU/Linux 12 (bookworm)\"\nVERSION_ID=\"12\"\nVERSION_CODENAME=bookworm\nID=debian\n";
        assert_eq!(codename(text), Some("bookworm"));
        assert_eq!(codename("ID=arch\n"), None);
    }

    #[test]
    fn sources_of_both_styles_give_the_archive_and_its_key() {
        let deb822 = "Types: deb\n# http://snapshot.debian.org/archive/debian/20250520T000000Z\nURIs: http://deb.debian.org/debian\nSuites: bookworm bookworm-updates\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n\nTypes: deb\nURIs: http://deb.debian.org/debian-security\nSuites: bookworm-security\nComponents: main\n\nTypes: deb-src\nURIs: http://example.org/src\nSuites: bookworm\n";
        let sources = parse_deb822(deb822);
        assert_eq!(sources.len(), 2, "{sources:?}");
        let found = archive(&sources).unwrap();
        assert_eq!(found.uri, "http://deb.debian.org/debian");
        assert!(!has_backports(&sources));
        let stanza = backports_source(found);
        assert!(stanza.contains("URIs: http://deb.debian.org/debian\nSuites: bookworm-backports\nComponents: main\nSigned-By: /usr/share/keyrings/debian-archive-keyring.gpg\n"), "{stanza}");
        assert_eq!(parse_deb822(&stanza), vec![Source { uri: found.uri.clone(), suites: vec![SUITE.into()], signed_by: found.signed_by.clone() }]);

        let list = "# mirror\ndeb [arch=amd64 signed-by=/k.gpg] http://mirror.example/debian bookworm main contrib\ndeb-src http://mirror.example/debian bookworm main\ndeb http://mirror.example/debian bookworm-backports main # already\n";
        let sources = parse_list(list);
        assert_eq!(archive(&sources).map(|s| (s.uri.as_str(), s.signed_by.as_deref())), Some(("http://mirror.example/debian", Some("/k.gpg"))));
        assert!(has_backports(&sources));
        assert!(parse_deb822("Types: deb\nURIs: http://x/debian\nSuites: bookworm\nEnabled: no\n").is_empty());
    }

    #[test]
    fn mesa_versions_are_compared_by_their_upstream_release() {
        assert_eq!(mesa_version("22.3.6-1+deb12u2"), Some((22, 3, 6)));
        assert_eq!(mesa_version("25.0.7-2~bpo12+1"), Some((25, 0, 7)));
        assert_eq!(mesa_version("1:26.1.6-1"), Some((26, 1, 6)));
        assert_eq!(mesa_version("garbage"), None);
        assert!(older_than_backport("22.3.6-1+deb12u2"));
        assert!(!older_than_backport("25.0.7-2~bpo12+1"));
    }
}
