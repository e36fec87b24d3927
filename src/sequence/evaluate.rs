//! One evaluation of the paper's three qualities for a placed set S and the
//! next part j. Every quality of a step depends only on (S, j), never on the
//! order inside S: this is what makes the exact subset search possible.

use super::assemblability::{classify, cylinder_axis, distinct_normals, Case};
use super::stability::stability;
use crate::geometry::clearing::clearing_distance;
use crate::geometry::sweep::{deepest, sweep_pair, sweep_table, Obstacle, SweepHit};
use crate::geometry::Solid;
use crate::grasp::{grasp_collision, GraspSet, HandHit, Obstacles};
use crate::math::{Pose, Vec3};
use crate::scene::{ContactGraph, Scene};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Pairwise sweep results shared by every evaluation: the sweep of part j along
/// a direction against part i depends on nothing else, and on real meshes it
/// is the costliest query of the search. Keyed by (j, i, direction bits).
#[derive(Default)]
pub struct SweepCache(Mutex<HashMap<(usize, usize, [u64; 3]), PairSweep>>);

/// Part j swept along a direction against part i (both at their goals).
#[derive(Debug, Clone, Copy)]
struct PairSweep {
    /// Where j stops touching i ([`clearing_distance`]), m from the goal.
    clearing: f64,
    /// The deepest penetration (depth, where) from the goal to `clearing`
    /// plus the starting offset.
    hit: Option<(f64, f64)>,
}

/// How assemblability is valued.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum AssemblabilityMode {
    /// The paper's discrete values per case (a, c, f: 100; b: 10; d, g: 3; e: 2; h: 1; i: 0).
    Paper,
    /// 1 + the clearance angle of n_o from the blocked directions, in degrees
    /// (min over normals of asin(n_o . n_i)): 1 for a peg in a hole (case h, as
    /// the paper), 91 for a part dropped onto a flat face.
    Clearance,
}

impl AssemblabilityMode {
    /// The largest value a step can have in this mode.
    pub fn max_value(self) -> f64 {
        match self {
            AssemblabilityMode::Paper => super::assemblability::Case::A.value(),
            // 1 + a clearance angle of at most 90 degrees.
            AssemblabilityMode::Clearance => 91.0,
        }
    }
}

/// Options of the sequence planner. The defaults are the paper's planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SequenceOptions {
    /// Assemblability values.
    pub assemblability: AssemblabilityMode,
    /// When every direction the paper's rule allows is swept into an obstacle,
    /// try other free directions and keep the clearest collision-free one.
    pub repair_directions: bool,
    /// Also require the whole sub-assembly to stand on the table as one body.
    pub whole_stability: bool,
    /// At most this many optimal orders are listed (the first in lexicographic
    /// order of part index; at least 1, 0 is taken as 1). Their exact number
    /// is always counted, without listing them: ties can number n!.
    pub max_orders: usize,
}

/// The default of [`SequenceOptions::max_orders`].
pub const DEFAULT_MAX_ORDERS: usize = 100;

impl Default for SequenceOptions {
    fn default() -> Self {
        SequenceOptions { assemblability: AssemblabilityMode::Paper, repair_directions: false, whole_stability: false, max_orders: DEFAULT_MAX_ORDERS }
    }
}

/// The qualities of placing part j onto the placed set S.
#[derive(Debug, Clone, PartialEq)]
pub struct StepEval {
    /// Tipping angle, radians (0: unstable).
    pub stability: f64,
    /// Number of accessible grasps (0: none). 0 also when not evaluated (see `failure`).
    pub graspability: usize,
    /// Ids of the accessible grasps.
    pub accessible: Vec<usize>,
    /// Assemblability value (0: cannot be inserted).
    pub assemblability: f64,
    /// The paper's case, when assemblability was evaluated.
    pub case: Option<Case>,
    /// n_o, world frame (zero when there is none).
    pub direction: Vec3,
    /// Why the step fails: the first failing quality and its reason.
    pub failure: Option<String>,
    /// Which quality failed first: "stability", "graspability" or "assemblability".
    pub failed_quality: Option<&'static str>,
    /// Contact normals that `direction` moves into although its exact sweep is
    /// free: near-contacts, left out of `case` (0 in the paper's situation).
    pub near_contacts: usize,
    /// The part is fixed (held by a fixture at its goal): nothing was
    /// evaluated, the step is feasible and takes no part in the minima.
    pub fixed: bool,
    /// Where the insertion starts, m from the goal along `direction`: the
    /// part has cleared every placed part there, by the starting offset
    /// (0 when there is no direction).
    pub insertion_distance: f64,
}

