//! Time-optimal path following after Kunz and Stilman, "Time-Optimal
//! Trajectory Generation for Path Following with Bounded Acceleration and
//! Velocity" (RSS 2012). A joint path of straight segments is blended at
//! its vertices by circular arcs that stay within a maximum deviation of
//! each vertex (and use at most half of each adjacent segment), which makes
//! it tangent-continuous; the path parameter `s` (arc length, rad) is then
//! timed in the phase plane (s, s_dot) as fast as every joint's velocity
//! and acceleration limits allow.
//!
//! The phase plane is integrated on a fine grid of `s` (at most
//! [`GRID_STEP`] apart, segment boundaries on the grid) with constant
//! s_ddot per interval: a backward pass from rest at the end gives, per grid
//! point, the largest s_dot^2 from which the rest of the path can still be
//! followed (maximum deceleration, capped by the velocity- and
//! acceleration-limit curves: the paper's backward integrations from every
//! switching point, found implicitly wherever the limit curves bind); a
//! forward pass from rest at the start accelerates at the maximum until it
//! meets that bound. At every grid point the chosen s_ddot satisfies every
//! joint's limit exactly; on arcs, where the tangent turns within an
//! interval, the limits are taken [`ARC_MARGIN`] lower to cover the
//! variation between grid points.
//!
//! Units: joint positions rad, velocities rad/s, accelerations rad/s^2, time s.

use std::str::FromStr;

/// Largest grid interval along the path, rad of joint-space arc length.
pub const GRID_STEP: f64 = 0.002;
/// Fewest grid intervals on a blend arc.
const ARC_INTERVALS: usize = 40;
/// Fraction of the limits used on arcs (the tangent turns between grid points).
pub const ARC_MARGIN: f64 = 0.98;
/// The largest deviation of a blend from its vertex, rad (joint-space norm):
/// the step planner starts there and halves it where the blend collides.
pub const MAX_DEVIATION: f64 = 0.1;
/// Below this a corner is not blended: the arm stops at the vertex.
pub const MIN_DEVIATION: f64 = MAX_DEVIATION / 8.0;

/// How OMPL paths (transit, transfer) are timed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Timing {
    /// Rest-to-rest between consecutive vertices (trapezoidal profiles).
    Stop,
    /// Blended at the vertices and timed time-optimally (this module).
    #[default]
    Blend,
}

impl Timing {
    /// The option's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Timing::Stop => "stop",
            Timing::Blend => "blend",
        }
    }
}

impl FromStr for Timing {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "stop" => Ok(Timing::Stop),
            "blend" => Ok(Timing::Blend),
            other => Err(format!("unknown timing \"{other}\" (expected stop or blend)")),
        }
    }
}

fn sub(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x - y).collect()
}

fn norm(a: &[f64]) -> f64 {
    a.iter().map(|x| x * x).sum::<f64>().sqrt()
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn scaled(a: &[f64], k: f64) -> Vec<f64> {
    a.iter().map(|x| x * k).collect()
}

/// `a + k b`.
fn add_scaled(a: &[f64], b: &[f64], k: f64) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| x + k * y).collect()
}

/// One tangent-continuous piece of a path.
#[derive(Debug, Clone)]
enum Piece {
    /// From `start` along the unit vector `direction` for `length` rad.
    Line { start: Vec<f64>, direction: Vec<f64>, length: f64 },
    /// `center + radius (x cos t + y sin t)` for t in 0..`angle`; blends vertex `vertex`.
    Arc { center: Vec<f64>, radius: f64, x: Vec<f64>, y: Vec<f64>, angle: f64, vertex: usize },
}

impl Piece {
    fn length(&self) -> f64 {
        match self {
            Piece::Line { length, .. } => *length,
            Piece::Arc { radius, angle, .. } => radius * angle,
        }
    }

