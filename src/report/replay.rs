//! Reading a written plan back for `kumitate simulate`: plan.json's scene,
//! robot and step timings, and DIR/trajectory.csv, each field validated so
//! that a hand-edited plan is an error naming the file and the field.
//!
//! What is read is bounded before it is read: plan.json by
//! [`MAX_PLAN_BYTES`], the scene file by [`crate::scene::MAX_SCENE_BYTES`],
//! and trajectory.csv by the plan's own end (its rows at 100 Hz up to the
//! last segment's end, plus one sample). Every check is linear in the input.

use crate::error::{Error, Result};
use crate::motion::timing::SAMPLE_RATE;
use crate::motion::trajectory::Trajectory;
use crate::output::sha256::{is_sha256_hex, sha256_hex};
use crate::robot::Robot;
use crate::scene::{self, Scene};
use crate::sim::execute::StepTiming;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// Largest plan.json read back, bytes.
pub const MAX_PLAN_BYTES: u64 = 256 << 20;

/// Most bytes a cell of trajectory.csv can take as kumitate writes it: f64
/// `Display` uses no exponent, so -1.8e308 is 310 characters and -5e-324
/// ("-0." and 324 digits) 327.
pub const MAX_CELL_BYTES: u64 = 330;

/// Times within this of each other are equal (plan.json rounds them to 1e-9 s).
const TIME_TOLERANCE: f64 = 1e-9;

/// Everything a replay needs, read from plan.json and its folder.
pub struct PlanReplay {
    /// plan.json as written (its `simulation` section is replaced after the replay).
    pub doc: Value,
    /// The scene plan.json names.
    pub scene: Scene,
    /// The robot plan.json names.
    pub robot: Robot,
    /// trajectory.csv.
    pub trajectory: Trajectory,
    /// Per step: part, arm and phase times (s), in order.
    pub timings: Vec<StepTiming>,
    /// What could not be checked (a plan without the digests of its files), in sentences.
    pub unchecked: Vec<String>,
}

/// Reads and validates `plan_path` (a `kumitate.plan/1` document) and the
/// trajectory.csv beside it.
pub fn read_plan(plan_path: &Path) -> Result<PlanReplay> {
    let doc = read_document(plan_path)?;
    let mut unchecked = Vec::new();
    let mut scene = read_scene(plan_path, &doc, &mut unchecked)?;
    let robot = read_robot(plan_path, &doc, &scene)?;
    let timings = read_steps(plan_path, &doc, &scene, &robot)?;
    read_start_poses(plan_path, &doc, &mut scene)?;
    let end = plan_end(&doc);
    let dir = plan_path.parent().unwrap_or(Path::new("."));
    let trajectory = read_trajectory(plan_path, &doc, &dir.join("trajectory.csv"), &robot, end, &mut unchecked)?;
    let duration = trajectory.times.last().copied().unwrap_or(0.0);
    if end > duration + TIME_TOLERANCE {
        let field = format!("steps[{}].segments", timings.len() - 1);
        return Err(Error::input(plan_path, field, format!("phase times must end within the trajectory ({duration:.3} s): the plan ends at {end:.3} s")));
    }
    Ok(PlanReplay { doc, scene, robot, trajectory, timings, unchecked })
}

/// plan.json's document, with its schema checked.
fn read_document(plan_path: &Path) -> Result<Value> {
    let bytes = crate::output::read_at_most(plan_path, MAX_PLAN_BYTES).map_err(|e| Error::io(plan_path, e))?;
    let bytes = bytes.ok_or_else(|| Error::input(plan_path, "file", format!("larger than {} MiB: not a plan.json kumitate writes", MAX_PLAN_BYTES >> 20)))?;
    let doc: Value = serde_json::from_slice(&bytes).map_err(|e| Error::input(plan_path, format!("line {}", e.line()), format!("not JSON: {e}")))?;
    if doc.get("schema").and_then(Value::as_str) != Some("kumitate.plan/1") {
        return Err(Error::input(plan_path, "schema", "expected \"kumitate.plan/1\""));
    }
    Ok(doc)
}

