//! Linear-algebra aliases (parry's nalgebra is the one type everywhere), pose
//! conventions and numeric tolerances.
//!
//! Frames: right-handed, +z up. All internal lengths are metres, angles radians.

pub use parry3d_f64::na;

pub mod nnls;

/// A point in 3-D space, metres.
pub type Point3 = na::Point3<f64>;
/// A vector in 3-D space.
pub type Vec3 = na::Vector3<f64>;
/// A 3x3 matrix (rotations, inertia tensors).
pub type Mat3 = na::Matrix3<f64>;
/// A rigid transform (rotation + translation, metres): the pose of a frame in another.
pub type Pose = na::Isometry3<f64>;
/// A unit quaternion rotation.
pub type Rotation = na::UnitQuaternion<f64>;

/// Rotation from roll, pitch, yaw (radians) with URDF's fixed-axis convention:
/// R = Rz(yaw) * Ry(pitch) * Rx(roll).
pub fn rotation_from_rpy(roll: f64, pitch: f64, yaw: f64) -> Rotation {
    // nalgebra's from_euler_angles is exactly the URDF convention (tested against
    // the explicit product in tests/math.rs).
    Rotation::from_euler_angles(roll, pitch, yaw)
}

/// A pose from a translation and roll, pitch, yaw (URDF convention).
pub fn pose_from_xyz_rpy(xyz: [f64; 3], rpy: [f64; 3]) -> Pose {
    Pose::from_parts(na::Translation3::new(xyz[0], xyz[1], xyz[2]), rotation_from_rpy(rpy[0], rpy[1], rpy[2]))
}

/// Quaternion components in the order w, x, y, z (the order of every JSON output).
pub fn quat_wxyz(rotation: &Rotation) -> [f64; 4] {
    let q = rotation.quaternion();
    [q.w, q.i, q.j, q.k]
}

/// Rounds for stable, readable JSON: 1e-9 m is far below any tolerance we use.
pub fn round9(x: f64) -> f64 {
    let r = (x * 1e9).round() / 1e9;
    if r == 0.0 {
        0.0
    } else {
        r
    }
}

/// A vector rounded with [`round9`], as an array.
pub fn rounded(v: &Vec3) -> [f64; 3] {
    [round9(v.x), round9(v.y), round9(v.z)]
}

/// A pose as written in every JSON document: metres and a unit quaternion (w, x, y, z).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PoseJson {
    /// Translation, metres.
    pub xyz: [f64; 3],
    /// Unit quaternion, w first.
    pub quat: [f64; 4],
}

impl From<&Pose> for PoseJson {
    fn from(pose: &Pose) -> Self {
        let q = quat_wxyz(&pose.rotation);
        PoseJson { xyz: rounded(&pose.translation.vector), quat: [round9(q[0]), round9(q[1]), round9(q[2]), round9(q[3])] }
    }
}

impl PoseJson {
    /// The pose, normalising the quaternion.
    pub fn to_pose(&self) -> Pose {
        let [w, x, y, z] = self.quat;
        Pose::from_parts(
            na::Translation3::new(self.xyz[0], self.xyz[1], self.xyz[2]),
            Rotation::from_quaternion(na::Quaternion::new(w, x, y, z)),
        )
    }
}

/// The angle between two vectors in radians, in [0, pi].
pub fn angle_between(a: &Vec3, b: &Vec3) -> f64 {
    let (na, nb) = (a.norm(), b.norm());
    if na == 0.0 || nb == 0.0 {
        return 0.0;
    }
    (a.dot(b) / (na * nb)).clamp(-1.0, 1.0).acos()
}

/// Some unit vector perpendicular to `v` (deterministic: built from the axis
/// along which `v` is smallest).
pub fn any_perpendicular(v: &Vec3) -> Vec3 {
    let a = v.abs();
    let helper = if a.x <= a.y && a.x <= a.z {
        Vec3::x()
    } else if a.y <= a.z {
        Vec3::y()
    } else {
        Vec3::z()
    };
    v.cross(&helper).normalize()
}

/// A number as a message shows it: plain when it is of everyday size, else in
/// exponent form (1e300 m is "1e300", not three hundred digits).
pub fn readable(v: f64) -> String {
    if v == 0.0 || !v.is_finite() || (1e-3..1e6).contains(&v.abs()) {
        return format!("{v}");
    }
    // Four significant digits, trailing zeros dropped: 3.0000385e7 is "3e7".
    let text = format!("{v:.3e}");
    match text.split_once('e') {
        Some((mantissa, exponent)) if mantissa.contains('.') => format!("{}e{exponent}", mantissa.trim_end_matches('0').trim_end_matches('.')),
        _ => text,
    }
}

