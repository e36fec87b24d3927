//! Searches over assembly orders for max(min(S) * min(G) * min(A)).
//!
//! - [`Search::Permutations`]: the paper's Alg. 1, the reference. Every order
//!   (lexicographic), its steps evaluated in turn; an infeasible step removes
//!   every order with the same prefix. Nothing is shared between orders.
//! - [`Search::Subsets`]: exact dynamic programming over placed sets. A step's
//!   qualities depend only on (S, j), so each is evaluated once (at most
//!   n * 2^(n-1)). Each reachable set keeps the Pareto front of the
//!   (min S, min G, min A) triples of its orders; the best product over the
//!   full set's front is the optimum (a dominated triple can never end with a
//!   larger product). The optimal orders, ties included, are then counted by
//!   dynamic programming over (placed set, running minima) states of the
//!   memoised evaluations, cut wherever the running product falls below the
//!   optimum, and the first few listed by a walk that only enters states with
//!   an optimal completion: neither step grows with the number of ties (n! for
//!   n identical free parts).

use super::evaluate::{Evaluator, StepEval};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Which search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Search {
    /// The default: [`Search::Subsets`] up to [`AUTO_SUBSETS_UP_TO`] moved
    /// parts, [`Search::BestFirst`] above. Results name the search used.
    Auto,
    /// Dynamic programming over placed sets: every feasible subset.
    Subsets,
    /// Best-first over placed sets with an admissible bound
    /// ([`super::best_first`]): exact, without every feasible subset.
    BestFirst,
    /// The paper's Alg. 1 over all n! orders.
    Permutations,
}

/// [`Search::Auto`] uses the subset search up to this many moved parts: its
/// whole lattice (every feasible subset) then stays small enough, and it
/// gives the most complete failure reasons and fallback orders.
pub const AUTO_SUBSETS_UP_TO: usize = 20;

/// The subset search gives up when its lattice holds more feasible sets
/// than this (memory: a front per set).
pub const SUBSET_LATTICE_LIMIT: usize = 2_000_000;

impl Search {
    /// The search [`Search::Auto`] stands for with `moved` parts to place;
    /// any other search is itself.
    pub fn resolve(self, moved: usize) -> Search {
        match self {
            Search::Auto if moved <= AUTO_SUBSETS_UP_TO => Search::Subsets,
            Search::Auto => Search::BestFirst,
            other => other,
        }
    }
}

/// Relative tolerance under which two scores tie.
pub const TIE_TOLERANCE: f64 = 1e-9;

/// Memoised evaluations, keyed by (placed set, next part).
pub type Memo = HashMap<(u64, usize), Arc<StepEval>>;

/// The result of a search.
pub struct SearchResult {
    /// The best score (0 when no order is feasible).
    pub best: f64,
    /// The first `max_orders` (of the evaluator's options) orders with the
    /// best score (part indices), in lexicographic order.
    pub optimal: Vec<Vec<usize>>,
    /// How many orders have the best score, listed or not (0 when none is feasible).
    pub optimal_count: u128,
    /// False when `optimal_count` is a lower bound: the best-first search
    /// stopped counting ties on a plateau too large to walk.
    pub optimal_count_exact: bool,
    /// Evaluations computed.
    pub evaluations: usize,
    /// Placed sets whose steps were evaluated (for the subset search: every
    /// feasible set, the size of its lattice).
    pub sets_expanded: usize,
    /// Every evaluation made (for listing orders without evaluating again).
    pub memo: Memo,
}

/// The score of per-step values: min(S) * min(G) * min(A) over the steps of
/// parts that are moved (a fixed part's step takes no part; 0 without any).
pub fn score(steps: &[&StepEval]) -> f64 {
    if steps.iter().any(|s| !s.feasible()) || steps.iter().all(|s| s.fixed) {
        return 0.0;
    }
    product(&steps.iter().fold(NO_STEP, |m, e| with_step(m, e)))
}

