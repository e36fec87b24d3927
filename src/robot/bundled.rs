//! The bundled robots, compiled into the binary so that an installed kumitate
//! works wherever it is copied (no source tree needed): the NEXTAGE (the
//! default) and the UR5e cell. Their files go by
//! pseudo paths under [`BUNDLED_PREFIX`] (plan.json records one as
//! `robot_file`); [`read_robot_file`] reads those from memory and any other
//! path from disk.

use std::path::{Path, PathBuf};

/// The first component of a bundled file's pseudo path.
pub const BUNDLED_PREFIX: &str = "bundled:";

/// The bundled robots' files: pseudo path, content.
const FILES: [(&str, &str); 5] = [
    ("bundled:robots/nextage/robot.toml", include_str!("../../robots/nextage/robot.toml")),
    ("bundled:robots/nextage/nextage.urdf", include_str!("../../robots/nextage/nextage.urdf")),
    ("bundled:robots/ur5e_cell/robot.toml", include_str!("../../robots/ur5e_cell/robot.toml")),
    ("bundled:robots/ur5e_cell/ur5e_cell.urdf", include_str!("../../robots/ur5e_cell/ur5e_cell.urdf")),
    ("bundled:robots/ur5e_cell/ur5e_cell.srdf", include_str!("../../robots/ur5e_cell/ur5e_cell.srdf")),
];

/// The bundled robots' names, the default first (`--robot NAME`, a scene's
/// `[robot] model = "NAME"`).
pub const BUNDLED_ROBOTS: [&str; 2] = ["nextage", "ur5e_cell"];

/// The pseudo path of the default bundled robot's robot.toml.
pub fn bundled_robot_toml() -> PathBuf {
    PathBuf::from(FILES[0].0)
}

/// The pseudo path of the robot.toml of the bundled robot called `name`.
pub fn bundled_robot_named(name: &str) -> Option<PathBuf> {
    BUNDLED_ROBOTS.contains(&name).then(|| PathBuf::from(format!("{BUNDLED_PREFIX}robots/{name}/robot.toml")))
}

/// Whether a robot argument is a bundled robot's name rather than a path:
/// no path separator and no extension.
pub fn is_robot_name(text: &str) -> bool {
    !text.is_empty() && !text.contains(['/', '\\', '.'])
}

/// A robot argument (a bundled robot's name, or a robot.toml path relative
/// to `base`) as the path [`super::Robot::load`] reads; an error names the
/// bundled robots when `text` is an unknown name.
pub fn resolve_robot(text: &str, base: &Path) -> Result<PathBuf, String> {
    if !is_robot_name(text) {
        return Ok(base.join(text));
    }
    bundled_robot_named(text).ok_or_else(|| format!("no bundled robot is called \"{text}\" (bundled: {}; or give a path to a robot.toml)", BUNDLED_ROBOTS.join(", ")))
}

/// The text of a robot file: a bundled one from memory, else from disk.
pub fn read_robot_file(path: &Path) -> std::io::Result<String> {
    let Some(name) = path.to_str().filter(|p| p.starts_with(BUNDLED_PREFIX)) else {
        let limit = if path.extension().is_some_and(|e| e == "urdf") { crate::output::limits::URDF } else { crate::output::limits::TEXT };
        return crate::output::read_regular_text(path, limit);
    };
    FILES
        .iter()
        .find(|(p, _)| *p == name)
        .map(|(_, text)| text.to_string())
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::NotFound, format!("no bundled file is called {name}")))
}
