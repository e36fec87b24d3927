//! Why a candidate failed, as data: every (order, step, arm, grasp) the step
//! planner rejects is a [`Fallback`] with a typed [`StepFailure`] (which keeps
//! the failing configuration where there is one) and its human sentence.

use super::planner::Status;
use super::steps::SegmentKind;
use crate::robot::collision::CollisionPair;
use crate::robot::ik::{IkFailure, LineFailure};

/// Why planning one step with one arm and one grasp failed.
#[derive(Debug, Clone, PartialEq)]
pub enum StepFailure {
    /// No IK solution at a key pose (`at`: pregrasp or preinsert; `target`:
    /// the TCP position, world, m).
    Ik { at: &'static str, target: [f64; 3], failure: IkFailure },
    /// Every IK solution at a key pose collides; `configuration` is the
    /// nearest one (the arm group's joints) and `pair` what it hits.
    IkCollides { at: &'static str, target: [f64; 3], pair: CollisionPair, configuration: Vec<f64> },
    /// A straight Cartesian line cannot be followed (IK or a joint jump).
    Line { segment: SegmentKind, failure: LineFailure },
    /// Waypoint `waypoint` of a straight line collides (`configuration`: the
    /// whole robot's joints there).
    Collision { segment: SegmentKind, waypoint: usize, pair: CollisionPair, configuration: Vec<f64> },
    /// The hand collides at the part's start pose: `blocked` of `accessible`
    /// grasps, the first one's `hit` ("<hand box> hits <obstacle>").
    HandAtStart { hit: String, blocked: usize, accessible: usize },
    /// The joint planner found no exact path (`segment`: transit, transfer or
    /// transit home); `error` when it could not even start.
    JointPath { segment: &'static str, status: Option<Status>, error: Option<String> },
    /// The grasp failed as found and turned 180 degrees about its approach axis.
    BothTurns { upright: Box<StepFailure>, turned: Box<StepFailure> },
    /// Excluded: the grasp failed verification in simulation on an earlier attempt.
    FailedInSimulation,
    /// No arm and grasp worked for step `step` (part `part`): the order is given up.
    NoCandidate { step: usize, part: String },
    /// The run's time limit ran out at step `step` (part `part`).
    TimeLimit { step: usize, part: String },
    /// No handover could be planned for a part no single arm can pick and
    /// insert ([`super::handover`]): why (no grasp the giver reaches at the
    /// pick, none the taker reaches at the goal, no compatible pair at any
    /// handover pose).
    NoHandover { reason: String },
}

impl StepFailure {
    /// The variant's name, plan.json's `fallbacks[].cause` (SPEC).
    pub fn cause(&self) -> &'static str {
        match self {
            StepFailure::Ik { .. } => "ik",
            StepFailure::IkCollides { .. } => "ik_collides",
            StepFailure::Line { failure: LineFailure::Ik { .. }, .. } => "line_ik",
            StepFailure::Line { failure: LineFailure::JointJump { .. }, .. } => "joint_jump",
            StepFailure::Collision { .. } => "collision",
            StepFailure::HandAtStart { .. } => "hand_at_start",
            StepFailure::JointPath { .. } => "joint_path",
            // The first attempt names the cause; the sentence has both.
            StepFailure::BothTurns { upright, .. } => upright.cause(),
            StepFailure::FailedInSimulation => "failed_in_simulation",
            StepFailure::NoCandidate { .. } => "no_candidate",
            StepFailure::TimeLimit { .. } => "time_limit",
            StepFailure::NoHandover { .. } => "no_handover",
        }
    }

    /// What failures of one kind share (the colliding pair, the IK verdict,
    /// the segment): [`explain`] counts the failures of a step by it.
    fn kind(&self) -> String {
        match self {
            StepFailure::Ik { at, failure, .. } => format!("{at} {}", ik_kind(failure)),
            StepFailure::IkCollides { at, pair, .. } => format!("{at} {pair}"),
            StepFailure::Line { segment, failure: LineFailure::Ik { failure, .. } } => format!("{segment:?} {}", ik_kind(failure)),
            StepFailure::Line { segment, .. } => format!("{segment:?}"),
            StepFailure::Collision { segment, pair, .. } => format!("{segment:?} {pair}"),
            StepFailure::JointPath { segment, status, .. } => format!("{segment} {status:?}"),
            StepFailure::BothTurns { upright, .. } => upright.kind(),
            other => other.cause().to_string(),
        }
    }
}

fn ik_kind(failure: &IkFailure) -> &'static str {
    match failure {
        IkFailure::OutOfReach { .. } => "out of reach",
        IkFailure::JointLimits { .. } => "joint limits",
        IkFailure::NoConvergence { .. } => "no convergence",
    }
}

impl std::fmt::Display for StepFailure {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let at = |p: &[f64; 3]| format!("({:.3}, {:.3}, {:.3})", p[0], p[1], p[2]);
        match self {
            StepFailure::Ik { target, failure, .. } => write!(f, "IK at {}: {failure}", at(target)),
            StepFailure::IkCollides { target, pair, .. } => write!(f, "every IK solution at {} collides, e.g. {pair}", at(target)),
            StepFailure::Line { failure, .. } => write!(f, "{failure}"),
            StepFailure::Collision { segment, waypoint, pair, .. } => write!(f, "{}: waypoint {waypoint}: {pair}", segment_name(*segment)),
            StepFailure::HandAtStart { hit, blocked, accessible } => write!(f, "{blocked} of {accessible} accessible grasps: the hand collides at the start pose ({hit})"),
            StepFailure::JointPath { segment, error: Some(e), .. } => write!(f, "{segment}: {e}"),
            StepFailure::JointPath { segment, status, .. } => write!(f, "{segment}: OMPL {}", status.as_ref().map(|s| format!("{s:?}")).unwrap_or_default()),
            StepFailure::BothTurns { upright, turned } => write!(f, "{upright}; turned 180 deg: {turned}"),
            StepFailure::FailedInSimulation => write!(f, "excluded: this grasp failed verification in simulation on an earlier attempt"),
            StepFailure::NoCandidate { step, part } => write!(f, "step {step} ({part}): no arm and grasp worked"),
            StepFailure::TimeLimit { step, part } => write!(f, "step {step} ({part}): the time limit ran out"),
            StepFailure::NoHandover { reason } => write!(f, "handover: {reason}"),
        }
    }
}

