//! Time parameterisation: OMPL paths are timed rest-to-rest between
//! consecutive waypoints with a trapezoidal (or triangular) velocity profile
//! along the straight joint-space line, so that no joint exceeds its
//! velocity or acceleration limit at any instant; dense Cartesian lines are
//! one continuous move ([`TrajectoryBuilder::follow_line`]). Gripper events
//! (open, close) take a fixed time.

/// A timed trajectory: samples at a fixed rate of every movable joint plus the
/// two gripper openings.
#[derive(Debug, Clone, Default)]
pub struct Trajectory {
    /// Sample times, s (uniform, `1 / rate`).
    pub times: Vec<f64>,
    /// Joint values per sample (columns as `joint_names`).
    pub samples: Vec<Vec<f64>>,
    /// Gripper openings per sample, m: [left, right].
    pub grippers: Vec<[f64; 2]>,
}

/// Duration of a rest-to-rest move of length `d` with speed `v` and acceleration `a`.
pub fn rest_to_rest_time(d: f64, v: f64, a: f64) -> f64 {
    if d <= 0.0 {
        return 0.0;
    }
    if d <= v * v / a {
        2.0 * (d / a).sqrt()
    } else {
        d / v + v / a
    }
}

/// Position fraction s in [0, 1] at time t of a rest-to-rest profile of duration
/// `total` with acceleration phase `ta` (trapezoid; triangle when ta = total / 2).
fn profile(t: f64, total: f64, ta: f64) -> f64 {
    if total <= 0.0 {
        return 1.0;
    }
    let vmax = 1.0 / (total - ta); // peak speed in s per second
    let acc = vmax / ta;
    if t <= ta {
        0.5 * acc * t * t
    } else if t <= total - ta {
        0.5 * acc * ta * ta + vmax * (t - ta)
    } else {
        let r = total - t;
        1.0 - 0.5 * acc * r * r
    }
}

/// The time and acceleration phase of the joint-space move `from -> to` under
/// per-joint limits: the slowest joint sets the pace, all joints move in sync.
pub fn segment_timing(from: &[f64], to: &[f64], velocity: &[f64], acceleration: &[f64]) -> (f64, f64) {
    let mut total: f64 = 0.0;
    for k in 0..from.len() {
        let d = (to[k] - from[k]).abs();
        total = total.max(rest_to_rest_time(d, velocity[k], acceleration[k]));
    }
    if total == 0.0 {
        return (0.0, 0.0);
    }
    // The smallest acceleration phase that keeps every joint within its limits
    // for a profile of this duration: ta = total/2 (triangle) down to what v allows.
    let mut ta: f64 = 0.0;
    for k in 0..from.len() {
        let d = (to[k] - from[k]).abs();
        if d == 0.0 {
            continue;
        }
        // With duration T and phase ta: peak v = d / (T - ta), accel = v / ta.
        // Need accel <= a: d / ((T - ta) ta) <= a  ->  ta (T - ta) >= d / a.
        let need = d / acceleration[k];
        let disc = (total * total - 4.0 * need).max(0.0);
        let phase = 0.5 * (total - disc.sqrt());
        ta = ta.max(phase);
    }
    (total, ta.min(0.5 * total).max(1e-9))
}

/// Builder of a trajectory at a fixed sample rate.
pub struct TrajectoryBuilder {
    rate: f64,
    t: f64,
    velocity: Vec<f64>,
    acceleration: Vec<f64>,
    current: Vec<f64>,
    grippers: [f64; 2],
    out: Trajectory,
}

impl TrajectoryBuilder {
    /// Starts at configuration `start` with gripper openings `grippers`.
    pub fn new(rate: f64, start: Vec<f64>, grippers: [f64; 2], velocity: Vec<f64>, acceleration: Vec<f64>) -> TrajectoryBuilder {
        let mut b = TrajectoryBuilder { rate, t: 0.0, velocity, acceleration, current: start.clone(), grippers, out: Trajectory::default() };
        b.push(start, grippers);
        b
    }

    fn push(&mut self, q: Vec<f64>, g: [f64; 2]) {
        self.out.times.push(self.t);
        self.out.samples.push(q);
        self.out.grippers.push(g);
    }

    /// The current time, s.
    pub fn time(&self) -> f64 {
        self.t
    }

    /// Moves through `waypoints` (full configurations), rest-to-rest between each pair.
    pub fn follow(&mut self, waypoints: &[Vec<f64>]) {
        let dt = 1.0 / self.rate;
        for w in waypoints {
            let from = self.current.clone();
            let (total, ta) = segment_timing(&from, w, &self.velocity, &self.acceleration);
            // Whole samples only: the final sample lands exactly on the waypoint.
            let steps = (total / dt).ceil() as usize;
            let duration = steps as f64 * dt;
            for s in 1..=steps {
                let t = s as f64 * dt;
                // Stretching the profile to whole samples only lowers speeds.
                let f = profile(t * total / duration, total, ta);
                let q: Vec<f64> = from.iter().zip(w).map(|(a, b)| a + f * (b - a)).collect();
                self.t += dt;
                let g = self.grippers;
                self.push(q, g);
            }
            self.current = w.clone();
        }
    }