impl StepEval {
    /// True when all three qualities are positive.
    pub fn feasible(&self) -> bool {
        self.failure.is_none()
    }

    /// The step of a fixed part: feasible, no qualities (zeros, no case, no
    /// direction), left out of the score's minima.
    pub fn fixed() -> StepEval {
        StepEval { fixed: true, ..StepEval::blank() }
    }

    /// Nothing evaluated yet: every quality 0, no direction, no failure.
    fn blank() -> StepEval {
        StepEval {
            stability: 0.0,
            graspability: 0,
            accessible: Vec::new(),
            assemblability: 0.0,
            case: None,
            direction: Vec3::zeros(),
            failure: None,
            failed_quality: None,
            near_contacts: 0,
            fixed: false,
            insertion_distance: 0.0,
        }
    }

    fn failed(mut self, quality: &'static str, reason: String) -> StepEval {
        self.failure = Some(reason);
        self.failed_quality = Some(quality);
        self
    }
}

/// Everything an evaluation reads: immutable and shared between threads.
pub struct Evaluator<'a> {
    /// The scene.
    pub scene: &'a Scene,
    /// Contacts of the assembled scene.
    pub contacts: &'a ContactGraph,
    /// Grasp sets per part (part frame).
    pub grasps: &'a [Arc<GraspSet>],
    /// Options.
    pub options: SequenceOptions,
    /// With `--graspability reachable`: per part and grasp id, whether some arm
    /// has IK solutions at both pick and place; other grasps never count.
    pub reachable: Option<&'a [Vec<bool>]>,
    /// Sweeps already computed.
    pub sweeps: SweepCache,
}