/// A string field of plan.json.
fn text_field<'a>(plan_path: &Path, doc: &'a Value, field: &str) -> Result<&'a str> {
    doc.get(field).and_then(Value::as_str).ok_or_else(|| Error::input(plan_path, field, "missing or not a string"))
}

/// Compares `bytes` with the digest plan.json records in `field`; a plan
/// without the field (written before kumitate recorded it) is noted in `unchecked`.
fn check_digest(plan_path: &Path, doc: &Value, field: &str, bytes: &[u8], what: &str, unchecked: &mut Vec<String>) -> Result<()> {
    let recorded = match doc.get(field) {
        None => {
            unchecked.push(format!("plan.json records no {field} (an older plan): {what} is replayed without checking that it is the one planned"));
            return Ok(());
        }
        Some(v) => v.as_str().filter(|d| is_sha256_hex(d)).ok_or_else(|| Error::input(plan_path, field, "not a SHA-256 digest (64 lowercase hexadecimal digits)"))?,
    };
    let actual = sha256_hex(bytes);
    if actual != recorded {
        return Err(Error::input(plan_path, field, format!("{what} changed since the plan was written (its SHA-256 is {actual}, the plan records {recorded}): plan it again")));
    }
    Ok(())
}

/// The scene named by `scene_file`, checked against `scene_sha256` before it
/// is parsed (so that a plan naming some other file never gets it parsed).
fn read_scene(plan_path: &Path, doc: &Value, unchecked: &mut Vec<String>) -> Result<Scene> {
    let path = PathBuf::from(text_field(plan_path, doc, "scene_file")?);
    let text = scene::read_scene_file(&path)?;
    check_digest(plan_path, doc, "scene_sha256", text.as_bytes(), "the scene file", unchecked)?;
    // A plan made for a bundled robot other than the scene's (`plan --robot NAME`)
    // replays on that robot, with its workspace.
    let bundled = doc.get("robot_file").and_then(Value::as_str).filter(|f| f.starts_with(crate::robot::bundled::BUNDLED_PREFIX));
    scene::load_str_for_robot(&text, &path, bundled.map(Path::new))
}

/// The robot named by `robot_file`: it must be the scene's own robot (as
/// `kumitate plan` records it), so that plan.json cannot name another file.
fn read_robot(plan_path: &Path, doc: &Value, scene: &Scene) -> Result<Robot> {
    let named = Path::new(text_field(plan_path, doc, "robot_file")?);
    let own = scene.robot.model.clone().unwrap_or_else(Robot::bundled_path);
    let own = std::fs::canonicalize(&own).unwrap_or(own);
    if named != own {
        return Err(Error::input(plan_path, "robot_file", format!("names {}, but the scene's robot is {}: plan.json and its scene disagree (a plan made with --robot replays when that robot is bundled or is the scene's [robot] model)", named.display(), own.display())));
    }
    crate::motion::hand::robot_for_scene(scene, named)
}

