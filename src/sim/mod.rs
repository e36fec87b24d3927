//! Simulation in MuJoCo: the MuJoCo and EGL links, the MJCF model, execution and verification.

mod ffi;

/// The version of the linked MuJoCo library from `mj_version`, e.g. "2.2.2".
pub fn mujoco_version() -> String {
    ffi::mujoco_version()
}

/// Whether an offscreen (surfaceless EGL) OpenGL context can be created here.
#[derive(Debug, Clone, serde::Serialize)]
pub struct OffscreenProbe {
    /// True when the context was created and made current.
    pub available: bool,
    /// EGL vendor and version, when EGL initialised.
    pub vendor: String,
    /// Why not, when unavailable.
    pub reason: Option<String>,
}

/// Creates and destroys a surfaceless EGL context to learn whether rendering works.
pub fn probe_offscreen() -> OffscreenProbe {
    let probe = ffi::egl_offscreen_probe();
    OffscreenProbe { available: probe.available, vendor: probe.vendor, reason: (!probe.available).then_some(probe.reason) }
}

/// World poses of `bodies` computed by MuJoCo's own kinematics (mj_kinematics)
/// for a model given as text (MJCF, or URDF when `file_name` ends in .urdf) with
/// the named joints at `qpos`. Used to check our kinematics against MuJoCo's.
pub fn mujoco_body_poses(model_text: &str, file_name: &str, joints: &[String], qpos: &[f64], bodies: &[String]) -> crate::Result<Vec<crate::math::Pose>> {
    if joints.len() != qpos.len() || qpos.iter().any(|q| !q.is_finite()) {
        return Err(crate::Error::Internal("mujoco_body_poses: joints and finite values must match".into()));
    }
    let out = ffi::mujoco_body_poses(model_text, file_name, joints, qpos, bodies).map_err(native)?;
    Ok(out
        .chunks(7)
        .map(|c| crate::math::PoseJson { xyz: [c[0], c[1], c[2]], quat: [c[3], c[4], c[5], c[6]] }.to_pose())
        .collect())
}

pub mod execute;
pub mod insertion;
pub mod robot_contacts;
pub mod schedule;
pub mod seated;
pub(crate) mod mjcf;

/// A MuJoCo simulation (model and data), freed on drop.
///
/// Every error, MuJoCo's own included, is an [`crate::Error::Native`] with
/// library "mujoco"; none aborts the process. After a MuJoCo error in
/// [`Simulation::step`] or [`Simulation::set_joint_positions`] the state is
/// whatever MuJoCo left half computed, and the simulation refuses any further
/// step, read or render with an error saying so.
pub struct Simulation {
    inner: cxx::UniquePtr<ffi::Simulation>,
}

/// A C++ exception from the bridge (a MuJoCo error, caught there, or the
/// bridge's own check) as the crate's error.
fn native(e: cxx::Exception) -> crate::Error {
    crate::Error::Native { library: "mujoco", reason: e.what().to_string() }
}

/// Test hooks. Not part of the crate's API.
#[doc(hidden)]
pub mod testing {
    /// Makes the next guarded MuJoCo region named `site` that runs on the
    /// calling thread call `mju_error(message)` before its MuJoCo calls, so
    /// that tests reach the error path of entry points that have no natural
    /// MuJoCo error. One-shot and per thread. The sites are the bridge's entry
    /// points: "simulation_new", "step", "set_joint_positions",
    /// "joint_positions", "body_pose", "body_contacts", "body_wrench",
    /// "compensate", "sleep", "wake", "asleep", "renderer_init", "render",
    /// "mujoco_body_poses", "bare_step_loop", and
    /// "in-memory model file" (the loading of any model text). An unknown
    /// site is an error.
    pub fn inject_mujoco_error(site: &str, message: &str) -> crate::Result<()> {
        super::ffi::inject_mujoco_error(site, message).map_err(super::native)
    }
}

impl Simulation {
    /// Loads an MJCF document.
    pub fn from_mjcf(mjcf: &str) -> crate::Result<Simulation> {
        let inner = ffi::simulation_new(mjcf).map_err(native)?;
        if inner.is_null() {
            return Err(crate::Error::Native { library: "mujoco", reason: "the bridge returned no simulation".into() });
        }
        Ok(Simulation { inner })
    }

