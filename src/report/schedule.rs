//! The schedule of a plan as data and as a picture: per arm, the segments it
//! runs (with the step and part they serve) and its gripper events, on the
//! trajectory's clock; `schedule.svg` draws them as a Gantt chart.

use super::plan::StepReport;
use crate::motion::steps::SegmentKind;
use crate::output::escape;
use serde::Serialize;
use std::fmt::Write;

/// plan.json `schedule`: one timeline per arm that moves, arms in the
/// robot's order. Times in seconds from the trajectory's start.
#[derive(Debug, Clone, Serialize)]
pub struct Schedule {
    pub arms: Vec<ArmTimeline>,
    /// The trajectory's duration, s.
    pub duration_s: f64,
    /// "parallel" (both arms at once) or "sequential" (one at a time):
    /// `kumitate plan --schedule`.
    pub mode: &'static str,
}

/// What one arm does, in time order; between its segments it waits. A
/// handover step has segments on both arms' timelines (the giver's pick,
/// pass, handoff, retreat and way home; the taker's approach, regrasp,
/// transfer and insertion).
#[derive(Debug, Clone, Serialize)]
pub struct ArmTimeline {
    pub arm: String,
    pub segments: Vec<TimedSegment>,
    /// Seconds this arm moves (the sum of its segments).
    pub busy_s: f64,
}

/// One segment of one step on an arm's timeline.
#[derive(Debug, Clone, Serialize)]
pub struct TimedSegment {
    /// The step (0-based, in plan.json `steps[]`) and its part.
    pub step: usize,
    pub part: String,
    pub kind: SegmentKind,
    pub start_s: f64,
    pub end_s: f64,
}

/// The schedule of `steps` (plan.json's), for the arms named in `arms`
/// (robot order), over a trajectory of `duration_s`.
pub fn schedule(steps: &[StepReport], arms: &[String], duration_s: f64, mode: &'static str) -> Schedule {
    let arms = arms
        .iter()
        .map(|arm| {
            let mut segments: Vec<TimedSegment> = steps
                .iter()
                .enumerate()
                .flat_map(|(k, s)| s.segments.iter().filter(move |g| &g.arm == arm).map(move |g| TimedSegment { step: k, part: s.part.clone(), kind: g.kind, start_s: g.start_s, end_s: g.end_s }))
                .collect();
            segments.sort_by(|a, b| a.start_s.total_cmp(&b.start_s));
            let busy_s = crate::math::round9(segments.iter().map(|g| g.end_s - g.start_s).sum());
            ArmTimeline { arm: arm.clone(), segments, busy_s }
        })
        .collect();
    Schedule { arms, duration_s, mode }
}

/// Fill colour of a segment kind: gripper actions dark, free motion light,
/// motion with the part in the hand saturated.
fn colour(kind: SegmentKind) -> &'static str {
    match kind {
        SegmentKind::Preshape | SegmentKind::Grasp | SegmentKind::Release => "#333333",
        SegmentKind::Transit => "#a6cee3",
        SegmentKind::Approach | SegmentKind::Retreat => "#1f78b4",
        SegmentKind::Lift | SegmentKind::Transfer | SegmentKind::Pass => "#33a02c",
        SegmentKind::Insert => "#e31a1c",
        SegmentKind::Regrasp | SegmentKind::Handoff => "#ff7f00",
    }
}

/// The legend: one entry per colour.
const LEGEND: [(SegmentKind, &str); 6] = [
    (SegmentKind::Transit, "transit"),
    (SegmentKind::Approach, "approach / retreat"),
    (SegmentKind::Lift, "lift / transfer / pass (part in hand)"),
    (SegmentKind::Insert, "insert"),
    (SegmentKind::Grasp, "gripper: preshape, grasp, release"),
    (SegmentKind::Regrasp, "handover: regrasp, handoff"),
];

/// The Gantt chart: one row per arm, a bar per segment coloured by kind,
/// each step's part named above its first bar, a time axis in seconds.
pub fn schedule_svg(schedule: &Schedule, title: &str) -> String {
    let (left, top, row, width) = (90.0, 40.0, 46.0, 900.0);
    let scale = if schedule.duration_s > 0.0 { width / schedule.duration_s } else { 1.0 };
    let height = top + row * schedule.arms.len() as f64 + 70.0;
    let mut s = String::new();
    let _ = writeln!(s, r#"<svg xmlns="http://www.w3.org/2000/svg" width="{:.0}" height="{height:.0}" font-family="sans-serif" font-size="12">"#, left + width + 20.0);
    let _ = writeln!(s, r#"<rect width="100%" height="100%" fill="white"/><text x="{left}" y="20" font-size="14">{}</text>"#, escape(title));
    for (r, arm) in schedule.arms.iter().enumerate() {
        let y = top + row * r as f64;
        let _ = writeln!(s, r#"<text x="10" y="{:.1}">{} arm</text>"#, y + 24.0, escape(&arm.arm));
        let _ = writeln!(s, r##"<rect x="{left}" y="{:.1}" width="{width}" height="22" fill="#f4f4f4"/>"##, y + 10.0);
        let mut named = None;
        for g in &arm.segments {
            let x = left + g.start_s * scale;
            let w = ((g.end_s - g.start_s) * scale).max(0.5);
            let _ = writeln!(s, r#"<rect x="{x:.2}" y="{:.1}" width="{w:.2}" height="22" fill="{}"><title>step {} {}: {:?} {:.2}-{:.2} s</title></rect>"#, y + 10.0, colour(g.kind), g.step, escape(&g.part), g.kind, g.start_s, g.end_s);
            if named != Some(g.step) {
                named = Some(g.step);
                let _ = writeln!(s, r#"<text x="{x:.2}" y="{:.1}" font-size="10">{}</text>"#, y + 7.0, escape(&g.part));
            }
        }
    }
    let axis = top + row * schedule.arms.len() as f64 + 6.0;
    let _ = writeln!(s, r#"<line x1="{left}" y1="{axis:.1}" x2="{:.1}" y2="{axis:.1}" stroke="black"/>"#, left + width);
    let tick = nice_tick(schedule.duration_s);
    let mut t = 0.0;
    while t <= schedule.duration_s + 1e-9 {
        let x = left + t * scale;
        let _ = writeln!(s, r#"<line x1="{x:.1}" y1="{axis:.1}" x2="{x:.1}" y2="{:.1}" stroke="black"/><text x="{x:.1}" y="{:.1}" text-anchor="middle">{t:.0}</text>"#, axis + 4.0, axis + 17.0);
        t += tick;
    }
    let _ = writeln!(s, r#"<text x="{:.1}" y="{:.1}" text-anchor="end">s</text>"#, left + width, axis + 17.0);
    let mut x = left;
    for (kind, label) in LEGEND {
        let _ = writeln!(s, r#"<rect x="{x:.1}" y="{:.1}" width="12" height="12" fill="{}"/><text x="{:.1}" y="{:.1}">{label}</text>"#, axis + 30.0, colour(kind), x + 16.0, axis + 40.0);
        x += 24.0 + 7.0 * label.len() as f64;
    }
    s.push_str("</svg>\n");
    s
}

/// A round tick spacing giving about ten ticks over `duration` seconds.
fn nice_tick(duration: f64) -> f64 {
    let raw = (duration / 10.0).max(1e-3);
    let magnitude = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].into_iter().map(|m| m * magnitude).find(|&t| t >= raw).unwrap_or(10.0 * magnitude)
}