impl Evaluator<'_> {
    fn placed(&self, placed: u64) -> Vec<usize> {
        (0..self.scene.parts.len()).filter(|i| placed & (1 << i) != 0).collect()
    }

    fn name(&self, i: usize) -> &str {
        &self.scene.parts[i].name
    }

    /// Evaluates placing part `j` onto the set `placed` (bit i = part i):
    /// stability, then graspability, then assemblability; the first that
    /// fails ends the evaluation with its reason. A fixed part is not
    /// evaluated: its fixture holds it ([`StepEval::fixed`]).
    pub fn evaluate(&self, placed: u64, j: usize) -> StepEval {
        if self.scene.parts[j].fixed {
            return StepEval::fixed();
        }
        let base = self.placed(placed);
        let mut eval = StepEval::blank();
        if let Err(reason) = self.evaluate_stability(&base, j, &mut eval) {
            return eval.failed("stability", reason);
        }
        if let Err(reason) = self.evaluate_graspability(&base, j, &mut eval) {
            return eval.failed("graspability", reason);
        }
        match self.evaluate_assemblability(&base, j, &mut eval) {
            Ok(()) => eval,
            Err(reason) => eval.failed("assemblability", reason),
        }
    }

    /// How many grasps of `j` are accessible onto the set `placed`: its
    /// graspability, whatever its stability there. Placing more parts never
    /// raises it (the bound of the best-first search).
    pub fn accessible_grasp_count(&self, placed: u64, j: usize) -> usize {
        let mut eval = StepEval::blank();
        // The count is the same whether or not every grasp is lost.
        let _ = self.evaluate_graspability(&self.placed(placed), j, &mut eval);
        eval.graspability
    }

    /// The stability margin of `j` on its supports (the table and `base`), and
    /// of the whole sub-assembly when asked.
    fn evaluate_stability(&self, base: &[usize], j: usize, eval: &mut StepEval) -> Result<(), String> {
        let part = &self.scene.parts[j];
        let supports = self.contacts.with_table(j).iter().chain(base.iter().flat_map(|&i| self.contacts.between(j, i).iter()));
        let com = part.goal * part.solid.unit_mass.center_of_mass;
        let s = stability(supports, &com, self.scene.planner.support_angle);
        eval.stability = s.angle;
        if let Some(reason) = s.failure {
            return Err(reason);
        }
        // A sub-assembly with a fixed part stands in its fixture.
        if self.options.whole_stability && !base.iter().any(|&i| self.scene.parts[i].fixed) {
            if let Some(reason) = self.whole_instability(base, j) {
                return Err(reason);
            }
        }
        Ok(())
    }

    /// The grasps of `j` whose hand is free of the table and of `base` at the
    /// goal (and, with reachable graspability, that an arm reaches).
    fn evaluate_graspability(&self, base: &[usize], j: usize, eval: &mut StepEval) -> Result<(), String> {
        let scene = self.scene;
        let obstacle_solids: Vec<(&Solid, Pose)> = base.iter().map(|&i| (scene.parts[i].solid.as_ref(), scene.parts[i].goal)).collect();
        let obstacles = Obstacles::new(Some(scene.table.height), &obstacle_solids);
        let set = &self.grasps[j];
        let mut hits_table = 0;
        let mut hits_part = vec![0usize; base.len()];
        let mut unreachable = 0;
        for (g, hand) in set.grasps.iter().zip(&set.hands) {
            if self.reachable.is_some_and(|r| !r[j].get(g.id).copied().unwrap_or(false)) {
                unreachable += 1;
                continue;
            }
            match grasp_collision(g, hand, &scene.parts[j].goal, &obstacles) {
                None => eval.accessible.push(g.id),
                Some(hit) => match hit.obstacle {
                    HandHit::Table => hits_table += 1,
                    HandHit::Solid(k) => hits_part[k] += 1,
                },
            }
        }
        eval.graspability = eval.accessible.len();
        if eval.graspability > 0 {
            return Ok(());
        }
        let mut parts: Vec<String> = vec![format!("table {hits_table}")];
        if unreachable > 0 {
            parts.push(format!("out of the robot's reach {unreachable}"));
        }
        parts.extend(base.iter().zip(&hits_part).filter(|(_, n)| **n > 0).map(|(&i, n)| format!("{} {n}", self.name(i))));
        Err(if set.grasps.is_empty() {
            "no accessible grasp: the part has no force-closure grasp for this hand".to_string()
        } else {
            format!("no accessible grasp: all {} grasps are lost ({})", set.grasps.len(), parts.join(", "))
        })
    }

    /// The paper's case of `j`'s contact normals and its first candidate
    /// direction that the exact sweep finds free (then near-contact and, when
    /// asked, repaired directions), valued as the assemblability mode says.
    fn evaluate_assemblability(&self, base: &[usize], j: usize, eval: &mut StepEval) -> Result<(), String> {
        let normals: Vec<Vec3> = self.contacts.with_table(j).iter().chain(base.iter().flat_map(|&i| self.contacts.between(j, i).iter())).map(|n| n.normal).collect();
        let normals = distinct_normals(&normals);
        let class = classify(&normals);
        eval.case = Some(class.case);
        let clear = |d: &Vec3| self.sweep(j, base, d);
        let mut first_hit = None;
        let mut chosen = None;
        for d in &class.candidates {
            match clear(d) {
                None => {
                    chosen = Some((*d, class.case));
                    break;
                }
                Some(hit) => {
                    first_hit.get_or_insert((*d, hit));
                }
            }
        }
        // A near-contact direction the exact sweep finds free replaces the
        // normals' choice when it is worth more: the bearing's seat, whose
        // faces just above the equator leave only the slide along the axis,
        // goes in from above.
        let beaten = chosen.map(|(d, case)| self.assemblability_value(&d, &normals, case));
        if let Some(better) = self.near_contact_direction(&normals, &class.candidates, beaten, &clear) {
            chosen = Some(better);
        }
        if chosen.is_none() && self.options.repair_directions {
            chosen = repair_directions(&normals).into_iter().find(|d| clear(d).is_none()).map(|d| (d, class.case));
        }
        if let Some((d, case)) = chosen {
            let kept = constraining(&normals, &d);
            eval.near_contacts = normals.len() - kept.len();
            eval.case = Some(case);
            eval.direction = d;
            eval.insertion_distance = self.insertion_distance(j, base, &d);
            eval.assemblability = self.assemblability_value(&d, &normals, case);
            return Ok(());
        }
        if class.case == Case::I || class.candidates.is_empty() {
            return Err(format!("no free direction: the {} contact normals block every translation (case {})", normals.len(), class.case.letter()));
        }
        let (d, hit) = first_hit.unwrap_or((class.candidates[0], SweepHit { obstacle: Obstacle::Table, depth: 0.0, at: 0.0 }));
        eval.direction = d;
        let what = match hit.obstacle {
            Obstacle::Table => "the table".to_string(),
            Obstacle::Solid(k) => format!("\"{}\"", self.name(base[k])),
        };
        let tried = if class.candidates.len() > 1 { format!(" (and {} other candidate directions)", class.candidates.len() - 1) } else { String::new() };
        let offset = self.insertion_distance(j, base, &d);
        Err(format!(
            "the insertion along n_o = ({:.2}, {:.2}, {:.2}) from {:.0} mm hits {what}, {:.1} mm deep at {:.1} mm from the goal{tried} (case {})",
            d.x, d.y, d.z, offset * 1e3, hit.depth * 1e3, hit.at * 1e3, class.case.letter()
        ))
    }

    /// The deepest collision of part `j` swept from its goal along `d` over
    /// the whole insertion line ([`Evaluator::insertion_distance`]), against
    /// the table and the parts `base` at their goals.
    fn sweep(&self, j: usize, base: &[usize], d: &Vec3) -> Option<SweepHit> {
        let scene = self.scene;
        let part = &scene.parts[j];
        let length = self.insertion_distance(j, base, d);
        let table = sweep_table(&part.solid, &part.goal, d, length, scene.table.height, scene.planner.contact_tolerance);
        let solids = base.iter().enumerate().filter_map(|(k, &i)| self.pair_sweep(j, i, d).hit.map(|(depth, at)| SweepHit { obstacle: Obstacle::Solid(k), depth, at }));
        deepest(table.into_iter().chain(solids))
    }

    /// How far from its goal along `d` the insertion of `j` onto `base`
    /// starts: where it has cleared every part of `base` (it may still touch
    /// the table it slides on), plus the scene's starting offset as a margin.
    pub fn insertion_distance(&self, j: usize, base: &[usize], d: &Vec3) -> f64 {
        let clearing = base.iter().map(|&i| self.pair_sweep(j, i, d).clearing).fold(0.0, f64::max);
        clearing + self.scene.planner.starting_offset
    }

    /// Part `j` swept along `d` against part `i` (cached): beyond its
    /// clearing distance it cannot touch `i`, so the sweep stops a starting
    /// offset after it.
    fn pair_sweep(&self, j: usize, i: usize, d: &Vec3) -> PairSweep {
        let key = (j, i, [d.x.to_bits(), d.y.to_bits(), d.z.to_bits()]);
        if let Some(cached) = self.sweeps.0.lock().ok().and_then(|m| m.get(&key).copied()) {
            return cached;
        }
        let scene = self.scene;
        let (part, other, tolerance) = (&scene.parts[j], &scene.parts[i], scene.planner.contact_tolerance);
        let clearing = clearing_distance(&part.solid, &part.goal, d, &other.solid, &other.goal, tolerance);
        let length = clearing + scene.planner.starting_offset;
        let result = PairSweep { clearing, hit: sweep_pair(&part.solid, &part.goal, d, length, &other.solid, &other.goal, tolerance) };
        if let Ok(mut m) = self.sweeps.0.lock() {
            m.insert(key, result);
        }
        result
    }

    /// The assemblability of inserting along `d` (removal direction) with
    /// the paper's `case`, as the assemblability mode values it: the normals
    /// `d` moves into are near-contacts and do not count.
    fn assemblability_value(&self, d: &Vec3, normals: &[Vec3], case: Case) -> f64 {
        match self.options.assemblability {
            AssemblabilityMode::Paper => case.value(),
            AssemblabilityMode::Clearance => 1.0 + clearance_angle(d, &constraining(normals, d)).to_degrees(),
        }
    }

    /// Near-contacts: surfaces within the contact tolerance are not always
    /// constraints (a bearing seat's faces just above its equator). The world
    /// axes and the axes of cylindrical contact patches that move into some
    /// normal are candidates too: the normals a candidate moves into are
    /// near-contacts, and its case is classified again from the normals that
    /// remain. Those worth more than `beaten` (the value of the direction the
    /// normals allow, if any is free) are swept, best first; the first the
    /// exact sweep finds free wins. Directions the normals allow are not
    /// tried here: choosing among those is the paper's rule (or
    /// `--repair-directions`), not a near-contact.
    fn near_contact_direction(&self, normals: &[Vec3], tried: &[Vec3], beaten: Option<f64>, clear: &dyn Fn(&Vec3) -> Option<SweepHit>) -> Option<(Vec3, Case)> {
        let mut directions: Vec<Vec3> = Vec::new();
        if let Some(axis) = cylinder_axis(normals) {
            directions.extend([axis, -axis]);
        }
        directions.extend([Vec3::z(), Vec3::x(), -Vec3::x(), Vec3::y(), -Vec3::y(), -Vec3::z()]);
        let mut seen: Vec<Vec3> = tried.to_vec();
        let mut worth: Vec<(Vec3, Case, f64)> = Vec::new();
        for d in directions {
            if seen.iter().any(|t| t.dot(&d) > 1.0 - 1e-9) || constraining(normals, &d).len() == normals.len() {
                continue;
            }
            seen.push(d);
            // Only a surface the part grazes can be a near-contact: one it
            // moves into head-on, within the tolerance, stops it within the
            // tolerance. Such directions are not worth a sweep.
            if normals.iter().any(|n| n.dot(&d) < -MAX_NEAR_CONTACT_SIN) {
                continue;
            }
            let case = classify(&constraining(normals, &d)).case;
            let value = self.assemblability_value(&d, normals, case);
            if case != Case::I && beaten.is_none_or(|b| value > b) {
                worth.push((d, case, value));
            }
        }
        // Stable: equal values keep the order above.
        worth.sort_by(|a, b| b.2.total_cmp(&a.2));
        worth.into_iter().find(|(d, _, _)| clear(d).is_none()).map(|(d, case, _)| (d, case))
    }

    /// With `whole_stability`: the sub-assembly (S and j) as one rigid body must
    /// stand on the table: its combined centre of mass inside the hull of all its
    /// table contacts. Per-part stability alone accepts a tower that topples.
    fn whole_instability(&self, base: &[usize], j: usize) -> Option<String> {
        let present: Vec<usize> = base.iter().copied().chain([j]).collect();
        let mass: f64 = present.iter().map(|&i| self.scene.parts[i].mass).sum();
        let com = present.iter().fold(Vec3::zeros(), |acc, &i| {
            let p = &self.scene.parts[i];
            acc + (p.goal * p.solid.unit_mass.center_of_mass).coords * p.mass
        }) / mass;
        let on_table = present.iter().flat_map(|&i| self.contacts.with_table(i).iter());
        stability(on_table, &com.into(), self.scene.planner.support_angle)
            .failure
            .map(|reason| format!("the sub-assembly as a whole is {reason}"))
    }
}

