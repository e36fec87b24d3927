//! Robots: URDF loading into an immutable kinematic model ([`model`]), arm
//! groups with forward kinematics and Jacobians ([`arm`]), inverse kinematics
//! ([`ik`]), collision checking ([`collision`], and prepared for one arm
//! group's queries in [`group_collision`]) and the robot.toml description
//! ([`config`]) and the mounting of a parallel-jaw hand ([`hand`]).

pub mod arm;
pub mod bundled;
pub mod collision;
pub mod config;
pub mod group_collision;
pub mod hand;
pub mod ik;
pub mod model;
pub mod reachability;
pub mod srdf;
pub mod workspace;

pub use arm::Arm;
pub use model::{JointKind, KinematicModel};
pub use config::Robot;
pub use hand::{HandBoxGeometry, HandGeometry};
