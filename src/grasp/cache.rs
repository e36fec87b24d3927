//! The on-disk grasp cache: one JSON file per (mesh, gripper, parameters, seed),
//! under `$KUMITATE_CACHE`, else `$XDG_CACHE_HOME/kumitate`, else
//! `~/.cache/kumitate`. Numbers are stored at full precision so that a cached
//! set is identical to a freshly planned one. A missing, stale or corrupt
//! entry is simply planned again.

use super::{Grasp, GraspParams, GraspSet, GraspStats, Gripper};
use crate::geometry::Solid;
use crate::math::{na, Point3, Pose, Rotation, Vec3};
use crate::random::fnv1a;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Bumped whenever grasp planning changes its results.
const CACHE_VERSION: u32 = 6;

/// Entries kept in the cache folder; the least recently written go first.
pub const MAX_ENTRIES: usize = 500;

#[derive(Serialize, Deserialize)]
struct CachedSet {
    version: u32,
    key: String,
    /// [`content_checksum`] of the rest: an entry edited in any way (grasps
    /// reordered, numbers changed, the list emptied) is planned again.
    checksum: String,
    stats: GraspStats,
    grasps: Vec<CachedGrasp>,
}

/// A checksum of everything an entry says: its version, key, statistics and
/// grasps as JSON (f64 round-trips exactly), hashed with FNV-1a forwards and
/// backwards (128 bits). Not a defence against a forger, a guard against edits.
fn content_checksum(cached: &CachedSet) -> String {
    let content = serde_json::to_string(&(cached.version, &cached.key, &cached.stats, &cached.grasps)).unwrap_or_default();
    let backwards: Vec<u8> = content.bytes().rev().collect();
    format!("{:016x}{:016x}", fnv1a(content.as_bytes()), fnv1a(&backwards))
}

#[derive(Serialize, Deserialize)]
struct CachedGrasp {
    xyz: [f64; 3],
    quat: [f64; 4],
    width: f64,
    contacts: [[f64; 3]; 2],
    normals: [[f64; 3]; 2],
    axis: usize,
    rotation: u32,
    contact_offset: f64,
    friction_margin: f64,
    com_distance: f64,
    quality: f64,
}

impl CachedGrasp {
    /// Finite numbers, a unit quaternion, unit normals and a width the gripper
    /// can hold: anything else is a damaged entry, planned again.
    fn is_plausible(&self, gripper: &Gripper) -> bool {
        let numbers = self.xyz.iter().chain(&self.quat).chain(self.contacts.iter().flatten()).chain(self.normals.iter().flatten());
        let finite = numbers.chain([&self.width, &self.contact_offset, &self.friction_margin, &self.com_distance, &self.quality]).all(|v| v.is_finite());
        let unit = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs() < 1e-6;
        finite && unit(&self.quat) && self.normals.iter().all(|n| unit(n)) && self.width >= gripper.min_width - 1e-9 && self.width <= gripper.max_width() + 1e-9
    }
}

/// The cache folder: `$KUMITATE_CACHE`, else `$XDG_CACHE_HOME/kumitate`, else
/// `$HOME/.cache/kumitate`. As the XDG rule says, a variable that is empty or
/// not an absolute path is ignored, so the cache never lands in the working
/// folder; with none usable there is no cache.
pub fn cache_dir() -> Option<PathBuf> {
    let absolute = |name: &str| std::env::var_os(name).map(PathBuf::from).filter(|p| p.is_absolute());
    absolute("KUMITATE_CACHE")
        .or_else(|| absolute("XDG_CACHE_HOME").map(|d| d.join("kumitate")))
        .or_else(|| absolute("HOME").map(|h| h.join(".cache").join("kumitate")))
}

/// The cache key of a grasp set: the exact mesh, the gripper and the parameters.
pub fn cache_key(solid: &Solid, gripper: &Gripper, params: &GraspParams) -> String {
    let mut bytes = Vec::new();
    for p in &solid.surface.vertices {
        for c in p.iter() {
            bytes.extend_from_slice(&c.to_le_bytes());
        }
    }
    for t in &solid.surface.triangles {
        for i in t {
            bytes.extend_from_slice(&i.to_le_bytes());
        }
    }
    bytes.extend_from_slice(gripper.fingerprint().as_bytes());
    bytes.extend_from_slice(format!("{params:?} v{CACHE_VERSION}").as_bytes());
    format!("{:016x}", fnv1a(&bytes))
}