/// The running minima after step `e` (unchanged by a fixed part's step).
pub(super) fn with_step(m: Minima, e: &StepEval) -> Minima {
    if e.fixed {
        return m;
    }
    (m.0.min(e.stability), m.1.min(e.graspability as f64), m.2.min(e.assemblability))
}

/// The fixed parts of the evaluator's scene in scene order (every order's
/// prefix) and their set.
pub(super) fn fixed_prefix(evaluator: &Evaluator) -> (Vec<usize>, u64) {
    let fixed = evaluator.scene.fixed_parts();
    let set = fixed.iter().fold(0u64, |set, &i| set | (1 << i));
    (fixed, set)
}

/// The memo entries of the fixed prefix: each fixed part placed onto the
/// fixed parts before it, not evaluated ([`StepEval::fixed`]).
pub(super) fn fixed_steps(fixed: &[usize]) -> Memo {
    let mut memo = Memo::new();
    let mut placed = 0u64;
    for &i in fixed {
        memo.insert((placed, i), Arc::new(StepEval::fixed()));
        placed |= 1 << i;
    }
    memo
}

/// True when two scores tie within [`TIE_TOLERANCE`] (relative).
pub fn ties(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIE_TOLERANCE * a.abs().max(b.abs())
}

/// The paper's Alg. 1: all n! orders with progressive removal of infeasible prefixes.
pub fn permutations(evaluator: &Evaluator, deadline: Option<std::time::Instant>) -> Result<SearchResult, String> {
    let n = evaluator.scene.parts.len();
    // The fixed parts first, then every permutation of the others.
    let (mut order, fixed_set) = fixed_prefix(evaluator);
    let f = order.len();
    order.extend((0..n).filter(|i| fixed_set & (1 << i) == 0));
    let mut best = 0.0;
    let mut ties_found = Ties::new(evaluator.options.max_orders);
    let mut evaluations = 0;
    let mut memo = Memo::new();
    let mut infeasible_prefix: Option<Vec<usize>> = None;
    loop {
        if deadline.is_some_and(|d| std::time::Instant::now() > d) {
            return Err(format!("the permutation search ran out of time after {evaluations} evaluations"));
        }
        let skip = infeasible_prefix.as_ref().is_some_and(|p| order.starts_with(p));
        if !skip {
            infeasible_prefix = None;
            let mut steps: Vec<Arc<StepEval>> = Vec::new();
            let mut placed = 0u64;
            for (k, &j) in order.iter().enumerate() {
                let e = Arc::new(evaluator.evaluate(placed, j));
                evaluations += usize::from(!e.fixed);
                memo.entry((placed, j)).or_insert_with(|| e.clone());
                let feasible = e.feasible();
                steps.push(e);
                if !feasible {
                    infeasible_prefix = Some(order[..=k].to_vec());
                    break;
                }
                placed |= 1 << j;
            }
            if infeasible_prefix.is_none() {
                let refs: Vec<&StepEval> = steps.iter().map(|s| s.as_ref()).collect();
                let s = score(&refs);
                if s > best && !ties(s, best) {
                    best = s;
                    ties_found.restart(&order);
                } else if ties(s, best) && s > 0.0 {
                    ties_found.add(&order);
                }
            }
        }
        if !next_permutation(&mut order[f..]) {
            break;
        }
    }
    let sets_expanded = memo.keys().map(|(placed, _)| *placed).collect::<std::collections::HashSet<_>>().len();
    Ok(SearchResult { best, optimal: ties_found.listed, optimal_count: ties_found.count, optimal_count_exact: true, evaluations, sets_expanded, memo })
}

/// The orders tying the best score so far, in the order found: counted, and
/// the first `max` kept (memory bounded however many tie).
struct Ties {
    max: usize,
    listed: Vec<Vec<usize>>,
    count: u128,
}

impl Ties {
    fn new(max: usize) -> Ties {
        Ties { max: max.max(1), listed: Vec::new(), count: 0 }
    }

    /// A new best: `order` is its only tie so far.
    fn restart(&mut self, order: &[usize]) {
        self.listed.clear();
        self.count = 0;
        self.add(order);
    }