/// Where the plan's parts waited: each step's `start_pose` replaces its
/// part's start in the scene, since `kumitate plan` may have turned a waiting
/// part onto another face (and laid the table out again) for its grasps; the
/// scene file alone gives the layout before that. A plan without the field
/// keeps the scene's. Runs after [`read_steps`], which checked the parts.
fn read_start_poses(plan_path: &Path, doc: &Value, scene: &mut Scene) -> Result<()> {
    let steps = doc.get("steps").and_then(Value::as_array).map(Vec::as_slice).unwrap_or_default();
    for (k, s) in steps.iter().enumerate() {
        let Some(pose) = s.get("start_pose") else { continue };
        let field = format!("steps[{k}].start_pose");
        let numbers = |name: &str, n: usize| -> Result<Vec<f64>> {
            let values: Vec<f64> = pose.get(name).and_then(Value::as_array).map(|a| a.iter().filter_map(Value::as_f64).filter(|v| v.is_finite()).collect()).unwrap_or_default();
            if values.len() != n {
                return Err(Error::input(plan_path, format!("{field}.{name}"), format!("expected {n} finite numbers")));
            }
            Ok(values)
        };
        let (xyz, quat) = (numbers("xyz", 3)?, numbers("quat", 4)?);
        let norm = quat.iter().map(|q| q * q).sum::<f64>().sqrt();
        if (norm - 1.0).abs() > 1e-6 {
            return Err(Error::input(plan_path, format!("{field}.quat"), format!("not a unit quaternion (norm {norm})")));
        }
        let Some(part) = s.get("part").and_then(Value::as_str).and_then(|name| scene.part_index(name)) else { continue };
        scene.parts[part].start = crate::math::PoseJson { xyz: [xyz[0], xyz[1], xyz[2]], quat: [quat[0], quat[1], quat[2], quat[3]] }.to_pose();
    }
    Ok(())
}

/// When the plan ends: the last step's last segment's end_s (steps and
/// segments are in time order once [`read_steps`] has accepted them).
fn plan_end(doc: &Value) -> f64 {
    let last = doc.get("steps").and_then(Value::as_array).and_then(|s| s.last());
    let segments = last.and_then(|s| s.get("segments")).and_then(Value::as_array);
    segments.and_then(|g| g.last()).and_then(|g| g.get("end_s")).and_then(Value::as_f64).unwrap_or(0.0)
}

/// Every step's timing, validated: segments in time order, an arm's steps
/// one after the other, every transfer after the step before has retreated
/// (the next pick may overlap it on the other arm), every part placed at most
/// once, every transfer at least one sample long.
fn read_steps(plan_path: &Path, doc: &Value, scene: &Scene, robot: &Robot) -> Result<Vec<StepTiming>> {
    let bad = |field: &str, reason: &str| Error::input(plan_path, field, reason);
    let steps = doc.get("steps").and_then(Value::as_array).ok_or_else(|| bad("steps", "missing or not a list"))?;
    if steps.is_empty() {
        return Err(bad("steps", "the plan has no steps: there is nothing to verify"));
    }
    let mut placed_by: Vec<Option<usize>> = vec![None; scene.parts.len()];
    let mut timings = Vec::with_capacity(steps.len().min(scene.parts.len()));
    // Per step, its arm and when it ends: the arms may work at once (a
    // parallel plan), each arm one step at a time.
    let mut ends: Vec<(String, f64)> = Vec::with_capacity(timings.capacity());
    let mut retreated: Option<f64> = None;
    for (k, s) in steps.iter().enumerate() {
        let (timing, (start, end)) = read_step(s, k, scene, robot).map_err(|(field, reason)| bad(&field, &reason))?;
        if scene.parts[timing.part].fixed {
            let name = &scene.parts[timing.part].name;
            return Err(bad(&format!("steps[{k}].part"), &format!("part \"{name}\" is fixed in the scene (held by a fixture at its goal): no step moves it")));
        }
        if let Some(earlier) = placed_by[timing.part].replace(k) {
            let name = &scene.parts[timing.part].name;
            return Err(bad(&format!("steps[{k}].part"), &format!("part \"{name}\" is placed again: steps[{earlier}] already placed it (a plan places each part once)")));
        }
        if let Some((j, (_, previous))) = ends.iter().enumerate().rev().find(|(_, (arm, e))| *arm == timing.arm && start < e - TIME_TOLERANCE) {
            return Err(bad(&format!("steps[{k}].segments"), &format!("the step starts at {start:.3} s, before step {j} ends ({previous:.3} s) on the same arm: an arm's steps must follow each other in time")));
        }
        if let Some(previous) = retreated.filter(|&e| timing.transfer.0 < e - TIME_TOLERANCE) {
            return Err(bad(&format!("steps[{k}].segments"), &format!("its transfer starts at {:.3} s, before step {} has retreated from its part ({previous:.3} s): the parts are carried to the assembly in order, each once the one before is placed", timing.transfer.0, k - 1)));
        }
        retreated = Some(timing.retreat.1);
        ends.push((timing.arm.clone(), end));
        // A handover's giver is busy until its way home ends.
        if let Some(h) = &timing.handover {
            ends.push((h.arm.clone(), h.settled));
        }
        timings.push(timing);
    }
    Ok(timings)
}

