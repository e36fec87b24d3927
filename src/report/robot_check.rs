//! `kumitate robot [MODEL] --check`: what kumitate derived from a robot
//! model and what it assumes about it, as text, and the reach of each arm
//! over the robot's table as a picture (reachability.svg).

use crate::output::escape;
use crate::robot::config::{ARM_NAMES, FINGERS_PER_HAND};
use crate::robot::reachability::ReachMap;
use crate::robot::Robot;
use std::fmt::Write;

/// The check as text: groups, TCPs, hands, skipped self-collision pairs, the
/// workspace, each arm's reach, and the assumptions kumitate makes.
pub fn robot_check_text(robot: &Robot, reach: &ReachMap) -> String {
    let srdf = robot.srdf.as_ref().map(|p| format!(" and its SRDF {}", p.display())).unwrap_or_default();
    let mut s = format!("robot {} ({} movable joints, {} links) from {}{srdf}\n", robot.name, robot.model.dof(), robot.model.links.len(), robot.path.display());
    for arm in &robot.arms {
        let joints: Vec<&str> = arm.joints.iter().map(|&j| robot.model.joints[j].name.as_str()).collect();
        let hand = match (robot.grippers.get(&arm.name), robot.stroke(&arm.name)) {
            (Some(fingers), Some(stroke)) => format!("hand {} (stroke {:.0} mm)", fingers.join(" + "), stroke * 1e3),
            _ => "no hand".to_string(),
        };
        let _ = writeln!(s, "group {}: {} joints ({}), TCP {}, {hand}", arm.name, joints.len(), joints.join(", "), robot.model.links[arm.tcp_link].name);
    }
    let skipped: Vec<String> = robot.self_collision_skip.iter().map(|(a, b)| format!("{a}-{b}")).collect();
    let source = if robot.srdf.is_some() { "SRDF" } else { "robot.toml" };
    let _ = writeln!(s, "self-collision: {} link pairs skipped ({source}), besides the pairs a joint connects: {}", skipped.len(), if skipped.is_empty() { "none".into() } else { skipped.join(", ") });
    let t = &robot.workspace.table;
    let a = robot.workspace.assembly.translation.vector;
    let _ = writeln!(s, "workspace: table top at z = {:.0} mm, {:.0} x {:.0} mm centred at ({:.0}, {:.0}) mm; assembly at ({:.0}, {:.0}, {:.0}) mm", t.height * 1e3, t.size[0] * 1e3, t.size[1] * 1e3, t.center[0] * 1e3, t.center[1] * 1e3, a.x * 1e3, a.y * 1e3, a.z * 1e3);
    for (k, (arm, _)) in reach.arms.iter().enumerate() {
        let _ = writeln!(s, "reach of {arm}: {:.0} % of the table ({} points {:.0} mm apart, {:.0} mm above the top, hand pointing down in any of 4 yaws)", 100.0 * reach.fraction(k), reach.xs.len() * reach.ys.len(), reach.spacing * 1e3, reach.height * 1e3);
    }
    let _ = writeln!(s, "assumed: a dual-arm robot with arm groups called {} (checked at load), each hand a parallel-jaw gripper of {FINGERS_PER_HAND} prismatic finger joints, 0 = fully open (checked at load); the robot base at the scene's robot.pose (world origin here); joints outside the groups stay at home", ARM_NAMES.join(" and "));
    s
}

/// The reach map as SVG, seen from above (+x up the page, +y to the left, as
/// from behind the robot): one cell per grid point, coloured by which arms
/// reach it; the assembly frame marked.
pub fn reach_svg(robot: &Robot, reach: &ReachMap) -> String {
    let cell = 12.0;
    let (nx, ny) = (reach.xs.len(), reach.ys.len());
    let (width, height) = (ny as f64 * cell + 20.0, nx as f64 * cell + 60.0);
    let mut s = format!(r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width:.0}" height="{height:.0}" font-family="sans-serif">"#);
    let _ = write!(s, r#"<text x="10" y="18" font-size="13">{}: top-down reach {:.0} mm above the table</text>"#, escape(&robot.name), reach.height * 1e3);
    let colour = |left: bool, right: bool| match (left, right) {
        (true, true) => "#1b9e77",
        (true, false) => "#7570b3",
        (false, true) => "#d95f02",
        (false, false) => "#e8e8e8",
    };
    let reached = |name: &str, ix: usize, iy: usize| reach.arms.iter().find(|(a, _)| a == name).is_some_and(|(_, g)| g[iy][ix]);
    for iy in 0..ny {
        for ix in 0..nx {
            // Rows from far (large x) at the top; +y to the left.
            let (px, py) = (10.0 + (ny - 1 - iy) as f64 * cell, 30.0 + (nx - 1 - ix) as f64 * cell);
            let fill = colour(reached("left", ix, iy), reached("right", ix, iy));
            let _ = write!(s, r#"<rect x="{px:.1}" y="{py:.1}" width="{:.1}" height="{:.1}" fill="{fill}"/>"#, cell - 1.0, cell - 1.0);
        }
    }
    let a = robot.workspace.assembly.translation.vector;
    let fx = |y: f64| 10.0 + (reach.ys[ny - 1] - y) / reach.spacing * cell + 0.5 * cell;
    let fy = |x: f64| 30.0 + (reach.xs[nx - 1] - x) / reach.spacing * cell + 0.5 * cell;
    let _ = write!(s, r##"<circle cx="{:.1}" cy="{:.1}" r="5" fill="none" stroke="#000" stroke-width="2"/>"##, fx(a.y), fy(a.x));
    let legend = [("#1b9e77", "both arms"), ("#7570b3", "left only"), ("#d95f02", "right only"), ("#e8e8e8", "neither")];
    for (k, (c, label)) in legend.iter().enumerate() {
        let x = 10.0 + k as f64 * 90.0;
        let _ = write!(s, r#"<rect x="{x:.0}" y="{:.0}" width="10" height="10" fill="{c}"/><text x="{:.0}" y="{:.0}" font-size="11">{label}</text>"#, height - 20.0, x + 14.0, height - 11.0);
    }
    s.push_str("</svg>\n");
    s
}