    /// Position, first derivative (unit tangent) and second derivative
    /// (curvature vector) at arc length `s` into the piece.
    fn eval(&self, s: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        match self {
            Piece::Line { start, direction, .. } => (add_scaled(start, direction, s), direction.clone(), vec![0.0; start.len()]),
            Piece::Arc { center, radius, x, y, .. } => {
                let t = s / radius;
                let (sin, cos) = t.sin_cos();
                let radial: Vec<f64> = x.iter().zip(y).map(|(a, b)| a * cos + b * sin).collect();
                let tangent: Vec<f64> = x.iter().zip(y).map(|(a, b)| -a * sin + b * cos).collect();
                (add_scaled(center, &radial, *radius), tangent, scaled(&radial, -1.0 / radius))
            }
        }
    }
}

/// A tangent-continuous joint path: straight lines joined by circular blends.
#[derive(Debug, Clone)]
pub struct SmoothPath {
    pieces: Vec<Piece>,
    end: Vec<f64>,
}

impl SmoothPath {
    /// Total arc length, rad.
    pub fn length(&self) -> f64 {
        self.pieces.iter().map(Piece::length).sum()
    }

    /// The configuration at arc length `s` (clamped to the path).
    pub fn position(&self, s: f64) -> Vec<f64> {
        let mut rest = s.max(0.0);
        for p in &self.pieces {
            let l = p.length();
            if rest <= l {
                return p.eval(rest).0;
            }
            rest -= l;
        }
        self.end.clone()
    }

    /// The blend arcs: (the vertex each blends, configurations along it at
    /// most `spacing` apart in arc length, both ends included).
    pub fn arcs(&self, spacing: f64) -> Vec<(usize, Vec<Vec<f64>>)> {
        let mut out = Vec::new();
        for p in &self.pieces {
            if let Piece::Arc { vertex, .. } = p {
                let l = p.length();
                let n = ((l / spacing.max(1e-9)).ceil() as usize).max(1);
                out.push((*vertex, (0..=n).map(|k| p.eval(l * k as f64 / n as f64).0).collect()));
            }
        }
        out
    }
}

/// The smooth pieces of `waypoints` with the blend deviation `deviations[i]`
/// (rad) at vertex i: the path splits (the arm stops) at every vertex whose
/// deviation is below [`MIN_DEVIATION`] or where the path turns back on
/// itself; collinear vertices need no blend. Repeated waypoints are dropped.
pub fn smooth_pieces(waypoints: &[Vec<f64>], deviations: &[f64]) -> Vec<SmoothPath> {
    // Distinct consecutive points, each with the index of its waypoint.
    let mut points: Vec<(usize, &Vec<f64>)> = Vec::new();
    for (i, w) in waypoints.iter().enumerate() {
        if points.last().is_none_or(|(_, p)| norm(&sub(w, p)) > 1e-12) {
            points.push((i, w));
        }
    }
    let mut out = Vec::new();
    if points.len() < 2 {
        return out;
    }
    let mut pieces = Vec::new();
    // Where the current straight line starts (after the previous blend).
    let mut from = points[0].1.clone();
    for k in 1..points.len() {
        let q = points[k].1;
        let last = k + 1 == points.len();
        let blend = if last { None } else { corner(points[k - 1].1, q, points[k + 1].1, deviations.get(points[k].0).copied().unwrap_or(0.0), points[k].0) };
        match blend {
            Some(Corner::Straight) => continue,
            Some(Corner::Blend { arc, start, end }) => {
                push_line(&mut pieces, &from, &start);
                pieces.push(arc);
                from = end;
            }
            None => {
                push_line(&mut pieces, &from, q);
                out.push(SmoothPath { pieces: std::mem::take(&mut pieces), end: q.clone() });
                from = q.clone();
            }
        }
    }
    out.retain(|p| p.length() > 0.0);
    out
}

fn push_line(pieces: &mut Vec<Piece>, from: &[f64], to: &[f64]) {
    let d = sub(to, from);
    let length = norm(&d);
    if length > 1e-12 {
        pieces.push(Piece::Line { start: from.to_vec(), direction: scaled(&d, 1.0 / length), length });
    }
}

enum Corner {
    /// The path goes straight on.
    Straight,
    /// A blend arc from `start` to `end`.
    Blend { arc: Piece, start: Vec<f64>, end: Vec<f64> },
}