    fn add(&mut self, order: &[usize]) {
        self.count = self.count.saturating_add(1);
        if self.listed.len() < self.max {
            self.listed.push(order.to_vec());
        }
    }
}

/// Advances to the next lexicographic permutation; false after the last.
pub fn next_permutation(v: &mut [usize]) -> bool {
    let Some(i) = (1..v.len()).rev().find(|&i| v[i - 1] < v[i]) else { return false };
    let j = (i..v.len()).rev().find(|&j| v[j] > v[i - 1]).unwrap_or(i);
    v.swap(i - 1, j);
    v[i..].reverse();
    true
}

/// Exact dynamic programming over placed sets; evaluations of a layer run in
/// parallel. Fails only when the lattice outgrows [`SUBSET_LATTICE_LIMIT`].
pub fn subsets(evaluator: &Evaluator) -> Result<SearchResult, String> {
    subsets_until(evaluator, None)
}

/// [`subsets`] that gives up (with the number of subset layers completed) once
/// `deadline` has passed, checked between layers, or when the lattice
/// outgrows [`SUBSET_LATTICE_LIMIT`].
pub fn subsets_until(evaluator: &Evaluator, deadline: Option<std::time::Instant>) -> Result<SearchResult, String> {
    let n = evaluator.scene.parts.len();
    let full: u64 = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
    // The search starts from the fixed parts, placed and not evaluated.
    let (fixed, fixed_set) = fixed_prefix(evaluator);
    let mut fronts: HashMap<u64, Vec<Minima>> = HashMap::new();
    fronts.insert(fixed_set, vec![NO_STEP]);
    let mut memo = fixed_steps(&fixed);
    let mut layer: Vec<u64> = vec![fixed_set];
    for done in fixed.len()..n {
        if deadline.is_some_and(|d| std::time::Instant::now() > d) {
            return Err(format!("time limit reached in the sequence search after {done} of {n} subset layers"));
        }
        let jobs: Vec<(u64, usize)> = layer.iter().flat_map(|&s| (0..n).filter(move |j| s & (1 << j) == 0).map(move |j| (s, j))).collect();
        let results: Vec<((u64, usize), StepEval)> = jobs.par_iter().map(|&(s, j)| ((s, j), evaluator.evaluate(s, j))).collect();
        let mut next: Vec<u64> = Vec::new();
        for ((s, j), e) in results {
            let e = Arc::new(e);
            memo.insert((s, j), e.clone());
            if !e.feasible() {
                continue;
            }
            let target = s | (1 << j);
            let sources = fronts.get(&s).cloned().unwrap_or_default();
            let front = fronts.entry(target).or_insert_with(|| {
                next.push(target);
                Vec::new()
            });
            for src in &sources {
                insert_pareto_minima(front, with_step(*src, &e));
            }
        }
        next.sort_unstable();
        if fronts.len() > SUBSET_LATTICE_LIMIT {
            return Err(format!(
                "the feasible-subset lattice holds more than {SUBSET_LATTICE_LIMIT} sets after {} of {n} layers: use --search best-first",
                done + 1
            ));
        }
        layer = next;
    }
    let evaluations = memo.len() - fixed.len();
    let Some(final_front) = fronts.get(&full) else {
        return Ok(SearchResult { best: 0.0, optimal: Vec::new(), optimal_count: 0, optimal_count_exact: true, evaluations, sets_expanded: fronts.len(), memo });
    };
    let best = final_front.iter().map(product).fold(0.0, f64::max);
    let mut paths = OptimalPaths::new(n, full, &memo, best);
    let optimal_count = paths.count(0, NO_STEP);
    let optimal = paths.list(evaluator.options.max_orders.max(1));
    Ok(SearchResult { best, optimal, optimal_count, optimal_count_exact: true, evaluations, sets_expanded: fronts.len(), memo })
}

/// Running minima (S, G, A) of an order's prefix.
pub(super) type Minima = (f64, f64, f64);

