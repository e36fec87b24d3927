//! The `kumitate.sequence/1` document (SPEC 3), the text table like the paper's
//! Fig. 3, and the same table as sequence.svg.

use crate::math::{round9, rounded};
use crate::scene::Scene;
use crate::sequence::{OrderResult, SequenceResult};
use serde::Serialize;
use std::fmt::Write;

/// The document's schema string.
pub const SEQUENCE_SCHEMA: &str = "kumitate.sequence/1";

/// `kumitate.sequence/1`.
#[derive(Debug, Serialize)]
pub struct SequenceReport {
    pub schema: &'static str,
    pub scene: String,
    pub parts: Vec<String>,
    /// The fixed parts (held by a fixture), in scene order: every order begins with them.
    pub fixed_parts: Vec<String>,
    pub search: crate::sequence::Search,
    pub assemblability_mode: crate::sequence::AssemblabilityMode,
    pub repair_directions: bool,
    pub whole_stability: bool,
    /// The bound on the optimal orders listed (`--max-orders`).
    pub max_orders: usize,
    pub orders_total: u128,
    pub orders: Vec<OrderReport>,
    /// The first `max_orders` optimal orders, lexicographic by part index.
    pub optimal: Vec<Vec<String>>,
    /// How many orders are optimal (ties), listed or not.
    pub optimal_count: u128,
    /// True when `optimal_count` > the orders `optimal` lists.
    pub optimal_truncated: bool,
    /// False when `optimal_count` is a lower bound (the best-first search
    /// stopped walking a plateau of ties; the optimum itself is proven).
    pub optimal_count_exact: bool,
    pub best_score: f64,
    pub evaluations: usize,
    /// Placed sets whose steps the search evaluated (for `subsets`: the
    /// feasible-subset lattice).
    pub sets_expanded: usize,
    /// The failures after the most parts placed, by failed quality (any scene size).
    pub deepest_failures: DeepestFailuresReport,
    pub elapsed_ms: f64,
}

/// [`crate::sequence::DeepestFailures`] with part names.
#[derive(Debug, Serialize)]
pub struct DeepestFailuresReport {
    pub placed_parts: usize,
    pub by_cause: Vec<FailureCauseReport>,
}

/// One failed quality at the deepest level: how many evaluations, and the first.
#[derive(Debug, Serialize)]
pub struct FailureCauseReport {
    pub quality: &'static str,
    pub count: usize,
    pub example_placed: Vec<String>,
    pub example_part: String,
    pub example_reason: String,
}

/// One order. A fixed part's step is not evaluated: its `fixed` entry is
/// true and its stability, graspability, assemblability, case and direction
/// are null (it takes no part in the score's minima).
#[derive(Debug, Serialize)]
pub struct OrderReport {
    pub order: Vec<String>,
    pub fixed: Vec<bool>,
    pub feasible: bool,
    pub score: f64,
    pub stability: Vec<Option<f64>>,
    pub graspability: Vec<Option<usize>>,
    pub assemblability: Vec<Option<f64>>,
    pub assemblability_case: Vec<Option<&'static str>>,
    /// Per step: contact normals dropped as near-contacts (the free exact sweep moves into them).
    pub near_contacts: Vec<usize>,
    pub directions: Vec<Option<[f64; 3]>>,
    /// Per step: where the insertion starts, m from the goal along n_o (null for a fixed part).
    pub insertion_distances: Vec<Option<f64>>,
    pub accessible_grasps: Vec<Vec<usize>>,
    pub failed_step: Option<usize>,
    pub failure: Option<String>,
}

fn order_report(scene: &Scene, o: &OrderResult) -> OrderReport {
    let failed_step = o.failed_step();
    // A fixed part's values are not evaluated: null.
    let moved = |s: &&std::sync::Arc<crate::sequence::StepEval>| !s.fixed;
    OrderReport {
        order: o.order.iter().map(|&i| scene.parts[i].name.clone()).collect(),
        fixed: o.steps.iter().map(|s| s.fixed).collect(),
        feasible: failed_step.is_none() && o.steps.len() == o.order.len(),
        score: round9(o.score),
        stability: o.steps.iter().map(|s| Some(s).filter(moved).map(|s| round9(s.stability))).collect(),
        graspability: o.steps.iter().map(|s| Some(s).filter(moved).map(|s| s.graspability)).collect(),
        assemblability: o.steps.iter().map(|s| Some(s).filter(moved).map(|s| round9(s.assemblability))).collect(),
        assemblability_case: o.steps.iter().map(|s| s.case.map(|c| c.letter())).collect(),
        near_contacts: o.steps.iter().map(|s| s.near_contacts).collect(),
        directions: o.steps.iter().map(|s| Some(s).filter(moved).map(|s| rounded(&s.direction))).collect(),
        insertion_distances: o.steps.iter().map(|s| Some(s).filter(moved).map(|s| round9(s.insertion_distance))).collect(),
        accessible_grasps: o.steps.iter().map(|s| s.accessible.clone()).collect(),
        failed_step,
        failure: failed_step.and_then(|k| {
            let s = &o.steps[k];
            s.failure.as_ref().map(|f| format!("step {k} ({}): {f}", scene.parts[o.order[k]].name))
        }),
    }
}