/// A field of step `k` and the reason it is wrong.
type StepError = (String, String);

/// One segment's kind (when it is a string), its arm (when given) and its start and end, s.
struct Span<'a> {
    kind: Option<&'a str>,
    arm: Option<&'a str>,
    start: f64,
    end: f64,
}

/// One step's timing from plan.json and its first start and last end, or
/// the field and the reason it is wrong.
fn read_step(s: &Value, k: usize, scene: &Scene, robot: &Robot) -> std::result::Result<(StepTiming, (f64, f64)), StepError> {
    let field = |name: &str| format!("steps[{k}].{name}");
    let part_name = s.get("part").and_then(Value::as_str).ok_or_else(|| (field("part"), "missing".to_string()))?;
    let part = scene.part_index(part_name).ok_or_else(|| (field("part"), format!("the scene has no part \"{part_name}\"")))?;
    let arm = s.get("arm").and_then(Value::as_str).filter(|a| robot.arm(a).is_some()).ok_or_else(|| (field("arm"), "missing or not an arm of the robot".to_string()))?;
    let segments = s.get("segments").and_then(Value::as_array).ok_or_else(|| (field("segments"), "missing".to_string()))?;
    let spans = segment_spans(segments, k)?;
    // A segment without an arm is the step's arm's (plans before handovers).
    let span_of = |of: &str, kinds: &[&str], last: bool| {
        let mut found = spans.iter().filter(|g| g.kind.is_some_and(|kind| kinds.contains(&kind)) && g.arm.unwrap_or(arm) == of);
        let g = if last { found.last() } else { found.next() };
        let others: String = kinds.iter().skip(1).map(|k| format!(" (or {k})")).collect();
        g.map(|g| (g.start, g.end)).ok_or_else(|| (field("segments"), format!("no {} segment{others} of the {of} arm", kinds.first().copied().unwrap_or("?"))))
    };
    let span = |kind: &str, last: bool| span_of(arm, &[kind], last);
    if let Some((j, g)) = spans.iter().enumerate().find(|(_, g)| g.arm.is_some_and(|a| robot.arm(a).is_none())) {
        return Err((format!("steps[{k}].segments[{j}].arm"), format!("\"{}\" is not an arm of the robot", g.arm.unwrap_or_default())));
    }
    let handover = match s.get("handover") {
        None => None,
        Some(h) => {
            let giver = h.get("giver").and_then(Value::as_str).filter(|g| robot.arm(g).is_some() && *g != arm).ok_or_else(|| (field("handover.giver"), "missing, not an arm of the robot, or the step's own arm".to_string()))?;
            Some(crate::sim::execute::GiverTiming {
                arm: giver.to_string(),
                held: (span_of(giver, &["grasp"], false)?.0, span_of(giver, &["handoff"], false)?.0),
                pass: span_of(giver, &["pass"], false)?,
                retreat: span_of(giver, &["retreat"], false)?,
                settled: span_of(giver, &["transit"], true)?.1,
            })
        }
    };
    let transfer = span("transfer", false)?;
    let timing = StepTiming {
        part,
        arm: arm.to_string(),
        transfer,
        // A step without an insertion segment has none: nothing is corrected or compliant.
        insert: span("insert", false).unwrap_or((transfer.1, transfer.1)),
        held: (span_of(arm, &["grasp", "regrasp"], false)?.0, span("release", false)?.0),
        retreat: span("retreat", false)?,
        settled: span("transit", true)?.1,
        handover,
    };
    check_phases(&timing).map_err(|reason| (field("segments"), reason))?;
    check_handover(&timing).map_err(|reason| (field("handover"), reason))?;
    // Not empty: segment_spans found at least the transfer.
    let bounds = (spans[0].start, spans[spans.len() - 1].end);
    Ok((timing, bounds))
}

