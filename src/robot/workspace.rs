//! The robot's workspace: where its table stands and where it builds the
//! assembly (robot.toml `[workspace]`), the defaults of a scene that omits
//! `[table]` or `[assembly]`; the built-in one below is that of a robot.toml
//! without `[workspace]` (a robot whose root frame lies on the table top),
//! and is used when no robot file can be read (with a warning).

use crate::math::Pose;

/// The horizontal table surface, world frame, metres.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Table {
    /// z of the surface.
    pub height: f64,
    /// x, y of the centre.
    pub center: [f64; 2],
    /// x, y extents.
    pub size: [f64; 2],
}

impl Table {
    /// Whether the point (x, y) lies on the table top, at least `margin` from its edge.
    pub fn contains_xy(&self, x: f64, y: f64, margin: f64) -> bool {
        (x - self.center[0]).abs() <= 0.5 * self.size[0] - margin && (y - self.center[1]).abs() <= 0.5 * self.size[1] - margin
    }
}

/// A table and an assembly pose, world frame, metres.
#[derive(Debug, Clone, Copy)]
pub struct Workspace {
    /// The table surface.
    pub table: Table,
    /// The assembly frame.
    pub assembly: Pose,
}

/// The built-in workspace: table top at z = 0 (the robot's root frame on the
/// table top), 0.8 m deep and 1.2 m wide centred 0.45 m in front (+x) of the
/// robot base, assembly at (0.45, 0, 0).
pub fn builtin() -> Workspace {
    Workspace {
        table: Table { height: 0.0, center: [0.45, 0.0], size: [0.8, 1.2] },
        assembly: Pose::translation(0.45, 0.0, 0.0),
    }
}

/// The `[workspace]` of a robot.toml (table and assembly pose, metres and
/// degrees), without loading the robot itself; [`builtin`] when it has none.
pub fn from_robot_toml(path: &std::path::Path) -> Result<Workspace, String> {
    #[derive(serde::Deserialize)]
    struct File {
        #[serde(default)]
        workspace: Option<Section>,
    }
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct Section {
        table: TableSection,
        assembly: PoseSection,
    }
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct TableSection {
        height: f64,
        center: [f64; 2],
        size: [f64; 2],
    }
    #[derive(serde::Deserialize)]
    #[serde(deny_unknown_fields)]
    struct PoseSection {
        xyz: [f64; 3],
        #[serde(default)]
        rpy: [f64; 3],
    }
    let text = super::bundled::read_robot_file(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let f: File = toml::from_str(&text).map_err(|e| format!("{}: workspace: {}", path.display(), e.message().trim()))?;
    let Some(w) = f.workspace else { return Ok(builtin()) };
    let t = w.table;
    let all = [t.height, t.center[0], t.center[1], t.size[0], t.size[1]].into_iter().chain(w.assembly.xyz).chain(w.assembly.rpy);
    if all.clone().any(|v| !v.is_finite()) || t.size.iter().any(|s| *s <= 0.0) {
        return Err(format!("{}: workspace: numbers must be finite and the table size positive", path.display()));
    }
    Ok(Workspace {
        table: Table { height: t.height, center: t.center, size: t.size },
        assembly: crate::math::pose_from_xyz_rpy(w.assembly.xyz, w.assembly.rpy.map(f64::to_radians)),
    })
}
