//! The Mitsuba export (`strata bench --only peer`): every triangle in a PLY of its material, a
//! script that Python parses, and what does not carry over refused by name.

use std::path::Path;
use strata::lab::peer::{PeerRender, export_mitsuba};

#[test]
fn the_cornell_box_exports_whole_and_other_materials_are_refused() {
    let scene = strata::scene::load_default(None).unwrap().scene;
    let dir = std::env::temp_dir().join(format!("strata-peer-test-{}", std::process::id()));
    let request = PeerRender { width: 32, height: 32, max_depth: 8, spp: vec![4], variants: vec!["scalar_rgb".into()], samplers: vec!["independent".into(), "ldsampler".into()] };
    let script = export_mitsuba(&scene, &request, &dir).unwrap();
    let mut faces = 0;
    for (index, _) in scene.materials.iter().enumerate() {
        let path = dir.join(format!("material{index}.ply"));
        if let Ok(ply) = std::fs::read_to_string(&path) {
            let count: usize = ply.lines().find_map(|l| l.strip_prefix("element face ")).unwrap().parse().unwrap();
            assert_eq!(ply.lines().filter(|l| l.starts_with("3 ")).count(), count, "{}", path.display());
            faces += count;
        }
    }
    assert_eq!(faces, scene.triangles.len(), "every triangle exported once");
    let text = std::fs::read_to_string(&script).unwrap();
    assert!(text.contains("'max_depth': 9") && text.contains("'emitter'") && text.contains(r#"["independent", "ldsampler"]"#), "{text}");
    let parsed = std::process::Command::new("python3").args(["-c", "import ast, sys; ast.parse(open(sys.argv[1]).read())"]).arg(&script).status();
    if let Ok(status) = parsed {
        assert!(status.success(), "the script does not parse as Python");
    }
    let mut glossy = scene.clone();
    glossy.materials[0].metallic = 1.0;
    let error = export_mitsuba(&glossy, &request, Path::new(&dir)).unwrap_err();
    assert!(matches!(error, strata::lab::LabError::Unsuitable(_)), "{error:?}");
    let error = error.to_string();
    assert!(error.contains("white") && error.contains("not Lambertian"), "{error}");
    std::fs::remove_dir_all(&dir).ok();
}
