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
//!   larger product). The optimal orders, ties included, are then listed by a
//!   walk over the memoised evaluations, cut wherever the running product
//!   falls below the optimum.

use super::evaluate::{Evaluator, StepEval};
use rayon::prelude::*;
use std::collections::HashMap;
use std::sync::Arc;

/// Which search.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Search {
    /// Dynamic programming over placed sets (default).
    Subsets,
    /// The paper's Alg. 1 over all n! orders.
    Permutations,
}

/// Relative tolerance under which two scores tie.
pub const TIE_TOLERANCE: f64 = 1e-9;

/// Memoised evaluations, keyed by (placed set, next part).
pub type Memo = HashMap<(u64, usize), Arc<StepEval>>;

/// The result of a search.
pub struct SearchResult {
    /// The best score (0 when no order is feasible).
    pub best: f64,
    /// Every order with the best score (part indices), lexicographic.
    pub optimal: Vec<Vec<usize>>,
    /// Evaluations computed.
    pub evaluations: usize,
    /// Every evaluation made (for listing orders without evaluating again).
    pub memo: Memo,
}

/// The score of per-step values: min(S) * min(G) * min(A).
pub fn score(steps: &[&StepEval]) -> f64 {
    if steps.iter().any(|s| !s.feasible()) || steps.is_empty() {
        return 0.0;
    }
    let (s, g, a) = minima(steps);
    s * g * a
}

fn minima(steps: &[&StepEval]) -> (f64, f64, f64) {
    steps.iter().fold((f64::INFINITY, f64::INFINITY, f64::INFINITY), |(s, g, a), e| {
        (s.min(e.stability), g.min(e.graspability as f64), a.min(e.assemblability))
    })
}

fn ties(a: f64, b: f64) -> bool {
    (a - b).abs() <= TIE_TOLERANCE * a.abs().max(b.abs())
}

/// The paper's Alg. 1: all n! orders with progressive removal of infeasible prefixes.
pub fn permutations(evaluator: &Evaluator, deadline: Option<std::time::Instant>) -> Result<SearchResult, String> {
    let n = evaluator.scene.parts.len();
    let mut order: Vec<usize> = (0..n).collect();
    let mut best = 0.0;
    let mut optimal: Vec<Vec<usize>> = Vec::new();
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
                evaluations += 1;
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
                    optimal = vec![order.clone()];
                } else if ties(s, best) && s > 0.0 {
                    optimal.push(order.clone());
                }
            }
        }
        if !next_permutation(&mut order) {
            break;
        }
    }
    Ok(SearchResult { best, optimal, evaluations, memo })
}

/// Advances to the next lexicographic permutation; false after the last.
pub fn next_permutation(v: &mut [usize]) -> bool {
    let Some(i) = (1..v.len()).rev().find(|&i| v[i - 1] < v[i]) else { return false };
    let j = (i..v.len()).rev().find(|&j| v[j] > v[i - 1]).unwrap_or(i);
    v.swap(i - 1, j);
    v[i..].reverse();
    true
}

#[derive(Clone)]
struct FrontEntry {
    minima: (f64, f64, f64),
}

/// Exact dynamic programming over placed sets; evaluations of a layer run in parallel.
pub fn subsets(evaluator: &Evaluator) -> SearchResult {
    // Without a deadline the search cannot time out.
    subsets_until(evaluator, None).unwrap_or_else(|_| SearchResult { best: 0.0, optimal: Vec::new(), evaluations: 0, memo: Memo::new() })
}

/// [`subsets`] that gives up (with the number of subset layers completed) once
/// `deadline` has passed; checked between layers.
pub fn subsets_until(evaluator: &Evaluator, deadline: Option<std::time::Instant>) -> Result<SearchResult, String> {
    let n = evaluator.scene.parts.len();
    let full: u64 = if n == 64 { u64::MAX } else { (1u64 << n) - 1 };
    let mut fronts: HashMap<u64, Vec<FrontEntry>> = HashMap::new();
    fronts.insert(0, vec![FrontEntry { minima: (f64::INFINITY, f64::INFINITY, f64::INFINITY) }]);
    let mut memo = Memo::new();
    let mut layer: Vec<u64> = vec![0];
    for done in 0..n {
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
                let m = (src.minima.0.min(e.stability), src.minima.1.min(e.graspability as f64), src.minima.2.min(e.assemblability));
                insert_pareto(front, m);
            }
        }
        next.sort_unstable();
        layer = next;
    }
    let evaluations = memo.len();
    let Some(final_front) = fronts.get(&full) else {
        return Ok(SearchResult { best: 0.0, optimal: Vec::new(), evaluations, memo });
    };
    let product = |m: &(f64, f64, f64)| m.0 * m.1 * m.2;
    let best = final_front.iter().map(|e| product(&e.minima)).fold(0.0, f64::max);
    let mut optimal = Vec::new();
    collect_optimal(n, &memo, best, 0, (f64::INFINITY, f64::INFINITY, f64::INFINITY), &mut Vec::new(), &mut optimal);
    Ok(SearchResult { best, optimal, evaluations, memo })
}

/// Every order whose score ties `best`, by a depth-first walk over the memo (no
/// new evaluations: every step from a reachable set was evaluated). A prefix
/// whose running product is already below `best` is cut: minima only fall.
/// The fronts cannot list the ties themselves: a triple dominated at some set
/// can become equal to its dominator after a later step lowers both minima.
fn collect_optimal(n: usize, memo: &Memo, best: f64, placed: u64, minima: (f64, f64, f64), prefix: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
    if prefix.len() == n {
        if best > 0.0 && ties(minima.0 * minima.1 * minima.2, best) {
            out.push(prefix.clone());
        }
        return;
    }
    for j in 0..n {
        if placed & (1 << j) != 0 {
            continue;
        }
        let Some(e) = memo.get(&(placed, j)).filter(|e| e.feasible()) else { continue };
        let m = (minima.0.min(e.stability), minima.1.min(e.graspability as f64), minima.2.min(e.assemblability));
        let bound = m.0 * m.1 * m.2;
        if bound < best && !ties(bound, best) {
            continue;
        }
        prefix.push(j);
        collect_optimal(n, memo, best, placed | (1 << j), m, prefix, out);
        prefix.pop();
    }
}

fn insert_pareto(front: &mut Vec<FrontEntry>, m: (f64, f64, f64)) {
    let dominates = |a: &(f64, f64, f64), b: &(f64, f64, f64)| a.0 >= b.0 && a.1 >= b.1 && a.2 >= b.2;
    if front.iter().any(|e| dominates(&e.minima, &m)) {
        return;
    }
    front.retain(|e| !dominates(&m, &e.minima));
    front.push(FrontEntry { minima: m });
}
