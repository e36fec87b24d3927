//! The private cxx bridge to cpp/mujoco_bridge.{h,cc}. Only this module touches MuJoCo and EGL.
//!
//! Every fallible function is declared `-> Result<T>`: cxx catches the
//! `std::exception` the C++ side throws and returns its `what()` as a
//! [`cxx::Exception`]. MuJoCo's own errors (mju_error) never unwind: the C++
//! side longjmps out of MuJoCo to a setjmp point on the same thread and throws
//! from there, in C++ code (see the notes at the top of mujoco_bridge.cc).

#[cxx::bridge(namespace = "kumitate")]
mod bridge {
    /// What `egl_offscreen_probe` found.
    struct EglProbe {
        /// A surfaceless context with desktop OpenGL was created and made current.
        available: bool,
        /// EGL vendor and version, when EGL initialised (also when unavailable).
        vendor: String,
        /// Why not, when unavailable (empty when available).
        reason: String,
    }

    /// A body in contact with another, and the total normal force between them, N.
    struct BodyForce {
        body: String,
        force: f64,
    }

    /// Sums over the steps of a simulation so far.
    struct SolverStatistics {
        steps: u64,
        /// Solver iterations (mjData.solver_iter of each step).
        iterations: u64,
        /// Steps whose solver used every iteration allowed (`<option iterations>`).
        capped: u64,
        /// Contacts (mjData.ncon of each step).
        contacts: u64,
        /// Constraint rows (mjData.nefc of each step).
        rows: u64,
        /// Wall time spent stepping (the step calls), s.
        stepping_s: f64,
    }

    /// What `bare_step_loop` did.
    struct BareLoop {
        steps: u64,
        /// Simulated time at the end, s.
        simulated_s: f64,
        /// Wall time of the loop, s.
        wall_s: f64,
    }

    // SAFETY: the declarations below match cpp/mujoco_bridge.h one for one
    // (cxx checks the signatures when it compiles the generated C++). None of
    // the functions keeps a reference to its arguments past the call; the
    // Simulation and Renderer objects own their MuJoCo and EGL resources and
    // free them in their C++ destructors. Simulation and Renderer are not Send
    // or Sync (cxx's default for opaque C++ types): a Renderer's EGL context is
    // used on the thread that created it, and no Simulation is used from two
    // threads at once. A Renderer keeps the model pointer and the id of the
    // Simulation it was made for only to compare them, never to dereference
    // them after that Simulation is gone: render is given the Simulation itself.
    unsafe extern "C++" {
        include!("mujoco_bridge.h");

        /// MuJoCo's version from mj_version(), "major.minor.patch".
        fn mujoco_version() -> String;
        /// Whether a surfaceless EGL context with desktop GL can be made, and why not.
        fn egl_offscreen_probe() -> EglProbe;
        /// Test hook: the next guarded region named `site` on this thread calls mju_error(message).
        fn inject_mujoco_error(site: &str, message: &str) -> Result<()>;
        /// A model and its data; freed on drop (C++ destructor).
        type Simulation;
        /// Loads MJCF text and runs mj_forward once.
        fn simulation_new(mjcf: &str) -> Result<UniquePtr<Simulation>>;
        fn step(self: Pin<&mut Simulation>, ctrl: &[f64], steps: usize, gravity_compensation: bool) -> Result<()>;
        fn joint_positions(self: &Simulation, joints: &[String]) -> Result<Vec<f64>>;
        /// x y z qw qx qy qz.
        fn body_pose(self: &Simulation, body: &str) -> Result<Vec<f64>>;
        fn body_contacts(self: &Simulation, body: &str) -> Result<Vec<BodyForce>>;
        /// Net contact force (N) and torque about the body's origin (N m), world frame, from every contact but those with `excluded`.
        fn body_wrench(self: &Simulation, body: &str, excluded: &[String]) -> Result<Vec<f64>>;
        fn set_joint_positions(self: Pin<&mut Simulation>, joints: &[String], values: &[f64]) -> Result<()>;
        fn compensate(self: Pin<&mut Simulation>, joints: &[String]) -> Result<()>;
        fn sleep(self: Pin<&mut Simulation>, bodies: &[String], contype: i32, conaffinity: i32) -> Result<()>;
        fn wake(self: Pin<&mut Simulation>, body: &str) -> Result<()>;
        fn asleep(self: &Simulation, body: &str) -> Result<bool>;
        fn statistics(self: &Simulation) -> SolverStatistics;
        /// Loads MJCF text and runs bare mj_step calls until `seconds` are simulated.
        fn bare_step_loop(mjcf: &str, seconds: f64) -> Result<BareLoop>;
        fn time(self: &Simulation) -> f64;
        fn instabilities(self: &Simulation) -> i32;
        fn actuator_count(self: &Simulation) -> usize;
        /// An offscreen renderer (EGL + MuJoCo's visualiser) for one simulation's model; freed on drop.
        type Renderer;
        fn renderer_new() -> UniquePtr<Renderer>;
        fn init(self: Pin<&mut Renderer>, sim: &Simulation, width: i32, height: i32) -> Result<()>;
        /// RGB rows top-down; an error if `sim` is not the simulation given to init.
        fn render(self: Pin<&mut Renderer>, sim: &Simulation, lookat: &[f64], distance: f64, azimuth: f64, elevation: f64) -> Result<Vec<u8>>;
        /// x y z qw qx qy qz per body after mj_kinematics.
        fn mujoco_body_poses(model_text: &str, file_name: &str, joints: &[String], qpos: &[f64], bodies: &[String]) -> Result<Vec<f64>>;
    }
}

pub(crate) use bridge::{bare_step_loop, egl_offscreen_probe, inject_mujoco_error, mujoco_body_poses, mujoco_version, renderer_new, simulation_new, Renderer, Simulation};