/// A segment kind as plan.json spells it.
fn segment_name(kind: SegmentKind) -> String {
    serde_json::to_value(kind).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_else(|| format!("{kind:?}"))
}

/// A rejected candidate and why (plan.json `fallbacks[]`).
#[derive(Debug, Clone, serde::Serialize)]
pub struct Fallback {
    /// The order being planned (empty for a grasp excluded before planning).
    pub order: Vec<String>,
    /// Step index, when the failure belongs to a step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step: Option<usize>,
    /// Part name, when the failure belongs to a part.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub part: Option<String>,
    /// Arm tried (None before an arm was chosen, or when the order was given up).
    pub arm: Option<String>,
    /// Grasp tried.
    pub grasp_id: Option<usize>,
    /// [`StepFailure::cause`].
    pub cause: &'static str,
    /// The failure as a sentence.
    pub reason: String,
    /// The failure itself (not in plan.json: its sentence and cause are).
    #[serde(skip)]
    pub failure: StepFailure,
}

impl Fallback {
    /// A fallback record of `failure`.
    pub fn new(order: Vec<String>, step: Option<usize>, part: Option<String>, arm: Option<String>, grasp_id: Option<usize>, failure: StepFailure) -> Fallback {
        Fallback { order, step, part, arm, grasp_id, cause: failure.cause(), reason: failure.to_string(), failure }
    }
}

/// Per order tried (up to five): the step it stopped at, and its failures
/// counted by kind (per arm), the most frequent first, each with an example.
pub fn explain(fallbacks: &[Fallback]) -> String {
    let mut orders: Vec<&Vec<String>> = Vec::new();
    for f in fallbacks {
        if !orders.contains(&&f.order) {
            orders.push(&f.order);
        }
    }
    let mut out = Vec::new();
    for order in orders.iter().take(5) {
        let mine: Vec<&Fallback> = fallbacks.iter().filter(|f| &f.order == *order && (f.grasp_id.is_some() || matches!(f.failure, StepFailure::NoHandover { .. })) && f.step.is_some()).collect();
        let Some(last_step) = mine.iter().filter_map(|f| f.step).max() else {
            if let Some(f) = fallbacks.iter().find(|f| &f.order == *order) {
                out.push(format!("  {}: {}", order.join(" <- "), f.reason));
            }
            continue;
        };
        let at: Vec<&&Fallback> = mine.iter().filter(|f| f.step == Some(last_step)).collect();
        // (arm, kind) -> count and the first example.
        let mut kinds: Vec<(String, usize, String)> = Vec::new();
        for f in &at {
            let arm = f.arm.as_deref().map(|a| format!("{a} arm: ")).unwrap_or_default();
            let key = format!("{arm}{}", f.failure.kind());
            match kinds.iter_mut().find(|k| k.0 == key) {
                Some(k) => k.1 += 1,
                None => kinds.push((key, 1, format!("{arm}{}", f.reason))),
            }
        }
        kinds.sort_by_key(|k| std::cmp::Reverse(k.1));
        let mut lines: Vec<String> = kinds.iter().filter(|k| !k.0.ends_with("no_handover")).take(4).map(|(_, n, example)| format!("{n} x {example}")).collect();
        // Why no handover could be planned, always said.
        lines.extend(at.iter().filter(|f| matches!(f.failure, StepFailure::NoHandover { .. })).map(|f| format!("{}{}", f.arm.as_deref().map(|a| format!("{a} arm giving: ")).unwrap_or_default(), f.reason)));
        let part = at[0].part.as_deref().unwrap_or("?");
        out.push(format!("  {}: step {last_step} ({part}) failed for {} arm/grasp candidates, e.g.\n    {}", order.join(" <- "), at.len(), lines.join("\n    ")));
    }
    out.join("\n")
}