/// Plans the grasps of `solid`, reading and writing the cache when `use_cache`.
pub fn plan_cached(solid: &Solid, gripper: &Gripper, params: &GraspParams, use_cache: bool) -> GraspSet {
    let key = cache_key(solid, gripper, params);
    let path = cache_dir().map(|d| d.join(format!("grasps-{key}.json")));
    if use_cache {
        if let Some(set) = path.as_ref().and_then(|p| read(p, &key, gripper)) {
            return set;
        }
    }
    let set = super::plan(solid, gripper, params);
    if use_cache {
        if let Some(p) = &path {
            // A cache that cannot be written only costs time next run.
            if write(p, &key, &set).is_ok() {
                if let Some(dir) = p.parent() {
                    prune(dir, MAX_ENTRIES);
                }
            }
        }
    }
    set
}

fn read(path: &PathBuf, key: &str, gripper: &Gripper) -> Option<GraspSet> {
    let text = crate::output::read_regular_text(path, crate::output::limits::CACHE_ENTRY).ok()?;
    let cached: CachedSet = serde_json::from_str(&text).ok()?;
    if cached.version != CACHE_VERSION || cached.key != key || cached.checksum != content_checksum(&cached) || !cached.grasps.iter().all(|g| g.is_plausible(gripper)) {
        return None;
    }
    let v = |a: [f64; 3]| Vec3::new(a[0], a[1], a[2]);
    let grasps = cached
        .grasps
        .into_iter()
        .enumerate()
        .map(|(id, g)| Grasp {
            id,
            tcp: Pose::from_parts(
                na::Translation3::from(v(g.xyz)),
                Rotation::new_unchecked(na::Quaternion::new(g.quat[0], g.quat[1], g.quat[2], g.quat[3])),
            ),
            width: g.width,
            contacts: g.contacts.map(|c| Point3::from(v(c))),
            normals: g.normals.map(v),
            axis: g.axis,
            rotation: g.rotation,
            contact_offset: g.contact_offset,
            friction_margin: g.friction_margin,
            com_distance: g.com_distance,
            quality: g.quality,
        })
        .collect();
    Some(GraspSet::from_grasps(grasps, cached.stats, gripper))
}

fn write(path: &PathBuf, key: &str, set: &GraspSet) -> std::io::Result<()> {
    let a = |v: &Vec3| [v.x, v.y, v.z];
    let mut cached = CachedSet {
        version: CACHE_VERSION,
        key: key.to_string(),
        checksum: String::new(),
        stats: set.stats,
        grasps: set
            .grasps
            .iter()
            .map(|g| {
                let q = g.tcp.rotation.quaternion();
                CachedGrasp {
                    xyz: a(&g.tcp.translation.vector),
                    quat: [q.w, q.i, q.j, q.k],
                    width: g.width,
                    contacts: g.contacts.map(|c| a(&c.coords)),
                    normals: g.normals.map(|n| a(&n)),
                    axis: g.axis,
                    rotation: g.rotation,
                    contact_offset: g.contact_offset,
                    friction_margin: g.friction_margin,
                    com_distance: g.com_distance,
                    quality: g.quality,
                }
            })
            .collect(),
    };
    cached.checksum = content_checksum(&cached);
    crate::output::write_atomically(path, serde_json::to_string(&cached)?.as_bytes())
}

/// Deletes the oldest `grasps-*.json` entries of `dir` beyond `keep` (by
/// modification time, then name, so that ties go the same way every time).
pub fn prune(dir: &std::path::Path, keep: usize) {
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    let mut files: Vec<(std::time::SystemTime, PathBuf)> = entries
        .filter_map(|e| e.ok())
        .map(|e| e.path())
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("grasps-") && n.ends_with(".json")))
        .filter_map(|p| std::fs::metadata(&p).and_then(|m| m.modified()).ok().map(|t| (t, p)))
        .collect();
    if files.len() <= keep {
        return;
    }
    files.sort();
    for (_, path) in &files[..files.len() - keep] {
        let _ = std::fs::remove_file(path);
    }
}