/// Builds the document.
pub fn sequence_report(scene: &Scene, r: &SequenceResult) -> SequenceReport {
    SequenceReport {
        schema: SEQUENCE_SCHEMA,
        scene: scene.name.clone(),
        parts: scene.parts.iter().map(|p| p.name.clone()).collect(),
        fixed_parts: scene.parts.iter().filter(|p| p.fixed).map(|p| p.name.clone()).collect(),
        search: r.search,
        assemblability_mode: r.options.assemblability,
        repair_directions: r.options.repair_directions,
        whole_stability: r.options.whole_stability,
        max_orders: r.options.max_orders,
        orders_total: r.orders_total,
        orders: r.orders.iter().map(|o| order_report(scene, o)).collect(),
        optimal: r.optimal.iter().map(|o| o.iter().map(|&i| scene.parts[i].name.clone()).collect()).collect(),
        optimal_count: r.optimal_count,
        optimal_truncated: r.optimal_truncated(),
        optimal_count_exact: r.optimal_count_exact,
        best_score: round9(r.best),
        evaluations: r.evaluations,
        sets_expanded: r.sets_expanded,
        deepest_failures: DeepestFailuresReport {
            placed_parts: r.deepest_failures.placed_parts,
            by_cause: r
                .deepest_failures
                .by_cause
                .iter()
                .map(|c| FailureCauseReport {
                    quality: c.quality,
                    count: c.count,
                    example_placed: c.example_placed.iter().map(|&i| scene.parts[i].name.clone()).collect(),
                    example_part: scene.parts[c.example_part].name.clone(),
                    example_reason: c.example_reason.clone(),
                })
                .collect(),
        },
        elapsed_ms: r.elapsed_ms,
    }
}

/// Per row of `orders`: is it an optimal order? The listed ones are; when
/// the listing is truncated, so is any other row scoring the best (all orders
/// are listed up to 6 parts, however few optimal ones).
fn optimal_rows(report: &SequenceReport) -> Vec<bool> {
    let listed: std::collections::HashSet<&Vec<String>> = report.optimal.iter().collect();
    let best = report.best_score;
    let unlisted_tie = |o: &OrderReport| report.optimal_truncated && o.feasible && crate::sequence::search::ties(o.score, best);
    report.orders.iter().map(|o| listed.contains(&o.order) || unlisted_tie(o)).collect()
}

/// Whether step `k`'s value is its row's minimum (a fixed part's, None, never is).
fn cell_minimum(values: &[Option<f64>], k: usize) -> bool {
    let m = values.iter().flatten().copied().fold(f64::INFINITY, f64::min);
    values[k] == Some(m)
}

/// The label of a fixed part's step in the tables.
const FIXED_LABEL: &str = "fixed";

/// Each step's entry of a table row: a value (right-aligned) and a suffix
/// (the case, the minimum's mark).
type Entries = Vec<(String, String)>;

/// One order of the text table, before alignment.
struct Row {
    optimal: bool,
    order: String,
    qualities: [Entries; 3],
    tail: String,
}

/// The rows of the text table: each step's S, G, A with `*` on the row's minima.
fn table_rows(report: &SequenceReport) -> Vec<Row> {
    let value = |v: f64| if v.fract() == 0.0 { format!("{v}") } else { format!("{v:.1}") };
    report
        .orders
        .iter()
        .zip(optimal_rows(report))
        .map(|(o, optimal)| {
            let mark = |values: &[Option<f64>], k: usize| (if o.feasible && cell_minimum(values, k) { "*" } else { " " }).to_string();
            let g: Vec<Option<f64>> = o.graspability.iter().map(|v| v.map(|v| v as f64)).collect();
            let or_fixed = |v: Option<String>| v.unwrap_or_else(|| FIXED_LABEL.to_string());
            Row {
                optimal,
                order: o.order.join(" "),
                qualities: [
                    (0..o.stability.len()).map(|k| (or_fixed(o.stability[k].map(|v| format!("{v:.2}"))), mark(&o.stability, k))).collect(),
                    (0..g.len()).map(|k| (or_fixed(o.graspability[k].map(|v| v.to_string())), mark(&g, k))).collect(),
                    (0..o.assemblability.len())
                        .map(|k| (or_fixed(o.assemblability[k].map(value)), format!("{}{}", o.assemblability_case[k].map(|c| format!("({c})")).unwrap_or_default(), mark(&o.assemblability, k))))
                        .collect(),
                ],
                tail: if o.feasible { format!("score {:.2}", o.score) } else { o.failure.clone().unwrap_or_default() },
            }
        })
        .collect()
}