/// The blend at vertex `q` between `prev` and `next`, or None where the arm
/// must stop there.
fn corner(prev: &[f64], q: &[f64], next: &[f64], deviation: f64, vertex: usize) -> Option<Corner> {
    let (a, b) = (sub(q, prev), sub(next, q));
    let (la, lb) = (norm(&a), norm(&b));
    let (yin, yout) = (scaled(&a, 1.0 / la), scaled(&b, 1.0 / lb));
    let angle = dot(&yin, &yout).clamp(-1.0, 1.0).acos();
    if angle < 1e-9 {
        return Some(Corner::Straight);
    }
    if deviation < MIN_DEVIATION || angle > std::f64::consts::PI - 1e-3 {
        return None;
    }
    let half = 0.5 * angle;
    // Distance from the vertex to where the arc meets each line: bounded by the
    // deviation and by half of each segment, so neighbouring blends never overlap.
    let reach = (0.5 * la).min(0.5 * lb).min(deviation * half.sin() / (1.0 - half.cos()));
    let radius = reach / half.tan();
    if !(radius > 1e-9) {
        return None;
    }
    let bisector = sub(&yout, &yin);
    let center = add_scaled(q, &bisector, radius / half.cos() / norm(&bisector));
    let start = add_scaled(q, &yin, -reach);
    let end = add_scaled(q, &yout, reach);
    let x = scaled(&sub(&start, &center), 1.0 / radius);
    Some(Corner::Blend { arc: Piece::Arc { center, radius, x, y: yin, angle, vertex }, start, end })
}

/// The blend deviation per waypoint of `waypoints` (rad; 0 at the ends)
/// whose arcs are all valid: each arc is checked at most `resolution` apart
/// (the density of OMPL's motion check) with `valid`, and a corner whose arc
/// fails is halved until it passes or falls below [`MIN_DEVIATION`] (a stop
/// at the vertex, which needs no new check: the straight segments were
/// validated with the path). The straight parts between blends lie on the
/// path's own segments.
pub fn checked_blends(waypoints: &[Vec<f64>], resolution: f64, valid: &dyn Fn(&[f64]) -> bool) -> Vec<f64> {
    let n = waypoints.len();
    let mut deviations: Vec<f64> = (0..n).map(|i| if i == 0 || i + 1 == n { 0.0 } else { MAX_DEVIATION }).collect();
    loop {
        let mut changed = false;
        for path in smooth_pieces(waypoints, &deviations) {
            for (vertex, points) in path.arcs(resolution) {
                // A panic in the checker counts as a collision.
                let free = points.iter().all(|q| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| valid(q))).unwrap_or(false));
                if !free {
                    let d = &mut deviations[vertex];
                    *d = if *d * 0.5 >= MIN_DEVIATION { *d * 0.5 } else { 0.0 };
                    changed = true;
                }
            }
        }
        if !changed {
            return deviations;
        }
    }
}

/// One grid interval of the phase plane: from arc length `s` for `ds`, with
/// the path's tangent and curvature at its start and the limit fraction.
struct Interval {
    ds: f64,
    tangent: Vec<f64>,
    curvature: Vec<f64>,
    margin: f64,
    /// Largest s_dot^2 the velocity limits allow at its start.
    x_velocity: f64,
}

impl Interval {
    /// The range of s_ddot allowed at s_dot^2 = `x` (empty when lo > hi).
    fn acceleration_range(&self, x: f64, acceleration: &[f64]) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
        for k in 0..self.tangent.len() {
            let a = acceleration[k] * self.margin;
            let (t, c) = (self.tangent[k], self.curvature[k]);
            // Joint k: q'' = t s_ddot + c s_dot^2 within +-a.
            if t.abs() < 1e-12 {
                if c.abs() * x > a {
                    return (f64::INFINITY, f64::NEG_INFINITY);
                }
                continue;
            }
            let (p, m) = ((a - c * x) / t, (-a - c * x) / t);
            lo = lo.max(p.min(m));
            hi = hi.min(p.max(m));
        }
        (lo, hi)
    }
}