    /// Sets the controls (one per actuator, in MJCF order) and advances `steps` physics steps.
    pub fn step(&mut self, ctrl: &[f64], steps: usize, gravity_compensation: bool) -> crate::Result<()> {
        if ctrl.len() != self.inner.actuator_count() || ctrl.iter().any(|c| !c.is_finite()) {
            return Err(crate::Error::Native { library: "mujoco", reason: format!("{} finite controls expected", self.inner.actuator_count()) });
        }
        self.inner.pin_mut().step(ctrl, steps, gravity_compensation).map_err(native)
    }

    /// Puts free bodies at rest to sleep: until [`Simulation::wake`] names
    /// them or a contact touches them, their geoms collide as the masks
    /// `contype` and `conaffinity` say (MuJoCo's bitmasks: leave out what the
    /// bodies rest on), their velocity is zero and their gravity is balanced,
    /// so they stay exactly where they are at no cost to the solver. A body
    /// without a free joint, or an unknown one, is an error.
    pub fn sleep(&mut self, bodies: &[String], contype: i32, conaffinity: i32) -> crate::Result<()> {
        self.inner.pin_mut().sleep(bodies, contype, conaffinity).map_err(native)
    }

    /// Wakes a sleeping body (an awake one stays awake): it collides with
    /// its own masks and moves again from the next step on.
    pub fn wake(&mut self, body: &str) -> crate::Result<()> {
        self.inner.pin_mut().wake(body).map_err(native)
    }

    /// Whether `body` sleeps now (an unknown body is an error).
    pub fn asleep(&self, body: &str) -> crate::Result<bool> {
        self.inner.asleep(body).map_err(native)
    }

    /// What the solver has done over every step so far.
    pub fn statistics(&self) -> SolverStatistics {
        let s = self.inner.statistics();
        let per_step = |sum: u64| if s.steps > 0 { sum as f64 / s.steps as f64 } else { 0.0 };
        SolverStatistics { steps: s.steps, iterations: per_step(s.iterations), capped: s.capped, contacts: per_step(s.contacts), rows: per_step(s.rows), stepping_s: s.stepping_s }
    }

    /// Feeds the bias forces of these joints forward at every step.
    pub fn compensate(&mut self, joints: &[String]) -> crate::Result<()> {
        self.inner.pin_mut().compensate(joints).map_err(native)
    }

    /// Sets joint positions (no time passes).
    pub fn set_joint_positions(&mut self, joints: &[String], values: &[f64]) -> crate::Result<()> {
        self.inner.pin_mut().set_joint_positions(joints, values).map_err(native)
    }

    /// Joint positions, in the order named.
    pub fn joint_positions(&self, joints: &[String]) -> crate::Result<Vec<f64>> {
        self.inner.joint_positions(joints).map_err(native)
    }

    /// A body's world pose.
    pub fn body_pose(&self, body: &str) -> crate::Result<crate::math::Pose> {
        let out = self.inner.body_pose(body).map_err(native)?;
        Ok(crate::math::PoseJson { xyz: [out[0], out[1], out[2]], quat: [out[3], out[4], out[5], out[6]] }.to_pose())
    }

    /// The bodies touching `body` now, each with the total normal force it
    /// exerts, N (sorted by name).
    pub fn body_contacts(&self, body: &str) -> crate::Result<Vec<(String, f64)>> {
        let out = self.inner.body_contacts(body).map_err(native)?;
        Ok(out.into_iter().map(|c| (c.body, c.force)).collect())
    }

