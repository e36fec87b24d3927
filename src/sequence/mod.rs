//! The assembly sequence planner of Wan, Harada and Nagata (2016): for every
//! candidate order, the stability, graspability and assemblability of each
//! step; the optimum max(min(S) * min(G) * min(A)) with its ties; and a reason
//! for every infeasible order.

pub mod assemblability;
pub mod best_first;
pub mod evaluate;
pub mod search;
/// The paper's stability S (it lives with the geometry: the scene's loader
/// uses it too, to settle parts the CAD leaves floating).
pub use crate::geometry::stability;

pub use evaluate::{AssemblabilityMode, Evaluator, SequenceOptions, StepEval, DEFAULT_MAX_ORDERS};
pub use search::Search;

use crate::grasp::GraspSet;
use crate::scene::{ContactGraph, Scene};
use search::{score, ties, Memo};
use std::sync::Arc;

/// Orders are all listed up to this many (6!); above, the listed optimal ones and the best others.
pub const LIST_ALL_ORDERS_UP_TO: usize = 720;
/// How many of the best non-optimal orders are listed when not all orders are.
pub const LISTED_BEST_ORDERS: usize = 100;
/// Feasible prefixes the walk for the best non-optimal orders visits at most.
const BEST_ORDERS_WALK: usize = 200_000;
/// The most parts the sequence planner takes: its searches keep per-subset
/// state, up to 2^n sets and n * 2^(n-1) evaluations.
pub const MAX_PARTS: usize = 64;

/// Refuses a scene with more than [`MAX_PARTS`] parts, naming the scene file
/// (bad input, exit 2). Loading, `check` and `grasps` take any number of parts.
pub fn check_part_count(scene: &Scene) -> crate::Result<()> {
    let n = scene.parts.len();
    if n > MAX_PARTS {
        let reason = format!("the sequence planner handles at most {MAX_PARTS} parts; the scene has {n} (check and grasps take any number)");
        return Err(crate::Error::input(&scene.path, "part", reason));
    }
    Ok(())
}

/// One order and its per-step qualities (cut at the first failing step).
#[derive(Debug, Clone)]
pub struct OrderResult {
    /// Part indices, first placed first.
    pub order: Vec<usize>,
    /// The evaluated steps, up to and including the failing one.
    pub steps: Vec<Arc<StepEval>>,
    /// min(S) * min(G) * min(A), 0 when infeasible.
    pub score: f64,
}

impl OrderResult {
    /// The first failing step, if any.
    pub fn failed_step(&self) -> Option<usize> {
        self.steps.iter().position(|s| !s.feasible())
    }
}

/// What the sequence planner found.
pub struct SequenceResult {
    /// The search used.
    pub search: Search,
    /// Options used.
    pub options: SequenceOptions,
    /// n!.
    pub orders_total: u128,
    /// Listed orders, best first: all when n! <= 720, else the listed optimal
    /// ones (`optimal`) and up to [`LISTED_BEST_ORDERS`] of the best others.
    pub orders: Vec<OrderResult>,
    /// The first `options.max_orders` orders with the best score, lexicographic by part index.
    pub optimal: Vec<Vec<usize>>,
    /// How many orders have the best score, listed or not (counted, never enumerated).
    pub optimal_count: u128,
    /// False when `optimal_count` is only a lower bound (the best-first
    /// search met more ties than it walks).
    pub optimal_count_exact: bool,
    /// The best score (0: no feasible order).
    pub best: f64,
    /// (placed set, part) evaluations the search computed (the listing of all
    /// orders of a small scene may add some, not counted).
    pub evaluations: usize,
    /// Placed sets whose steps the search evaluated: for the subset search,
    /// the size of the feasible-subset lattice.
    pub sets_expanded: usize,
    /// Where the search got stuck: the failures after the most parts placed.
    pub deepest_failures: DeepestFailures,
    /// Wall time, ms.
    pub elapsed_ms: f64,
}

impl SequenceResult {
    /// True when more orders tie the optimum than `optimal` lists.
    pub fn optimal_truncated(&self) -> bool {
        self.optimal_count > self.optimal.len() as u128
    }
}