/// A timed path: s_dot^2 at every grid point, and the times.
pub struct Profile {
    s: Vec<f64>,
    x: Vec<f64>,
    t: Vec<f64>,
}

impl Profile {
    /// Duration, s.
    pub fn duration(&self) -> f64 {
        self.t.last().copied().unwrap_or(0.0)
    }

    /// Arc length at time `time`, rad.
    pub fn at(&self, time: f64) -> f64 {
        let n = self.t.len();
        if n == 0 {
            return 0.0;
        }
        if time >= self.t[n - 1] {
            return self.s[n - 1];
        }
        let i = self.t.partition_point(|&t| t <= time).saturating_sub(1).min(n - 2);
        let ds = self.s[i + 1] - self.s[i];
        let u = if ds > 0.0 { (self.x[i + 1] - self.x[i]) / (2.0 * ds) } else { 0.0 };
        let tau = time - self.t[i];
        (self.s[i] + self.x[i].sqrt() * tau + 0.5 * u * tau * tau).clamp(self.s[i], self.s[i + 1])
    }
}

/// The time-optimal rest-to-rest timing of `path` under per-joint
/// `velocity` (rad/s) and `acceleration` (rad/s^2) limits.
pub fn time_optimal(path: &SmoothPath, velocity: &[f64], acceleration: &[f64]) -> Profile {
    let mut grid = Vec::new();
    let mut s_at = vec![0.0];
    for p in &path.pieces {
        let l = p.length();
        let arc = matches!(p, Piece::Arc { .. });
        let n = ((l / GRID_STEP).ceil() as usize).max(if arc { ARC_INTERVALS } else { 1 });
        let margin = if arc { ARC_MARGIN } else { 1.0 };
        for k in 0..n {
            let (_, tangent, curvature) = p.eval(l * k as f64 / n as f64);
            let x_velocity = tangent.iter().zip(velocity).filter(|(t, _)| t.abs() > 1e-12).map(|(t, v)| (v * margin / t).powi(2)).fold(f64::INFINITY, f64::min);
            grid.push(Interval { ds: l / n as f64, tangent, curvature, margin, x_velocity });
            let last = *s_at.last().unwrap_or(&0.0);
            s_at.push(last + l / n as f64);
        }
    }
    let n = grid.len();
    // Backward pass: the largest s_dot^2 at each grid point from which the
    // path can still be followed to rest at its end.
    let mut bound = vec![0.0; n + 1];
    for i in (0..n).rev() {
        let g = &grid[i];
        let next = bound[i + 1];
        let ok = |x: f64| {
            let (lo, hi) = g.acceleration_range(x, acceleration);
            lo <= hi && x + 2.0 * g.ds * lo <= next
        };
        // The set of admissible x is an interval [0, b] (the constraints are convex in x).
        let cap = g.x_velocity.min(1e12);
        bound[i] = if ok(cap) {
            cap
        } else {
            let (mut lo, mut hi) = (0.0, cap);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if ok(mid) {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            lo
        };
    }
    // Forward pass: maximum acceleration from rest, held under the bound.
    let mut x = vec![0.0; n + 1];
    for i in 0..n {
        let (_, hi) = grid[i].acceleration_range(x[i], acceleration);
        x[i + 1] = bound[i + 1].min(x[i] + 2.0 * grid[i].ds * hi).max(0.0);
    }
    x[n] = 0.0;
    let mut t = vec![0.0; n + 1];
    for i in 0..n {
        let speeds = x[i].sqrt() + x[i + 1].sqrt();
        // Constant s_ddot over the interval: its time is 2 ds / (v0 + v1).
        let dt = if speeds > 0.0 { 2.0 * grid[i].ds / speeds } else { 0.0 };
        t[i + 1] = t[i] + dt;
    }
    Profile { s: s_at, x, t }
}

/// Samples of `waypoints` blended with `deviations` and timed time-optimally,
/// at `rate` Hz after the start (which is not repeated), at rest at every
/// stop and at the end; the last sample is the last waypoint exactly. Each
/// piece's duration is rounded up to whole samples (which only slows it).
pub fn sample(waypoints: &[Vec<f64>], deviations: &[f64], velocity: &[f64], acceleration: &[f64], rate: f64) -> Vec<Vec<f64>> {
    let dt = 1.0 / rate;
    let mut out = Vec::new();
    for path in smooth_pieces(waypoints, deviations) {
        let profile = time_optimal(&path, velocity, acceleration);
        let total = profile.duration();
        let steps = (total / dt).ceil() as usize;
        let stretch = if steps > 0 { total / (steps as f64 * dt) } else { 1.0 };
        for k in 1..=steps {
            out.push(path.position(profile.at(k as f64 * dt * stretch)));
        }
        if let Some(q) = out.last_mut() {
            q.clone_from(&path.end);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::motion::trajectory::rest_to_rest_time;

    const RATE: f64 = 100.0;

    /// Peak |velocity| and |acceleration| per joint by finite differences,
    /// with the start (at rest) prepended.
    fn peaks(start: &[f64], samples: &[Vec<f64>]) -> (Vec<f64>, Vec<f64>) {
        let mut all = vec![start.to_vec()];
        all.extend(samples.iter().cloned());
        let dt = 1.0 / RATE;
        let n = start.len();
        let (mut v, mut a) = (vec![0.0f64; n], vec![0.0f64; n]);
        for w in all.windows(3) {
            for j in 0..n {
                v[j] = v[j].max(((w[2][j] - w[0][j]) / (2.0 * dt)).abs());
                a[j] = a[j].max(((w[2][j] - 2.0 * w[1][j] + w[0][j]) / (dt * dt)).abs());
            }
        }
        (v, a)
    }

    #[test]
    fn a_single_segment_takes_the_bang_coast_bang_time() {
        let (velocity, acceleration) = ([1.0, 2.0], [3.0, 3.0]);
        for end in [[2.0, 0.5], [0.2, 0.1]] {
            let w = vec![vec![0.0, 0.0], end.to_vec()];
            let path = &smooth_pieces(&w, &[0.0, 0.0])[0];
            let d = norm(&end);
            // Joint 0 binds: along the unit direction, s_dot <= 1 / u0, s_ddot <= 3 / u0.
            let u0 = end[0] / d;
            let expected = rest_to_rest_time(d, velocity[0] / u0, acceleration[0] / u0);
            let got = time_optimal(path, &velocity, &acceleration).duration();
            assert!((got - expected).abs() < 0.01 * expected, "{end:?}: {got} s, expected {expected} s");
            let samples = sample(&w, &[0.0, 0.0], &velocity, &acceleration, RATE);
            assert_eq!(samples.last(), Some(&end.to_vec()));
        }
    }

    #[test]
    fn an_l_shaped_path_blends_faster_than_stopping_within_the_limits_and_the_deviation() {
        let (velocity, acceleration) = ([1.0, 1.5, 2.0], [3.0, 3.0, 3.0]);
        let w = vec![vec![0.0, 0.0, 0.0], vec![1.0, 0.0, 0.2], vec![1.0, 1.2, 0.2]];
        let blended = sample(&w, &[0.0, MAX_DEVIATION, 0.0], &velocity, &acceleration, RATE);
        let stopped = sample(&w, &[0.0, 0.0, 0.0], &velocity, &acceleration, RATE);
        assert!(blended.len() + 20 < stopped.len(), "blended {} samples, stopping {}", blended.len(), stopped.len());
        let (v, a) = peaks(&w[0], &blended);
        for j in 0..3 {
            assert!(v[j] <= velocity[j] * 1.01, "joint {j}: {} rad/s", v[j]);
            assert!(a[j] <= acceleration[j] * 1.05, "joint {j}: {} rad/s^2", a[j]);
        }
        // The path passes within the deviation of the vertex, not through it.
        let path = &smooth_pieces(&w, &[0.0, MAX_DEVIATION, 0.0])[0];
        let nearest = (0..=10000).map(|k| norm(&sub(&path.position(path.length() * k as f64 / 1e4), &w[1]))).fold(f64::INFINITY, f64::min);
        assert!((nearest - MAX_DEVIATION).abs() < 1e-6, "nearest approach {nearest} rad");
        assert!(blended.iter().all(|q| norm(&sub(q, &w[1])) >= MAX_DEVIATION - 1e-9));
        // Starts and ends at rest at the exact endpoints.
        assert_eq!(blended.last(), Some(&w[2]));
        let first_step = norm(&sub(&blended[0], &w[0]));
        let last_step = norm(&sub(&blended[blended.len() - 2], &w[2]));
        assert!(first_step < 1e-3 && last_step < 1e-3, "steps at the ends: {first_step}, {last_step} rad");
    }

    #[test]
    fn blends_are_tangent_continuous_and_bounded_by_half_the_segments() {
        let w = vec![vec![0.0, 0.0], vec![0.1, 0.0], vec![0.1, 0.1], vec![0.5, 0.5]];
        let paths = smooth_pieces(&w, &[0.0, 1.0, 1.0, 0.0]);
        assert_eq!(paths.len(), 1);
        let p = &paths[0];
        // Each arc meets its lines where their tangents agree (no jumps along the path).
        let n = 2000;
        let l = p.length();
        for k in 0..n {
            let (a, b) = (p.position(l * k as f64 / n as f64), p.position(l * (k + 1) as f64 / n as f64));
            assert!(norm(&sub(&b, &a)) <= l / n as f64 + 1e-9);
        }
        assert!((norm(&sub(&p.position(l), &w[3]))) < 1e-12);
        // A short segment (0.1 rad) lends at most half of itself to each blend.
        for (_, arc) in p.arcs(0.01) {
            let (first, last) = (&arc[0], &arc[arc.len() - 1]);
            assert!(norm(&sub(last, first)) <= 0.1 + 1e-9);
        }
    }

    #[test]
    fn a_vertex_below_the_smallest_deviation_stops_the_arm() {
        let w = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0]];
        assert_eq!(smooth_pieces(&w, &[0.0, 0.0, 0.0]).len(), 2);
        assert_eq!(smooth_pieces(&w, &[0.0, MAX_DEVIATION, 0.0]).len(), 1);
        // Collinear vertices are no corner at all.
        let straight = vec![vec![0.0], vec![0.5], vec![1.0]];
        assert_eq!(smooth_pieces(&straight, &[0.0, 0.0, 0.0]).len(), 1);
    }

    #[test]
    fn a_blend_that_collides_shrinks_down_to_a_stop() {
        let w = vec![vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0], vec![2.0, 1.0]];
        // An obstacle inside the first corner where the widest blend passes
        // (on its bisector, MAX_DEVIATION from the vertex): half of it misses
        // the obstacle; the second corner is free.
        let k = MAX_DEVIATION / 2f64.sqrt();
        let free_first = |q: &[f64]| norm(&sub(q, &[1.0 - k, k])) > 0.01;
        let d = checked_blends(&w, 0.02, &free_first);
        assert_eq!(d, vec![0.0, 0.5 * MAX_DEVIATION, MAX_DEVIATION, 0.0]);
        for path in smooth_pieces(&w, &d) {
            for (_, arc) in path.arcs(0.001) {
                assert!(arc.iter().all(|q| free_first(q)));
            }
        }
        // Nothing is free near the first corner but the vertex itself: stop there.
        let blocked = |q: &[f64]| norm(&sub(q, &[1.0, 0.0])) < 1e-9 || q[0] < 0.9 || q[1] > 0.1;
        assert_eq!(checked_blends(&w, 0.02, &blocked)[1], 0.0);
    }

    #[test]
    fn timing_parses() {
        assert_eq!("stop".parse::<Timing>(), Ok(Timing::Stop));
        assert_eq!("blend".parse::<Timing>(), Ok(Timing::Blend));
        assert!("fast".parse::<Timing>().is_err());
    }
}
