//! Best-first search over (placed set, running minima) states with an
//! admissible bound: exact like [`super::search::subsets`], without visiting
//! every feasible subset.
//!
//! The score of an order is min(S) * min(G) * min(A) over its steps, so the
//! best completion of a prefix can never beat
//!
//! ```text
//! min(S_prefix, pi/2) * min(G_prefix, min over unplaced k of G(k | placed)) * min(A_prefix, A_max)
//! ```
//!
//! - S: a tipping angle is at most pi/2 (`stability::tipping` measures it
//!   between the vertical and a vector that points up or sideways).
//! - G: the accessible grasps of part k onto a placed set are those whose
//!   hand misses the table and every placed part, so placing more parts can
//!   only remove grasps: G(k | T) <= G(k | S) for every T containing S. The
//!   graspability of every unplaced part is counted when a set is expanded;
//!   a part whose step there fails for stability (it is placed later) keeps
//!   the count of a subset, from the start set (every part counted) down.
//! - A: the largest value of the assemblability mode.
//!
//! The bound of a child never exceeds its parent's, so states leave the queue
//! in non-increasing bound: the first complete order to leave it is optimal,
//! proven without expanding any state whose bound is below the optimum. The
//! states whose bound ties the optimum are expanded too, so that every
//! co-optimal order is counted (up to [`TIE_PLATEAU_LIMIT`] sets: beyond it
//! the count is a lower bound, and said so).

use super::evaluate::{Evaluator, StepEval};
use super::search::{fixed_prefix, fixed_steps, insert_pareto_minima, product, ties, with_step, Minima, OptimalPaths, SearchResult, NO_STEP};
use rayon::prelude::*;
use std::cmp::{Ordering, Reverse};
use std::collections::{BinaryHeap, HashMap};
use std::sync::Arc;

/// Sets expanded after the optimum is proven, while counting its ties: past
/// this many the count stops and is reported as a lower bound (n identical
/// free parts tie in all 2^n sets).
pub const TIE_PLATEAU_LIMIT: usize = 50_000;

/// At most this many states of the same bound and depth are expanded together.
const BATCH: usize = 8;

/// A queued state: its bound first (larger first); among equal bounds the
/// deeper state (more parts placed), so that a plateau of ties is walked
/// depth-first and its first complete order found after about n
/// expansions; then a deterministic order (smaller set, larger minima).
struct Queued {
    bound: f64,
    set: u64,
    minima: Minima,
}

impl Queued {
    fn key(&self) -> (u64, u32, Reverse<u64>, [u64; 3]) {
        // Bounds and minima are >= 0 (or +inf): their bits order like the values.
        (self.bound.to_bits(), self.set.count_ones(), Reverse(self.set), [self.minima.0.to_bits(), self.minima.1.to_bits(), self.minima.2.to_bits()])
    }
}

impl PartialEq for Queued {
    fn eq(&self, other: &Self) -> bool {
        self.key() == other.key()
    }
}
impl Eq for Queued {}
impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Queued {
    fn cmp(&self, other: &Self) -> Ordering {
        self.key().cmp(&other.key())
    }
}

/// The evaluations of one expanded set: every step, and the graspability
/// bound of every part not in the set.
struct Expansion {
    steps: Vec<(usize, Arc<StepEval>)>,
    grasp_bound: HashMap<usize, f64>,
}

/// Best-first search; gives up once `deadline` has passed (checked per expansion).
pub fn best_first(evaluator: &Evaluator, deadline: Option<std::time::Instant>) -> Result<SearchResult, String> {
    best_first_counting_ties(evaluator, deadline, TIE_PLATEAU_LIMIT)
}