/// The minima before the first step.
pub(super) const NO_STEP: Minima = (f64::INFINITY, f64::INFINITY, f64::INFINITY);

pub(super) fn product(m: &Minima) -> f64 {
    m.0 * m.1 * m.2
}

/// The optimal orders as paths through the memoised evaluations: a state is
/// (placed set, running minima), and every step from a reachable set was
/// evaluated, so nothing is evaluated again. A step whose running product is
/// already below `best` is cut (minima only fall). The fronts cannot tell the
/// ties themselves: a triple dominated at some set can become equal to its
/// dominator after a later step lowers both minima.
pub(super) struct OptimalPaths<'a> {
    n: usize,
    full: u64,
    memo: &'a Memo,
    best: f64,
    /// Per state, how many completions to the full set tie `best`. Bounded by
    /// the memo's size times the distinct minima per set, never by n!.
    completions: HashMap<(u64, [u64; 3]), u128>,
}

impl<'a> OptimalPaths<'a> {
    /// The optimal orders among the evaluations of `memo` for `n` parts.
    pub(super) fn new(n: usize, full: u64, memo: &'a Memo, best: f64) -> OptimalPaths<'a> {
        OptimalPaths { n, full, memo, best, completions: HashMap::new() }
    }

    /// The minima after placing `j` onto `placed`, unless j is placed, its step
    /// infeasible, or the running product already below the optimum.
    fn step(&self, placed: u64, minima: Minima, j: usize) -> Option<Minima> {
        if placed & (1 << j) != 0 {
            return None;
        }
        let e = self.memo.get(&(placed, j)).filter(|e| e.feasible())?;
        let m = with_step(minima, e);
        let bound = product(&m);
        (!(bound < self.best && !ties(bound, self.best))).then_some(m)
    }

    /// How many orders extending the state (placed, minima) score the optimum
    /// (saturating; 20! fits easily in u128).
    pub(super) fn count(&mut self, placed: u64, minima: Minima) -> u128 {
        if placed == self.full {
            return u128::from(self.best > 0.0 && ties(product(&minima), self.best));
        }
        let key = (placed, [minima.0.to_bits(), minima.1.to_bits(), minima.2.to_bits()]);
        if let Some(&c) = self.completions.get(&key) {
            return c;
        }
        let mut total: u128 = 0;
        for j in 0..self.n {
            if let Some(m) = self.step(placed, minima, j) {
                total = total.saturating_add(self.count(placed | (1 << j), m));
            }
        }
        self.completions.insert(key, total);
        total
    }

    /// The first `max` optimal orders in lexicographic order: a depth-first
    /// walk entering only states with an optimal completion, so each listed
    /// order costs at most n * n steps, however many prefixes lead nowhere.
    pub(super) fn list(&mut self, max: usize) -> Vec<Vec<usize>> {
        let mut out = Vec::new();
        if self.count(0, NO_STEP) > 0 {
            self.walk(0, NO_STEP, &mut Vec::new(), &mut out, max);
        }
        out
    }

    fn walk(&mut self, placed: u64, minima: Minima, prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>, max: usize) {
        if placed == self.full {
            out.push(prefix.clone());
            return;
        }
        for j in 0..self.n {
            if out.len() >= max {
                return;
            }
            let Some(m) = self.step(placed, minima, j) else { continue };
            if self.count(placed | (1 << j), m) == 0 {
                continue;
            }
            prefix.push(j);
            self.walk(placed | (1 << j), m, prefix, out, max);
            prefix.pop();
        }
    }
}

/// Adds `m` to a Pareto front of minima unless an entry dominates it (or
/// equals it), removing the entries it dominates; true when added.
pub(super) fn insert_pareto_minima(front: &mut Vec<Minima>, m: Minima) -> bool {
    let dominates = |a: &Minima, b: &Minima| a.0 >= b.0 && a.1 >= b.1 && a.2 >= b.2;
    if front.iter().any(|e| dominates(e, &m)) {
        return false;
    }
    front.retain(|e| !dominates(&m, e));
    front.push(m);
    true
}