/// A direction may move into a contact normal as a near-contact only at a
/// grazing angle, n . d >= -sin(45 degrees): the plumber's block's bearing
/// lifted out of its seat moves into the faces of the seat's lips at
/// -0.51 (31 degrees), the duct's bolts pushed back along their axes into
/// the flange's faces at -1.
const MAX_NEAR_CONTACT_SIN: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// The normals that direction `d` does not move into (n . d >= 0, up to
/// rounding): the constraints a free insertion along `d` really has.
fn constraining(normals: &[Vec3], d: &Vec3) -> Vec<Vec3> {
    normals.iter().copied().filter(|n| n.dot(d) >= -1e-9).collect()
}

/// The clearance of direction `d`: the smallest angle to a blocked direction,
/// min over normals of asin(d . n_i), radians (>= 0 for a free direction).
pub fn clearance_angle(d: &Vec3, normals: &[Vec3]) -> f64 {
    normals.iter().map(|n| d.dot(n).clamp(-1.0, 1.0).asin()).fold(std::f64::consts::FRAC_PI_2, f64::min)
}

/// Free directions for `--repair-directions`: 2000 directions spread evenly on the
/// sphere (a Fibonacci lattice), those free of every normal, clearest first.
fn repair_directions(normals: &[Vec3]) -> Vec<Vec3> {
    let count = 2000;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let mut free: Vec<(f64, Vec3)> = (0..count)
        .map(|k| {
            let z = 1.0 - 2.0 * (k as f64 + 0.5) / count as f64;
            let r = (1.0 - z * z).sqrt();
            let t = golden * k as f64;
            Vec3::new(r * t.cos(), r * t.sin(), z)
        })
        .map(|d| (clearance_angle(&d, normals), d))
        .filter(|(c, _)| *c >= 0.0)
        .collect();
    free.sort_by(|a, b| b.0.total_cmp(&a.0).then(b.1.z.total_cmp(&a.1.z)));
    free.into_iter().map(|(_, d)| d).collect()
}