    /// The net contact wrench on `body` now from everything it touches but
    /// the bodies named in `excluded` (e.g. the fingers holding it): force
    /// (N) and torque (N m, about the body's frame origin), both in the
    /// world frame. An unknown body, in either argument, is an error.
    pub fn body_wrench(&self, body: &str, excluded: &[String]) -> crate::Result<Wrench> {
        let w = self.inner.body_wrench(body, excluded).map_err(native)?;
        match w.as_slice() {
            [fx, fy, fz, tx, ty, tz] => Ok(Wrench { force: crate::math::Vec3::new(*fx, *fy, *fz), torque: crate::math::Vec3::new(*tx, *ty, *tz) }),
            _ => Err(crate::Error::Native { library: "mujoco", reason: format!("body_wrench returned {} numbers, not 6", w.len()) }),
        }
    }

    /// How often MuJoCo reset an unstable state (bad position, velocity or
    /// acceleration) or dropped contacts or constraints for lack of room
    /// (`<size njmax nconmax>`) so far; anything after the first is meaningless.
    pub fn instabilities(&self) -> i32 {
        self.inner.instabilities()
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.inner.time()
    }
}

/// What MuJoCo's solver did, per physics step on average, and the time it took.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize)]
pub struct SolverStatistics {
    /// Physics steps taken.
    pub steps: u64,
    /// Solver iterations per step.
    pub iterations: f64,
    /// Steps whose solver stopped at the iteration limit, not converged.
    pub capped: u64,
    /// Contacts per step.
    pub contacts: f64,
    /// Constraint rows per step (contacts, equalities, limits).
    pub rows: f64,
    /// Wall time spent in [`Simulation::step`] (MuJoCo's mj_step and the
    /// bridge's work around it), s.
    pub stepping_s: f64,
}

/// What [`bare_step_loop`] measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BareLoop {
    /// Physics steps taken.
    pub steps: u64,
    /// Simulated time at the end, s.
    pub simulated_s: f64,
    /// Wall time of the loop alone (not the loading), s.
    pub wall_s: f64,
}

/// The reference of the simulation benchmark: loads `mjcf` and calls
/// mj_step with zero controls, and nothing else, until `seconds` (s) are
/// simulated, as a few lines of C would.
pub fn bare_step_loop(mjcf: &str, seconds: f64) -> crate::Result<BareLoop> {
    let b = ffi::bare_step_loop(mjcf, seconds).map_err(native)?;
    Ok(BareLoop { steps: b.steps, simulated_s: b.simulated_s, wall_s: b.wall_s })
}

/// A force and a torque on a body, world frame.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Wrench {
    /// Force, N.
    pub force: crate::math::Vec3,
    /// Torque about the body's frame origin, N m.
    pub torque: crate::math::Vec3,
}

/// An offscreen renderer of a simulation (surfaceless EGL, Mesa llvmpipe; no GPU needed).
pub struct Renderer {
    inner: cxx::UniquePtr<ffi::Renderer>,
    /// Frame size, pixels.
    pub width: usize,
    /// Frame height, pixels.
    pub height: usize,
}

/// A free camera: what it looks at (world, m), from how far (m), azimuth and elevation (degrees).
#[derive(Debug, Clone, Copy)]
pub struct Camera {
    pub lookat: [f64; 3],
    pub distance: f64,
    pub azimuth: f64,
    pub elevation: f64,
}

impl Renderer {
    /// Creates the GL context and MuJoCo's render context for `sim`'s model.
    /// The renderer draws that simulation only.
    pub fn new(sim: &Simulation, width: usize, height: usize) -> crate::Result<Renderer> {
        let (Ok(w), Ok(h)) = (i32::try_from(width), i32::try_from(height)) else {
            return Err(crate::Error::Native { library: "mujoco", reason: format!("frame size {width}x{height} is too large") });
        };
        let mut inner = ffi::renderer_new();
        inner.pin_mut().init(&sim.inner, w, h).map_err(native)?;
        Ok(Renderer { inner, width, height })
    }

    /// Renders the current state of `sim`: RGB, rows top-down. `sim` must be
    /// the simulation the renderer was made for (an error otherwise); it is
    /// not changed (the renderer builds its scene from a copy of the state).
    pub fn render(&mut self, sim: &Simulation, camera: &Camera) -> crate::Result<Vec<u8>> {
        self.inner.pin_mut().render(&sim.inner, &camera.lookat, camera.distance, camera.azimuth, camera.elevation).map_err(native)
    }
}