/// The failing evaluations after the largest feasible prefix the search reached,
/// grouped by the quality that failed: what a user changes to make more of the
/// product assemblable, for any number of parts (orders need not be listed).
#[derive(Debug, Clone, Default)]
pub struct DeepestFailures {
    /// Parts placed before these failures (0 when nothing failed).
    pub placed_parts: usize,
    /// Per failed quality ("stability", "graspability", "assemblability"): how
    /// many (placed set, part) evaluations failed there, and the first one's
    /// part indices (placed, then the part) and reason.
    pub by_cause: Vec<FailureCause>,
}

/// One group of [`DeepestFailures`].
#[derive(Debug, Clone)]
pub struct FailureCause {
    /// The quality that failed.
    pub quality: &'static str,
    /// Failed evaluations of this quality at that depth.
    pub count: usize,
    /// An example, smallest (placed set, part) first: the parts already placed.
    pub example_placed: Vec<usize>,
    /// The example's part.
    pub example_part: usize,
    /// The example's reason.
    pub example_reason: String,
}

impl DeepestFailures {
    /// Groups the failed evaluations of `memo` made after the most parts placed.
    fn from_memo(memo: &Memo) -> DeepestFailures {
        let failed = || memo.iter().filter(|(_, e)| !e.feasible());
        let Some(depth) = failed().map(|((placed, _), _)| placed.count_ones() as usize).max() else {
            return DeepestFailures::default();
        };
        // Deterministic: smallest (placed, part) key first within each cause.
        let mut at: Vec<(&(u64, usize), &Arc<StepEval>)> = failed().filter(|((placed, _), _)| placed.count_ones() as usize == depth).collect();
        at.sort_by_key(|(k, _)| **k);
        let mut by_cause: Vec<FailureCause> = Vec::new();
        for ((placed, part), e) in at {
            let quality = e.failed_quality.unwrap_or("unknown");
            match by_cause.iter_mut().find(|c| c.quality == quality) {
                Some(c) => c.count += 1,
                None => by_cause.push(FailureCause {
                    quality,
                    count: 1,
                    example_placed: (0..64).filter(|b| placed & (1u64 << b) != 0).collect(),
                    example_part: *part,
                    example_reason: e.failure.clone().unwrap_or_default(),
                }),
            }
        }
        by_cause.sort_by(|a, b| b.count.cmp(&a.count).then(a.quality.cmp(b.quality)));
        DeepestFailures { placed_parts: depth, by_cause }
    }
}

/// Plans the sequence of `scene`.
pub fn plan(
    scene: &Scene,
    contacts: &ContactGraph,
    grasps: &[Arc<GraspSet>],
    options: SequenceOptions,
    search: Search,
    deadline: Option<std::time::Instant>,
) -> crate::Result<SequenceResult> {
    plan_with_reachability(scene, contacts, grasps, options, search, deadline, None)
}

/// [`plan`], counting only the grasps marked reachable (per part, per grasp id)
/// as accessible: the robot-aware graspability of `--graspability reachable`.
pub fn plan_with_reachability(
    scene: &Scene,
    contacts: &ContactGraph,
    grasps: &[Arc<GraspSet>],
    options: SequenceOptions,
    search: Search,
    deadline: Option<std::time::Instant>,
    reachable: Option<&[Vec<bool>]>,
) -> crate::Result<SequenceResult> {
    let started = std::time::Instant::now();
    check_part_count(scene)?;
    let n = scene.parts.len();
    let evaluator = Evaluator { scene, contacts, grasps, options, reachable, sweeps: Default::default() };
    // Orders begin with the fixed parts in scene order: only the others are permuted.
    let fixed = scene.fixed_parts();
    let search = search.resolve(n - fixed.len());
    let mut found = match search {
        Search::Auto | Search::Subsets => search::subsets_until(&evaluator, deadline),
        Search::BestFirst => best_first::best_first(&evaluator, deadline),
        Search::Permutations => search::permutations(&evaluator, deadline),
    }
    .map_err(crate::Error::Infeasible)?;
    let orders_total: u128 = (1..=(n - fixed.len()) as u128).product();
    let deepest_failures = DeepestFailures::from_memo(&found.memo);
    let orders = list_orders(&evaluator, &fixed, &mut found.memo, &found.optimal, found.best, orders_total);
    Ok(SequenceResult {
        search,
        options,
        orders_total,
        orders,
        optimal: found.optimal,
        optimal_count: found.optimal_count,
        optimal_count_exact: found.optimal_count_exact,
        best: found.best,
        evaluations: found.evaluations,
        sets_expanded: found.sets_expanded,
        deepest_failures,
        elapsed_ms: started.elapsed().as_secs_f64() * 1e3,
    })
}