/// Every segment's times: finite, not negative, each segment ending after it
/// starts and starting where (or after) the one before it ends.
fn segment_spans(segments: &[Value], k: usize) -> std::result::Result<Vec<Span<'_>>, StepError> {
    let mut spans: Vec<Span> = Vec::with_capacity(segments.len());
    for (j, g) in segments.iter().enumerate() {
        let field = format!("steps[{k}].segments[{j}]");
        let kind = g.get("kind").and_then(Value::as_str);
        let label = kind.map(str::to_string).unwrap_or_else(|| format!("segments[{j}]"));
        let t = |name: &str| g.get(name).and_then(Value::as_f64).filter(|v| v.is_finite() && *v >= 0.0).ok_or_else(|| (field.clone(), format!("{label}.{name} is missing or not a time")));
        let (start, end) = (t("start_s")?, t("end_s")?);
        if start > end {
            return Err((field, format!("{label} ends ({end} s) before it starts ({start} s)")));
        }
        if let Some(before) = spans.last().filter(|b| start < b.end - TIME_TOLERANCE) {
            return Err((field, format!("{label} starts at {start} s, before the segment before it ends ({} s): segments must be in time order", before.end)));
        }
        spans.push(Span { kind, arm: g.get("arm").and_then(Value::as_str), start, end });
    }
    Ok(spans)
}

/// The phases of a step in order: the hand closes, carries the part (for at
/// least one sample: a transfer of no time would place a part it never
/// carried), inserts it, lets go, retreats, and the step ends.
fn check_phases(t: &StepTiming) -> std::result::Result<(), String> {
    let order = [("grasp", t.held.0), ("transfer", t.transfer.0), ("transfer end", t.transfer.1), ("insert", t.insert.0), ("insert end", t.insert.1), ("release", t.held.1), ("retreat", t.retreat.0), ("retreat end", t.retreat.1), ("settled", t.settled)];
    in_order("phase", &order)?;
    if !spans_a_sample(t.transfer) {
        return Err(format!("the transfer has no length ({:.3}..{:.3} s, not one sample at {SAMPLE_RATE} Hz): the part would be placed without being carried", t.transfer.0, t.transfer.1));
    }
    Ok(())
}

/// `Err` naming every time of `order` (label, s) unless they never
/// decrease (within [`TIME_TOLERANCE`]); `what` names the phases.
fn in_order(what: &str, order: &[(&str, f64)]) -> std::result::Result<(), String> {
    if order.windows(2).all(|w| w[0].1 <= w[1].1 + TIME_TOLERANCE) {
        return Ok(());
    }
    let times: Vec<String> = order.iter().map(|(label, t)| format!("{label} {t:.3} s")).collect();
    Err(format!("{what} times must increase: {}", times.join(", ")))
}

/// Whether `span` (s) holds at least one sample at [`SAMPLE_RATE`].
fn spans_a_sample(span: (f64, f64)) -> bool {
    let sample = |time: f64| (time * SAMPLE_RATE).round();
    sample(span.1) > sample(span.0)
}

