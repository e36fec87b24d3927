//! The readable summary `kumitate plan` prints.

use crate::report::plan::PlanReport;
use crate::sim::execute::SimulationReport;
use std::fmt::Write;
use std::path::Path;

/// The order, one line per step, the trajectory and where the outputs are.
pub(super) fn plan_summary(p: &PlanReport, dir: &Path) -> String {
    let mut s = format!("{}: order {}\n", p.scene, p.order.join(" <- "));
    if !p.fixed_parts.is_empty() {
        let _ = writeln!(s, "fixed (held by a fixture at the goal, never moved): {}", p.fixed_parts.join(", "));
    }
    let _ = writeln!(s, "{:<12} {:<6} {:>6} {:>22} {:>8} {:>10}", "part", "arm", "grasp", "direction n_o", "IK pts", "max err mm");
    for st in &p.steps {
        let direction = format!("({:+.2}, {:+.2}, {:+.2})", st.direction[0], st.direction[1], st.direction[2]);
        let _ = writeln!(s, "{:<12} {:<6} {:>6} {:>22} {:>8} {:>10.4}", st.part, st.arm, st.grasp_id, direction, st.ik.waypoints_checked, st.ik.max_position_error_mm);
    }
    let _ = writeln!(s, "trajectory {:.1} s; {} fallbacks recorded", p.trajectory.duration_s, p.fallbacks.len());
    let _ = writeln!(s, "outputs in {}: plan.json, trajectory.csv, joint_trajectory.yaml (ROS 2), scene.xml (mujoco-simulate opens it), sequence.svg, schedule.svg, grasps_*.svg", dir.display());
    s
}

/// The simulation's verdict, one line per step, and whether each of the
/// `fixed` parts stayed at its goal.
pub(super) fn simulation_summary(simulation: &SimulationReport, fixed: &[String], rendered_into: Option<&Path>) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "simulation ({}, {} grasps): {}", simulation.engine, simulation.grasp_model, if simulation.success { "every step verified" } else { "VERIFICATION FAILED" });
    if let Some(t) = simulation.unstable_at_s {
        let _ = writeln!(s, "  the simulation became unstable at {t:.2} s (MuJoCo reset its state) and stopped there");
    }
    for v in &simulation.steps {
        let mut touched = if v.transfer_contacts.is_empty() { String::new() } else { format!("  (touched {} in transfer)", v.transfer_contacts.join(", ")) };
        if !v.robot_contacts.is_empty() {
            touched += &format!("  (robot: {})", v.robot_contacts.join(", "));
        }
        let _ = writeln!(s, "  {:<12} {:>6.2} mm {:>5.2} deg  slip {:>5.2} mm  {}{touched}", v.part, v.position_error_mm, v.orientation_error_deg, v.slip_mm, if v.success { "ok" } else { "FAILED" });
    }
    for name in fixed {
        let disturbed_in: Vec<&str> = simulation.steps.iter().filter(|v| v.disturbed.contains(name)).map(|v| v.part.as_str()).collect();
        let verdict = if disturbed_in.is_empty() { "fixed, undisturbed".to_string() } else { format!("fixed, DISTURBED during {}", disturbed_in.join(", ")) };
        let _ = writeln!(s, "  {name:<12} {verdict}");
    }
    if let Some(dir) = rendered_into {
        let _ = writeln!(s, "rendered: {}/frames/*.png, {}/execution.gif", dir.display(), dir.display());
    }
    s
}

/// The one-line stage report of a simulation.
pub(super) fn simulation_line(elapsed_ms: f64, simulation: &SimulationReport) -> String {
    format!(
        "simulation {:>8.1} ms  {} ({:.0}x real time): {}",
        elapsed_ms,
        if simulation.success { "every step verified" } else { "verification FAILED" },
        simulation.real_time_factor,
        simulation.steps.iter().map(|v| format!("{} {:.2} mm {:.2} deg{}", v.part, v.position_error_mm, v.orientation_error_deg, if v.success { "" } else { " FAIL" })).collect::<Vec<_>>().join(", ")
    )
}

