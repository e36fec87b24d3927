//! The private cxx bridge to cpp/mujoco_bridge.{h,cc}. Only this module touches MuJoCo and EGL.

#[cxx::bridge(namespace = "kumitate")]
mod bridge {
    unsafe extern "C++" {
        include!("mujoco_bridge.h");

        /// MuJoCo's version from mj_version(), "major.minor.patch".
        fn mujoco_version() -> String;
        /// "" when a surfaceless EGL context with desktop GL can be made, else why not.
        fn egl_offscreen_probe(vendor: &mut String) -> String;
        /// "" or an error; appends x y z qw qx qy qz per body after mj_kinematics.
        /// A model and its data; freed on drop (C++ destructor).
        type Simulation;
        /// Loads MJCF text; null and `error` set on failure.
        fn simulation_new(mjcf: &str, error: &mut String) -> UniquePtr<Simulation>;
        fn step(self: Pin<&mut Simulation>, ctrl: &[f64], steps: usize, gravity_compensation: bool) -> String;
        fn joint_positions(self: &Simulation, joints: &[String], out: &mut Vec<f64>) -> String;
        fn body_pose(self: &Simulation, body: &str, out: &mut Vec<f64>) -> String;
        fn body_contacts(self: &Simulation, body: &str, out: &mut Vec<String>) -> String;
        fn set_joint_positions(self: Pin<&mut Simulation>, joints: &[String], values: &[f64]) -> String;
        fn compensate(self: Pin<&mut Simulation>, joints: &[String]) -> String;
        fn time(self: &Simulation) -> f64;
        fn instabilities(self: &Simulation) -> i32;
        fn actuator_count(self: &Simulation) -> usize;
        /// An offscreen renderer (EGL + MuJoCo's visualiser); freed on drop.
        type Renderer;
        fn renderer_new() -> UniquePtr<Renderer>;
        fn init(self: Pin<&mut Renderer>, sim: &Simulation, width: i32, height: i32) -> String;
        fn render(self: Pin<&mut Renderer>, sim: &Simulation, lookat: &[f64], distance: f64, azimuth: f64, elevation: f64, rgb: &mut Vec<u8>) -> String;
        fn mujoco_body_poses(model_text: &str, file_name: &str, joints: &[String], qpos: &[f64], bodies: &[String], out: &mut Vec<f64>) -> String;
    }
}

pub(crate) use bridge::{egl_offscreen_probe, mujoco_body_poses, mujoco_version, simulation_new, renderer_new, Renderer, Simulation};
