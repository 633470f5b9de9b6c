//! A scene's `[output] png = true` writes each plot as PNG beside its SVG.

use talus_scenarios::run::{RunOptions, run};
use talus_scenarios::scene::Scene;

/// A stiff column at rest on the ground, two quasi-static steps.
const COLUMN: &str = r#"
gravity = [0.0, -10.0]

[scene]
name = "column"
description = "A stiff column at rest"

[time]
dt = 1.0
duration = 2.0

[effects]
inertia = "quasi-static"
remeshing = "never"

[[materials]]
name = "rock"
density = 2000.0

[materials.elastic]
young = 1.0e9
poisson = 0.3

[[bodies]]
name = "column"
material = "rock"
spacing = 0.5
polygon = [[0.0, 0.0], [1.0, 0.0], [1.0, 2.0], [0.0, 2.0]]

[[boundaries]]
name = "base"
vertices = [[-5.0, 0.0], [5.0, 0.0]]
contact = { law = "rough" }
"#;

#[test]
fn png_is_written_when_the_scene_asks_for_it() {
    for png in [false, true] {
        let text = format!("{COLUMN}\n[output]\npng = {png}\n");
        let scene = Scene::from_toml_str(&text).unwrap();
        assert_eq!(scene.output.png, png);
        let dir = std::env::temp_dir().join(format!("talus-plots-{}-{png}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        let mut options = RunOptions::new(&dir);
        (options.progress, options.frames) = (false, false);
        run(&scene, &options).unwrap();
        let svg = std::fs::read_to_string(dir.join("kinetic_energy.svg")).unwrap();
        assert!(svg.starts_with("<svg ") && svg.trim_end().ends_with("</svg>"));
        let image = dir.join("kinetic_energy.png");
        assert_eq!(image.exists(), png, "{}", image.display());
        if png {
            let bytes = std::fs::read(&image).unwrap();
            assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n");
            // The IHDR chunk: width and height, big-endian, as the SVG's canvas.
            let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
            let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
            assert!(
                svg.contains(&format!("width=\"{w}\" height=\"{h}\"")),
                "{w} × {h}"
            );
        }
        let _ = std::fs::remove_dir_all(&dir);
    }
    let err = Scene::from_toml_str(&format!("{COLUMN}\n[output]\npng = \"yes\"\n")).unwrap_err();
    assert!(err.to_string().contains("png"), "{err}");
}