/// Lists orders from the memo: all of them (the `fixed` parts first, then
/// every permutation of the others) when `total` <= [`LIST_ALL_ORDERS_UP_TO`],
/// evaluating the steps a best-first search skipped; else the listed
/// `optimal` ones and the best others found by a bounded walk over the memo.
/// Never more than that, however many orders tie (the unlisted ties are
/// counted elsewhere).
fn list_orders(evaluator: &Evaluator, fixed: &[usize], memo: &mut Memo, optimal: &[Vec<usize>], best: f64, total: u128) -> Vec<OrderResult> {
    let n = evaluator.scene.parts.len();
    let mut out = Vec::new();
    if total <= LIST_ALL_ORDERS_UP_TO as u128 {
        let mut order: Vec<usize> = fixed.to_vec();
        order.extend((0..n).filter(|i| !fixed.contains(i)));
        loop {
            evaluate_missing(evaluator, &order, memo);
            out.push(order_result(&order, memo));
            if !search::next_permutation(&mut order[fixed.len()..]) {
                break;
            }
        }
    } else {
        out.extend(optimal.iter().map(|o| order_result(o, memo)));
        let mut walk = BestOthers { n, memo, best, budget: BEST_ORDERS_WALK, found: Vec::new() };
        walk.walk(0, &mut Vec::new());
        out.extend(walk.finish());
    }
    out.sort_by(best_first);
    out
}

/// Higher score first, ties in lexicographic order of part index.
fn best_first(a: &OrderResult, b: &OrderResult) -> std::cmp::Ordering {
    b.score.total_cmp(&a.score).then(a.order.cmp(&b.order))
}

/// The best complete orders that do not tie the optimum (those are listed
/// from the search's ties), found by a depth-first walk of at most `budget`
/// feasible prefixes over the memo.
struct BestOthers<'a> {
    n: usize,
    memo: &'a Memo,
    best: f64,
    budget: usize,
    /// Kept to at most 2 * LISTED_BEST_ORDERS: trimming the sorted list as it
    /// grows keeps the same best ones as sorting everything at the end.
    found: Vec<OrderResult>,
}

impl BestOthers<'_> {
    fn walk(&mut self, placed: u64, prefix: &mut Vec<usize>) {
        if self.budget == 0 {
            return;
        }
        self.budget -= 1;
        if prefix.len() == self.n {
            let o = order_result(prefix, self.memo);
            if !(self.best > 0.0 && ties(o.score, self.best)) {
                self.found.push(o);
            }
            if self.found.len() > 2 * LISTED_BEST_ORDERS {
                self.trim();
            }
            return;
        }
        for j in 0..self.n {
            if placed & (1 << j) == 0 && self.memo.get(&(placed, j)).is_some_and(|e| e.feasible()) {
                prefix.push(j);
                self.walk(placed | (1 << j), prefix);
                prefix.pop();
            }
        }
    }

    fn trim(&mut self) {
        self.found.sort_by(best_first);
        self.found.truncate(LISTED_BEST_ORDERS);
    }

    fn finish(mut self) -> Vec<OrderResult> {
        self.trim();
        self.found
    }
}

/// Evaluates the steps of `order` that `memo` lacks, up to its first
/// infeasible step.
fn evaluate_missing(evaluator: &Evaluator, order: &[usize], memo: &mut Memo) {
    let mut placed = 0u64;
    for &j in order {
        let e = memo.entry((placed, j)).or_insert_with(|| Arc::new(evaluator.evaluate(placed, j)));
        if !e.feasible() {
            return;
        }
        placed |= 1 << j;
    }
}

fn order_result(order: &[usize], memo: &Memo) -> OrderResult {
    let mut steps = Vec::new();
    let mut placed = 0u64;
    for &j in order {
        let Some(e) = memo.get(&(placed, j)) else { break };
        steps.push(e.clone());
        if !e.feasible() {
            break;
        }
        placed |= 1 << j;
    }
    let refs: Vec<&StepEval> = steps.iter().map(|s| s.as_ref()).collect();
    let complete = steps.len() == order.len();
    OrderResult { order: order.to_vec(), score: if complete { score(&refs) } else { 0.0 }, steps }
}
