//! The seed scenes, compiled into the binary (`kumitate demo` and `kumitate
//! bench` work wherever the binary is installed): written out into a folder
//! before they are loaded, so that their paths in plan.json can be replayed.

use crate::error::{Error, Result};
use std::path::{Path, PathBuf};

/// The seed scenes' files: path relative to the scenes folder, content.
const FILES: [(&str, &[u8]); 8] = [
    ("soma3.toml", include_bytes!("../../scenes/soma3.toml")),
    ("soma4.toml", include_bytes!("../../scenes/soma4.toml")),
    ("soma5.toml", include_bytes!("../../scenes/soma5.toml")),
    ("switch.toml", include_bytes!("../../scenes/switch.toml")),
    ("fixture.toml", include_bytes!("../../scenes/fixture.toml")),
    ("meshes/switch_base.stl", include_bytes!("../../scenes/meshes/switch_base.stl")),
    ("meshes/switch_button.stl", include_bytes!("../../scenes/meshes/switch_button.stl")),
    ("meshes/switch_capacitor.stl", include_bytes!("../../scenes/meshes/switch_capacitor.stl")),
];

/// Writes the seed scenes into `dir` (replacing files of the same name) and
/// returns `dir`: soma3.toml, soma4.toml, soma5.toml, switch.toml,
/// fixture.toml, meshes/.
pub fn write_seed_scenes(dir: &Path) -> Result<PathBuf> {
    for (name, bytes) in FILES {
        let path = dir.join(name);
        let unchanged = std::fs::read(&path).is_ok_and(|existing| existing == bytes);
        if !unchanged {
            crate::output::write_atomically(&path, bytes).map_err(|e| Error::io(&path, e))?;
        }
    }
    Ok(dir.to_path_buf())
}
