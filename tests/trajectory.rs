//! Time parameterisation: rest-to-rest moves and continuous Cartesian lines
//! keep every joint within its velocity and acceleration limits, start and
//! end at rest, and end exactly on their waypoints.

use kumitate::motion::trajectory::{Trajectory, TrajectoryBuilder, LINE_KINK_SHARE};

const RATE: f64 = 100.0;
const VELOCITY: [f64; 2] = [1.0, 2.0];
const ACCELERATION: [f64; 2] = [3.0, 3.0];

fn builder() -> TrajectoryBuilder {
    TrajectoryBuilder::new(RATE, vec![0.0, 0.0], [0.085, 0.085], VELOCITY.to_vec(), ACCELERATION.to_vec())
}

/// A dense, straight joint-space line from the origin: `n` waypoints to `end`.
fn line(end: [f64; 2], n: usize) -> Vec<Vec<f64>> {
    (1..=n).map(|i| end.iter().map(|e| e * i as f64 / n as f64).collect()).collect()
}

/// Largest finite-difference speed and acceleration of each joint.
fn peaks(t: &Trajectory) -> ([f64; 2], [f64; 2]) {
    let dt = 1.0 / RATE;
    let (mut v, mut a) = ([0.0f64; 2], [0.0f64; 2]);
    for k in 1..t.samples.len() {
        for j in 0..2 {
            v[j] = v[j].max((t.samples[k][j] - t.samples[k - 1][j]).abs() / dt);
            if k + 1 < t.samples.len() {
                a[j] = a[j].max((t.samples[k + 1][j] - 2.0 * t.samples[k][j] + t.samples[k - 1][j]).abs() / (dt * dt));
            }
        }
    }
    (v, a)
}

fn assert_within_limits(t: &Trajectory, what: &str) {
    let (v, a) = peaks(t);
    for j in 0..2 {
        assert!(v[j] <= VELOCITY[j] * 1.001, "{what}: joint {j} at {} rad/s over its limit {}", v[j], VELOCITY[j]);
        assert!(a[j] <= ACCELERATION[j] * 1.05, "{what}: joint {j} at {} rad/s^2 over its limit {}", a[j], ACCELERATION[j]);
    }
}

#[test]
fn a_continuous_line_respects_the_limits_and_ends_on_its_last_waypoint() {
    let path = line([1.2, -0.6], 60);
    let mut b = builder();
    b.follow_line(&path, &[]);
    let t = b.finish();
    assert_within_limits(&t, "line");
    assert_eq!(t.samples.last().unwrap(), path.last().unwrap(), "ends exactly on the last waypoint");
    // Starts and ends at rest: the first and last steps are small.
    let first = (t.samples[1][0] - t.samples[0][0]).abs() * RATE;
    let n = t.samples.len();
    let last = (t.samples[n - 1][0] - t.samples[n - 2][0]).abs() * RATE;
    assert!(first < 0.05 && last < 0.05, "speeds at the ends: {first} and {last} rad/s");
    // Progress is monotone along the line.
    assert!(t.samples.windows(2).all(|w| w[1][0] >= w[0][0] - 1e-12), "moves backwards");
}

#[test]
fn a_continuous_line_is_much_faster_than_stopping_at_every_waypoint() {
    let path = line([1.2, -0.6], 60);
    let mut stop_and_go = builder();
    stop_and_go.follow(&path);
    let mut continuous = builder();
    continuous.follow_line(&path, &[]);
    let (slow, fast) = (stop_and_go.time(), continuous.time());
    assert_within_limits(&stop_and_go.finish(), "stop and go");
    // Rest to rest over 1.2 rad at 1 rad/s and the acceleration the pace may
    // use (3 rad/s^2 less the share kept for corners) takes 1.2 + 1/a s.
    let a = 3.0 * (1.0 - LINE_KINK_SHARE);
    assert!((fast - (1.2 + 1.0 / a)).abs() < 0.02, "continuous line took {fast} s");
    assert!(slow > 3.0 * fast, "stopping at 60 waypoints took {slow} s, the line {fast} s");
}

#[test]
fn a_speed_cap_per_step_slows_the_line_down() {
    let path = line([0.3, 0.0], 30);
    // At most 1 step per 50 ms: at least 1.5 s for 30 steps.
    let mut capped = builder();
    capped.follow_line(&path, &vec![0.05; 30]);
    assert!(capped.time() >= 1.5, "capped line took {} s", capped.time());
    assert_within_limits(&capped.finish(), "capped line");
}

#[test]
fn a_line_that_turns_slows_down_at_the_turn_and_keeps_the_limits() {
    // 30 waypoints one way, then 30 at right angles: joint 1's velocity
    // changes from 0 to full pace at the corner within one sample, unless
    // the pace is capped there.
    let mut path = line([0.6, 0.0], 30);
    path.extend((1..=30).map(|i| vec![0.6, 0.6 * i as f64 / 30.0]));
    let mut b = builder();
    b.follow_line(&path, &[]);
    let t = b.finish();
    assert_within_limits(&t, "turning line");
    assert_eq!(t.samples.last().unwrap(), path.last().unwrap());
    // It slows down to turn: at the corner the speed is a small part of the peak.
    let speed = |k: usize| ((t.samples[k][0] - t.samples[k - 1][0]).powi(2) + (t.samples[k][1] - t.samples[k - 1][1]).powi(2)).sqrt() * RATE;
    let corner = (1..t.samples.len()).find(|&k| t.samples[k][1] > 1e-9).expect("the second leg");
    let peak = (1..t.samples.len()).map(speed).fold(0.0, f64::max);
    assert!(speed(corner) < 0.2 * peak, "{} rad/s at the corner, peak {peak}", speed(corner));
}