/// [`best_first`] that expands at most `plateau_limit` sets while counting the
/// optimum's ties (past it, the count is a lower bound).
pub fn best_first_counting_ties(evaluator: &Evaluator, deadline: Option<std::time::Instant>, plateau_limit: usize) -> Result<SearchResult, String> {
    let n = evaluator.scene.parts.len();
    let full: u64 = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
    let max_assemblability = evaluator.options.assemblability.max_value();
    let (fixed, fixed_set) = fixed_prefix(evaluator);
    let mut memo = fixed_steps(&fixed);
    let mut expanded: HashMap<u64, Expansion> = HashMap::new();
    // Per set, the Pareto front of the minima expanded from it.
    let mut fronts: HashMap<u64, Vec<Minima>> = HashMap::new();
    let mut queue = BinaryHeap::new();
    queue.push(Queued { bound: f64::INFINITY, set: fixed_set, minima: NO_STEP });
    let mut best = 0.0f64;
    let mut plateau_sets = 0usize;
    let mut ties_complete = true;
    // Per set, the tightest graspability bounds its expanded subsets gave.
    let mut inherited: HashMap<u64, Vec<f64>> = HashMap::new();
    inherited.insert(fixed_set, (0..n).map(|j| if fixed_set & (1 << j) != 0 { f64::INFINITY } else { evaluator.accessible_grasp_count(fixed_set, j) as f64 }).collect());
    'search: while let Some(top) = queue.pop() {
        if best > 0.0 && top.bound < best && !ties(top.bound, best) {
            break;
        }
        // States tying the top's bound at its depth may leave the queue in
        // any order: a few are expanded together, their evaluations in
        // parallel (few, to keep a plateau's walk depth-first).
        let mut batch = vec![top];
        while batch.len() < BATCH && queue.peek().is_some_and(|q| ties(q.bound, batch[0].bound) && q.set.count_ones() == batch[0].set.count_ones()) {
            batch.extend(queue.pop());
        }
        let mut states = Vec::new();
        for state in batch {
            if state.set == full {
                best = best.max(product(&state.minima));
            } else if insert_pareto_minima(fronts.entry(state.set).or_default(), state.minima) {
                states.push(state);
            }
        }
        let mut new_sets: Vec<u64> = states.iter().map(|s| s.set).filter(|s| !expanded.contains_key(s)).collect();
        new_sets.sort_unstable();
        new_sets.dedup();
        if !new_sets.is_empty() {
            if deadline.is_some_and(|d| std::time::Instant::now() > d) {
                return Err(format!("time limit reached in the best-first sequence search after expanding {} sets", expanded.len()));
            }
            if best > 0.0 {
                plateau_sets += new_sets.len();
                if plateau_sets > plateau_limit {
                    ties_complete = false;
                    break 'search;
                }
            }
            for (set, expansion) in expand(evaluator, &new_sets, &inherited) {
                for (j, e) in &expansion.steps {
                    memo.insert((set, *j), e.clone());
                }
                expanded.insert(set, expansion);
            }
        }
        for state in states {
            let Some(expansion) = expanded.get(&state.set) else { continue };
            for (j, e) in expansion.steps.iter().filter(|(_, e)| e.feasible()) {
                let child = state.set | (1 << j);
                let minima = with_step(state.minima, e);
                let grasp_bound = expansion.grasp_bound.iter().filter(|(k, _)| **k != *j).map(|(_, g)| *g).fold(f64::INFINITY, f64::min);
                let bound = if child == full {
                    product(&minima)
                } else {
                    minima.0.min(std::f64::consts::FRAC_PI_2) * minima.1.min(grasp_bound) * minima.2.min(max_assemblability)
                };
                if best > 0.0 && bound < best && !ties(bound, best) {
                    continue;
                }
                let bounds = inherited.entry(child).or_insert_with(|| vec![f64::INFINITY; n]);
                for (k, g) in &expansion.grasp_bound {
                    bounds[*k] = bounds[*k].min(*g);
                }
                queue.push(Queued { bound, set: child, minima });
            }
        }
    }
    let evaluations = memo.len() - fixed.len();
    let sets_expanded = expanded.len();
    if best <= 0.0 {
        return Ok(SearchResult { best: 0.0, optimal: Vec::new(), optimal_count: 0, optimal_count_exact: true, evaluations, sets_expanded, memo });
    }
    // Every state on an optimal order ties the optimum's bound, so its set
    // was expanded: the counting walk finds all of them in the memo.
    let mut paths = OptimalPaths::new(n, full, &memo, best);
    let optimal_count = paths.count(0, NO_STEP);
    let optimal = paths.list(evaluator.options.max_orders.max(1));
    Ok(SearchResult { best, optimal, optimal_count, optimal_count_exact: ties_complete, evaluations, sets_expanded, memo })
}

/// Evaluates every step from each of `sets` (all in parallel), and bounds
/// the graspability of every part not in a set: counted where its step
/// counted it, else the bound `inherited` from the set's expanded subsets.
fn expand(evaluator: &Evaluator, sets: &[u64], inherited: &HashMap<u64, Vec<f64>>) -> Vec<(u64, Expansion)> {
    let n = evaluator.scene.parts.len();
    let jobs: Vec<(u64, usize)> = sets.iter().flat_map(|&s| (0..n).filter(move |j| s & (1 << j) == 0).map(move |j| (s, j))).collect();
    let evaluated: Vec<(u64, usize, StepEval)> = jobs.par_iter().map(|&(s, j)| (s, j, evaluator.evaluate(s, j))).collect();
    let mut out: Vec<(u64, Expansion)> = sets.iter().map(|&s| (s, Expansion { steps: Vec::new(), grasp_bound: HashMap::new() })).collect();
    for (set, j, e) in evaluated {
        let Ok(at) = out.binary_search_by_key(&set, |(s, _)| *s) else { continue };
        // A step that failed for stability did not count its grasps.
        let grasps = if e.failed_quality == Some("stability") {
            inherited.get(&set).map_or(f64::INFINITY, |b| b[j])
        } else {
            e.graspability as f64
        };
        let expansion = &mut out[at].1;
        expansion.grasp_bound.insert(j, grasps);
        expansion.steps.push((j, Arc::new(e)));
    }
    out
}