/// The table as text: one row per order, S | G | A per step; `*` marks each
/// row's minima, `>` the optimal rows; failed rows end with their reason. Every
/// column, and every step within a column, is as wide as its widest entry (the
/// order column as the longest label), so that headers and rows line up.
pub fn sequence_text(report: &SequenceReport) -> String {
    let mut s = String::new();
    let n = report.parts.len();
    let fixed = if report.fixed_parts.is_empty() { String::new() } else { format!(" (fixed first: {})", report.fixed_parts.join(", ")) };
    let search = serde_json::to_value(report.search).ok().and_then(|v| v.as_str().map(str::to_string)).unwrap_or_default();
    let _ = writeln!(
        s,
        "scene {}: {} parts{fixed}, {} orders, search {search}, {} evaluations over {} sets, {:.1} ms",
        report.scene, n, report.orders_total, report.evaluations, report.sets_expanded, report.elapsed_ms
    );
    let rows = table_rows(report);
    let headers = ["stability (rad)", "graspability", "assemblability (case)"];
    // Widths of the values and suffixes of step k in quality q, then of each quality's column.
    let steps = rows.iter().flat_map(|r| r.qualities.iter().map(|q| q.len())).max().unwrap_or(0);
    let widths: Vec<Vec<(usize, usize)>> = (0..3)
        .map(|q| {
            (0..steps)
                .map(|k| {
                    let entries = rows.iter().filter_map(|r| r.qualities[q].get(k));
                    entries.fold((0, 0), |(v, x), e| (v.max(e.0.chars().count()), x.max(e.1.chars().count())))
                })
                .collect()
        })
        .collect();
    let cells: Vec<[String; 3]> = rows
        .iter()
        .map(|r| {
            std::array::from_fn(|q| {
                let entries: Vec<String> = r.qualities[q].iter().zip(&widths[q]).map(|((v, x), &(wv, wx))| format!("{v:>wv$}{x:<wx$}")).collect();
                entries.join(" ")
            })
        })
        .collect();
    let count = |t: &str| t.chars().count();
    let order_w = rows.iter().map(|r| count(&r.order)).chain([count("order")]).max().unwrap_or(0);
    let column_w: [usize; 3] = std::array::from_fn(|q| cells.iter().map(|c| count(&c[q])).chain([count(headers[q])]).max().unwrap_or(0));
    // `{:<w$}` pads by chars, as counted here.
    let _ = writeln!(s, "  {:<order_w$} | {:<w0$} | {:<w1$} | {}", "order", headers[0], headers[1], headers[2], w0 = column_w[0], w1 = column_w[1]);
    for (r, c) in rows.iter().zip(&cells) {
        let _ = writeln!(
            s,
            "{} {:<order_w$} | {:<w0$} | {:<w1$} | {:<w2$}  {}",
            if r.optimal { ">" } else { " " },
            r.order,
            c[0],
            c[1],
            c[2],
            r.tail,
            w0 = column_w[0],
            w1 = column_w[1],
            w2 = column_w[2]
        );
    }
    s += &table_footer(report);
    s
}