/// A handover's phases in order: the giver grasps, passes the part to the
/// handover pose (for at least one sample), the taker closes on it before
/// the giver opens, the giver retreats, and only then does the taker carry
/// the part off.
fn check_handover(t: &StepTiming) -> std::result::Result<(), String> {
    let Some(h) = &t.handover else { return Ok(()) };
    let order = [("giver grasp", h.held.0), ("pass", h.pass.0), ("pass end", h.pass.1), ("taker regrasp", t.held.0), ("handoff", h.held.1), ("giver retreat", h.retreat.0), ("giver retreat end", h.retreat.1), ("giver home", h.settled), ("transfer", t.transfer.0)];
    in_order("handover phase", &order)?;
    if !spans_a_sample(h.pass) {
        return Err(format!("the pass has no length ({:.3}..{:.3} s): the part would reach the handover pose without being carried", h.pass.0, h.pass.1));
    }
    Ok(())
}

/// trajectory.csv, bounded by the plan's `end` (s): at most its samples at
/// [`SAMPLE_RATE`] up to `end`, plus one; its size is refused before it is
/// read, a row past the end at that row. Then its digest, header and values.
fn read_trajectory(plan_path: &Path, doc: &Value, csv: &Path, robot: &Robot, end: f64, unchecked: &mut Vec<String>) -> Result<Trajectory> {
    let expected: Vec<String> = crate::motion::timing::trajectory_joints(robot).iter().map(|&i| robot.model.joints[robot.model.movable[i]].name.clone()).collect();
    let rows = (end * SAMPLE_RATE + 1e-6).floor() as usize + 2;
    let limit = super::plan::RowLimit { rows, why: format!("the plan ends at {end:.3} s (its last segment's end_s): at {SAMPLE_RATE} Hz that is {rows} rows, one sample past the end included") };
    // The header, then each row's numbers with their commas and a CRLF line end.
    let cells = expected.len() as u64 + 3;
    let header = expected.iter().map(|n| n.len() as u64 + 1).sum::<u64>() + 32;
    let max_bytes = header + (rows as u64).saturating_mul(cells * (MAX_CELL_BYTES + 1) + 2);
    let bytes = crate::output::read_at_most(csv, max_bytes).map_err(|e| Error::io(csv, e))?.ok_or_else(|| {
        let size = std::fs::metadata(csv).map(|m| m.len()).unwrap_or(0);
        Error::input(csv, "size", format!("{size} bytes, more than the {max_bytes} that {rows} rows of {cells} numbers can take (at most {MAX_CELL_BYTES} bytes a number): {}", limit.why))
    })?;
    check_digest(plan_path, doc, "trajectory_sha256", &bytes, "trajectory.csv", unchecked)?;
    let text = std::str::from_utf8(&bytes).map_err(|e| Error::input(csv, "file", format!("not UTF-8 text: {e}")))?;
    let (columns, trajectory) = super::plan::parse_trajectory_csv(csv, text, Some(&limit))?;
    if columns != expected {
        return Err(Error::input(csv, "header", format!("the joints do not match robot {}: expected {}", robot.name, expected.join(","))));
    }
    let step = trajectory.times[1] - trajectory.times[0];
    if (step * SAMPLE_RATE - 1.0).abs() > 1e-6 {
        return Err(Error::input(csv, "line 3", format!("rows must be {} s apart ({SAMPLE_RATE} Hz, the rate the simulation replays), got {step} s", 1.0 / SAMPLE_RATE)));
    }
    check_gripper_openings(csv, &trajectory, robot)?;
    Ok(trajectory)
}

/// Gripper openings (columns left_gripper, right_gripper) must lie between
/// closed (0) and that hand's stroke.
fn check_gripper_openings(csv: &Path, trajectory: &Trajectory, robot: &Robot) -> Result<()> {
    let strokes = crate::robot::config::ARM_NAMES.map(|arm| robot.stroke(arm).unwrap_or(0.0));
    for (k, g) in trajectory.grippers.iter().enumerate() {
        for (side, v) in g.iter().enumerate() {
            let stroke = strokes[side];
            if !(0.0..=stroke + 1e-9).contains(v) {
                return Err(Error::input(csv, format!("line {}", k + 2), format!("gripper opening {v} m is outside 0 .. {stroke} m")));
            }
        }
    }
    Ok(())
}
