//! One headless screenshot per Tab mode of the viewer, to look at them:
//! `cargo run -p glint-view --example tab_modes -- [SCENE.toml] [OUT_DIR]` writes
//! `OUT_DIR/mode-N-NAME.png` (default: the built-in scene, the current directory).

use glint_view::app::{Input, Key, Viewer};
use std::path::PathBuf;

fn main() -> Result<(), Box<dyn std::error::Error + Send + Sync>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let scene = args.first().filter(|s| !s.is_empty()).map(PathBuf::from);
    let out = PathBuf::from(args.get(1).map_or(".", String::as_str));
    let mut viewer = Viewer::new(scene.as_deref(), None)?;
    viewer.overlay_in_3d = false;
    for n in 0..5 {
        viewer.frame(0.0);
        let name = viewer.mode().name().replace(' ', "_");
        let path = out.join(format!("mode-{n}-{name}.png"));
        viewer.save(&path)?;
        println!("wrote {}", path.display());
        viewer.handle(Input::Press(Key::NextMode));
    }
    Ok(())
}