/// The table as an SVG figure: optimal rows shaded yellow (as the paper), each
/// row's minima in red boxes, failed steps in grey with their reason.
pub fn sequence_svg(report: &SequenceReport) -> String {
    use crate::output::escape;
    let n = report.parts.len();
    let col = 62.0;
    // Wide enough for the longest order label (about 7 px per character at 12 px).
    let longest = report.orders.iter().map(|o| o.order.join(" ← ").chars().count()).max().unwrap_or(0);
    let order_w = (30.0 + 48.0 * n as f64).max(24.0 + 7.0 * longest as f64);
    let row_h = 22.0;
    let x_s = order_w;
    let x_g = x_s + col * n as f64 + 16.0;
    let x_a = x_g + col * n as f64 + 16.0;
    let x_r = x_a + col * n as f64 + 16.0;
    let width = x_r + 600.0;
    let height = 60.0 + row_h * report.orders.len() as f64 + 30.0;
    let mut b = String::new();
    let _ = writeln!(b, r#"<text x="10" y="20" font-size="14" font-weight="bold">{} — stability (rad) | graspability | assemblability (case); {} orders, {} evaluations</text>"#, escape(&report.scene), report.orders_total, report.evaluations);
    for (x, title) in [(10.0, "order"), (x_s, "S"), (x_g, "G"), (x_a, "A"), (x_r, "score / reason")] {
        let _ = writeln!(b, r#"<text x="{x}" y="44" font-size="12" font-weight="bold">{title}</text>"#);
    }
    for (r, (o, optimal)) in report.orders.iter().zip(optimal_rows(report)).enumerate() {
        let y = 52.0 + row_h * r as f64;
        if optimal {
            let _ = writeln!(b, r##"<rect x="4" y="{y}" width="{:.0}" height="{row_h}" fill="#fff3a0"/>"##, width - 8.0);
        }
        let _ = writeln!(b, r#"<text x="10" y="{:.0}" font-size="12">{}</text>"#, y + 15.0, escape(&o.order.join(" ← ")));
        let g: Vec<Option<f64>> = o.graspability.iter().map(|v| v.map(|v| v as f64)).collect();
        let label = |v: Option<String>| v.unwrap_or_else(|| FIXED_LABEL.to_string());
        for (x0, values, labels) in [
            (x_s, o.stability.clone(), o.stability.iter().map(|v| label(v.map(|v| format!("{v:.2}")))).collect::<Vec<_>>()),
            (x_g, g.clone(), o.graspability.iter().map(|v| label(v.map(|v| v.to_string()))).collect()),
            (x_a, o.assemblability.clone(), (0..o.assemblability.len()).map(|k| label(o.assemblability[k].map(|v| format!("{v}{}", o.assemblability_case[k].map(|c| format!(" {c}")).unwrap_or_default())))).collect()),
        ] {
            for k in 0..values.len() {
                let x = x0 + col * k as f64;
                let failed = o.failed_step == Some(k);
                if o.feasible && cell_minimum(&values, k) {
                    let _ = writeln!(b, r##"<rect x="{:.0}" y="{:.0}" width="{:.0}" height="{:.0}" fill="none" stroke="#d00" stroke-width="1.5"/>"##, x - 3.0, y + 2.0, col - 6.0, row_h - 4.0);
                }
                let fill = if failed && values[k] == Some(0.0) { "#d00" } else if values[k].is_none() { "#777" } else { "#222" };
                let _ = writeln!(b, r#"<text x="{x:.0}" y="{:.0}" font-size="12" fill="{fill}">{}</text>"#, y + 15.0, escape(&labels[k]));
            }
        }
        let tail = if o.feasible { format!("{:.2}", o.score) } else { o.failure.clone().unwrap_or_default() };
        let _ = writeln!(b, r##"<text x="{x_r:.0}" y="{:.0}" font-size="11" fill="{}">{}</text>"##, y + 15.0, if o.feasible { "#222" } else { "#777" }, escape(&tail));
    }
    format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{width:.0}\" height=\"{height:.0}\" font-family=\"sans-serif\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n{b}</svg>\n"
    )
}

/// Below the table: the optimal orders ("optimal (N, showing M)" when not
/// all are listed), or the deepest failures by cause.
fn table_footer(report: &SequenceReport) -> String {
    let mut s = String::new();
    let n = report.parts.len();
    if report.optimal_count == 0 {
        let d = &report.deepest_failures;
        let _ = writeln!(s, "no feasible order; the search got {} of {n} parts placed, then:", d.placed_parts);
        for c in &d.by_cause {
            let after = if c.example_placed.is_empty() { "first".to_string() } else { format!("after {}", c.example_placed.join(", ")) };
            let _ = writeln!(s, "  {} {} failures, e.g. {} {after}: {}", c.count, c.quality, c.example_part, c.example_reason);
        }
        // A first part the hand cannot take from the assembly (too wide, flat on
        // the table) is often held by a fixture in practice.
        for c in d.by_cause.iter().filter(|c| c.quality == "graspability" && c.example_placed.is_empty() && report.fixed_parts.is_empty()) {
            let _ = writeln!(s, "  hint: if a fixture holds {} on the table, declare it `fixed = true` in its [[part]] (docs/scene.md)", c.example_part);
        }
    } else {
        let at_least = if report.optimal_count_exact { "" } else { "at least " };
        let shown = if report.optimal_truncated { format!("{at_least}{}, showing {}", report.optimal_count, report.optimal.len()) } else { format!("{at_least}{}", report.optimal_count) };
        let _ = writeln!(s, "optimal ({shown}): {}", report.optimal.iter().map(|o| o.join(" <- ")).collect::<Vec<_>>().join("; "));
    }
    s
}