    /// Moves through `waypoints` blended at its vertices (`deviations[i]`,
    /// rad, at waypoint i; see [`super::totg`]) and timed time-optimally under
    /// the joint limits, at rest only at the ends and at unblended vertices.
    pub fn follow_blended(&mut self, waypoints: &[Vec<f64>], deviations: &[f64]) {
        let mut points = vec![self.current.clone()];
        points.extend(waypoints.iter().cloned());
        // The path starts where the arm is: waypoint 0 is usually that point again.
        let mut devs = vec![0.0];
        devs.extend_from_slice(deviations);
        for q in super::totg::sample(&points, &devs, &self.velocity, &self.acceleration, self.rate) {
            self.t += 1.0 / self.rate;
            let g = self.grippers;
            self.push(q, g);
        }
        if let Some(last) = waypoints.last() {
            self.current = last.clone();
        }
    }

    /// Moves through `waypoints` in one continuous motion, rest-to-rest only at
    /// the ends: for the dense, nearly straight joint paths of Cartesian lines.
    /// `min_times[i]` is the least time for the step to `waypoints[i]` (a
    /// Cartesian speed cap, s). The path is timed by a trapezoidal profile of
    /// its "full-pace" parameter, so that no joint exceeds its velocity limit
    /// and, between waypoints, its acceleration limit; the small direction
    /// changes at waypoints are not smoothed.
    pub fn follow_line(&mut self, waypoints: &[Vec<f64>], min_times: &[f64]) {
        let mut points = vec![self.current.clone()];
        points.extend(waypoints.iter().cloned());
        // Time of each step at full pace, and the largest pace change per second.
        let mut pace_times = Vec::with_capacity(waypoints.len());
        let mut pace_accel = f64::INFINITY;
        for i in 1..points.len() {
            let mut tau = min_times.get(i - 1).copied().unwrap_or(0.0).max(0.0);
            for k in 0..points[i].len() {
                tau = tau.max((points[i][k] - points[i - 1][k]).abs() / self.velocity[k]);
            }
            for k in 0..points[i].len() {
                let d = (points[i][k] - points[i - 1][k]).abs();
                if d > 0.0 {
                    pace_accel = pace_accel.min(self.acceleration[k] * tau / d);
                }
            }
            pace_times.push(tau);
        }
        let length: f64 = pace_times.iter().sum();
        if length <= 0.0 || !pace_accel.is_finite() {
            // Nothing moves (or only by the speed cap): fall back to per-step timing.
            self.follow(waypoints);
            return;
        }
        let total = rest_to_rest_time(length, 1.0, pace_accel);
        let ta = if length <= 1.0 / pace_accel { 0.5 * total } else { 1.0 / pace_accel };
        let dt = 1.0 / self.rate;
        let steps = (total / dt).ceil() as usize;
        let duration = steps as f64 * dt;
        let mut segment = 0;
        let mut segment_start = 0.0;
        for s in 1..=steps {
            let t = s as f64 * dt;
            let along = length * profile(t * total / duration, total, ta);
            while segment + 1 < pace_times.len() && along > segment_start + pace_times[segment] {
                segment_start += pace_times[segment];
                segment += 1;
            }
            let f = if pace_times[segment] > 0.0 { ((along - segment_start) / pace_times[segment]).clamp(0.0, 1.0) } else { 1.0 };
            let (a, b) = (&points[segment], &points[segment + 1]);
            let q: Vec<f64> = a.iter().zip(b).map(|(x, y)| x + f * (y - x)).collect();
            self.t += dt;
            let g = self.grippers;
            self.push(q, g);
        }
        if let Some(last) = waypoints.last() {
            // The final sample is the last waypoint exactly.
            if let Some(q) = self.out.samples.last_mut() {
                q.clone_from(last);
            }
            self.current = last.clone();
        }
    }

    /// Moves gripper `which` (0 left, 1 right) to `opening` (m) over `duration` s.
    pub fn gripper(&mut self, which: usize, opening: f64, duration: f64) {
        let dt = 1.0 / self.rate;
        let start = self.grippers[which];
        let steps = ((duration / dt).ceil() as usize).max(1);
        for s in 1..=steps {
            self.grippers[which] = start + (opening - start) * s as f64 / steps as f64;
            self.t += dt;
            let (q, g) = (self.current.clone(), self.grippers);
            self.push(q, g);
        }
    }

    /// The trajectory.
    pub fn finish(self) -> Trajectory {
        self.out
    }
}