/// The contacts a part does not rest on, per thing it should touch: "0.52 mm
/// off its contact with base" for one, "off 48 of its contacts with base (by
/// 935.16 to 953.64 mm)" for many (a part that fell away misses them all).
fn missing_contacts_sentence(missing: &[crate::sim::seated::MissingContact]) -> Vec<String> {
    let mut by_other: Vec<(&str, Vec<f64>)> = Vec::new();
    for m in missing {
        match by_other.iter_mut().find(|(with, _)| *with == m.with) {
            Some((_, gaps)) => gaps.push(m.gap_mm),
            None => by_other.push((m.with.as_str(), vec![m.gap_mm])),
        }
    }
    by_other
        .into_iter()
        .map(|(with, gaps)| match gaps.as_slice() {
            [gap] => format!("{gap:.2} mm off its contact with {with}"),
            _ => {
                let (lo, hi) = gaps.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &g| (lo.min(g), hi.max(g)));
                format!("off {} of its contacts with {with} (by {lo:.2} to {hi:.2} mm)", gaps.len())
            }
        })
        .collect()
}

/// What failed verification, one entry per failed step (empty when verified).
pub(super) fn verification_failures(simulation: &SimulationReport) -> Vec<String> {
    let mut out: Vec<String> = simulation.unstable_at_s.iter().map(|t| format!("the simulation became unstable at {t:.2} s")).collect();
    for v in simulation.steps.iter().filter(|v| !v.success) {
        let mut why = vec![format!("{:.2} mm and {:.2} deg from its goal", v.position_error_mm, v.orientation_error_deg)];
        if !v.held {
            why.push(format!("slipped {:.2} mm in the hand", v.slip_mm));
        }
        if !v.stable_after_release {
            why.push("moved after release".into());
        }
        if !v.disturbed.is_empty() {
            why.push(format!("disturbed {}", v.disturbed.join(", ")));
        }
        why.extend(missing_contacts_sentence(&v.missing_contacts));
        why.extend(v.correction_failures.iter().cloned());
        out.push(format!("{}: {}", v.part, why.join(", ")));
    }
    if out.is_empty() && !simulation.success {
        out.push(format!("{} of the plan's steps were reached", simulation.steps.len()));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::execute::StepVerdict;

    fn verdict(part: &str, success: bool) -> StepVerdict {
        StepVerdict { part: part.into(), position_error_mm: 3.95, orientation_error_deg: 0.5, held: true, slip_mm: 0.2, stable_after_release: success, disturbed: if success { vec![] } else { vec!["base".into()] }, transfer_contacts: vec![], robot_contacts: vec![], insertion: None, contacts_ok: true, missing_contacts: vec![], largest_contact_gap_mm: 0.0, handover: None, correction_failures: vec![], success }
    }

    #[test]
    fn a_failed_verification_says_which_step_failed_and_why() {
        let report = SimulationReport { engine: "mujoco".into(), grasp_model: "friction", steps: vec![verdict("base", true), verdict("peg", false)], success: false, simulated_s: 1.0, wall_ms: 1.0, unstable_at_s: None, real_time_factor: 1.0, solver: Default::default() };
        assert_eq!(verification_failures(&report), ["peg: 3.95 mm and 0.50 deg from its goal, moved after release, disturbed base"]);
        let unstable = SimulationReport { unstable_at_s: Some(2.5), steps: vec![], ..report };
        assert_eq!(verification_failures(&unstable), ["the simulation became unstable at 2.50 s"]);
    }

    #[test]
    fn missing_contacts_are_summed_up_per_part_they_should_touch() {
        let missing = |with: &str, gap_mm: f64| crate::sim::seated::MissingContact { with: with.into(), normal: [0.0, 0.0, 1.0], gap_mm };
        let mut peg = verdict("peg", false);
        peg.missing_contacts = vec![missing("base", 943.5), missing("table", 1.52), missing("base", 935.16), missing("base", 953.64)];
        let report = SimulationReport { engine: "mujoco".into(), grasp_model: "friction", steps: vec![peg], success: false, simulated_s: 1.0, wall_ms: 1.0, unstable_at_s: None, real_time_factor: 1.0, solver: Default::default() };
        let why = &verification_failures(&report)[0];
        assert!(why.ends_with("off 3 of its contacts with base (by 935.16 to 953.64 mm), 1.52 mm off its contact with table"), "{why}");
    }
}
