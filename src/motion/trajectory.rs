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

/// The share of a joint's acceleration limit a Cartesian line keeps for the
/// corners of its joint path, where the direction changes within a sample;
/// the pace changes with the rest.
pub const LINE_KINK_SHARE: f64 = 0.3;

/// The largest pace (1 = full pace) at each point of a joint path (`points`,
/// each step taking `pace_times` s at full pace) at which the joints' velocity
/// change at that point, taken within `window` s, stays within their
/// acceleration limits: 0 at the ends, 1 where it goes straight on.
fn corner_caps(points: &[Vec<f64>], pace_times: &[f64], acceleration: &[f64], window: f64) -> Vec<f64> {
    let mut caps = vec![1.0; points.len()];
    caps[0] = 0.0;
    caps[points.len() - 1] = 0.0;
    // Between steps that move (a zero-length step, such as the line's first
    // waypoint where the arm already is, is no corner).
    let moving: Vec<usize> = (0..pace_times.len()).filter(|&j| pace_times[j] > 0.0).collect();
    for w in moving.windows(2) {
        for (k, limit) in acceleration.iter().enumerate() {
            let rate = |j: usize| (points[j + 1][k] - points[j][k]) / pace_times[j];
            let jump = (rate(w[1]) - rate(w[0])).abs();
            if jump > 0.0 {
                caps[w[1]] = f64::min(caps[w[1]], limit * window / jump);
            }
        }
    }
    caps
}

/// The pace at each point: as high as `caps` allow, changing by at most
/// `accel` per second over each step's full-pace time (forward from rest,
/// then backward to rest).
fn pace_speeds(pace_times: &[f64], caps: &[f64], accel: f64) -> Vec<f64> {
    let mut v = caps.to_vec();
    for i in 1..v.len() {
        v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * accel * pace_times[i - 1]).sqrt());
    }
    for i in (0..v.len() - 1).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * accel * pace_times[i]).sqrt());
    }
    v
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
    /// Cartesian speed cap, s). The path is timed along its "full-pace"
    /// parameter (each step takes its least time at pace 1: the slowest
    /// joint at its velocity limit, or the speed cap), so that no joint
    /// exceeds its velocity limit; the pace changes at most as fast as every
    /// joint's acceleration limit allows between waypoints
    /// ([`LINE_KINK_SHARE`] of it is kept for the corners), and at each
    /// waypoint, where the joints' directions change at once (within one
    /// sample), the pace is capped so that the change stays within that share.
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
        let dt = 1.0 / self.rate;
        let pace_accel = pace_accel * (1.0 - LINE_KINK_SHARE);
        let caps = corner_caps(&points, &pace_times, &self.acceleration, LINE_KINK_SHARE * dt);
        let speeds = pace_speeds(&pace_times, &caps, pace_accel);
        if (0..pace_times.len()).any(|i| pace_times[i] > 0.0 && speeds[i] + speeds[i + 1] <= 0.0) {
            // A single step between rest and rest (a line of one waypoint).
            self.follow(waypoints);
            return;
        }
        // Each step's time at its entry and exit pace (constant pace change).
        let times: Vec<f64> = (0..pace_times.len()).map(|i| if pace_times[i] > 0.0 { 2.0 * pace_times[i] / (speeds[i] + speeds[i + 1]) } else { 0.0 }).collect();
        let total: f64 = times.iter().sum();
        // Whole samples only: stretching the time only lowers speeds.
        let steps = (total / dt).ceil() as usize;
        let stretch = if steps > 0 { total / (steps as f64 * dt) } else { 1.0 };
        let (mut segment, mut segment_start) = (0, 0.0);
        for s in 1..=steps {
            let t = s as f64 * dt * stretch;
            while segment + 1 < times.len() && t > segment_start + times[segment] {
                segment_start += times[segment];
                segment += 1;
            }
            let f = if pace_times[segment] > 0.0 && times[segment] > 0.0 {
                let tau = (t - segment_start).clamp(0.0, times[segment]);
                let (v0, v1) = (speeds[segment], speeds[segment + 1]);
                let along = v0 * tau + 0.5 * (v1 - v0) / times[segment] * tau * tau;
                (along / pace_times[segment]).clamp(0.0, 1.0)
            } else {
                1.0
            };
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
