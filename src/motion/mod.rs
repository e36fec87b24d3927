//! Motion planning: OMPL through a private cxx bridge ([`planner`] is the safe
//! API), and the robot with the scene's hand ([`hand`]).

mod ffi;
mod candidate;
pub mod failure;
pub mod hand;
pub mod handover;
pub mod joint_planner;
pub mod overlap;
pub mod planner;
pub mod reach;
pub mod steps;
pub mod timing;
pub mod totg;
pub mod trajectory;

pub use planner::{plan, Outcome, PlanOptions, Planner, Status};

/// The version of the linked OMPL library, e.g. "1.5.2".
pub fn ompl_version() -> String {
    ffi::ompl_version()
}
