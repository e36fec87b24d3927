// Facade over MuJoCo 2.2.2 and EGL for kumitate: plain values cross the
// boundary, never MuJoCo's own structs.
//
// Errors: every function below that can fail throws a std::exception (the cxx
// bridge declares it `-> Result<T>`, so Rust gets an Err with its what()).
// MuJoCo itself reports errors through mju_error, a C callback that must not
// return: ours (installed once per process) longjmps back to a setjmp point in
// the entry point that called MuJoCo, on the calling thread, and the entry
// point throws from there, in C++ code. No exception ever crosses MuJoCo's C
// frames. See "guarded regions" in mujoco_bridge.cc.
#pragma once
#include "rust/cxx.h"

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace kumitate {

// Shared with Rust (defined by the cxx bridge in src/sim/ffi.rs).
struct EglProbe;
struct BodyForce;
struct SolverStatistics;
struct BareLoop;

// mj_version() as "major.minor.patch" (MuJoCo encodes 2.2.2 as 222).
rust::String mujoco_version();

// Tries to create a surfaceless EGL context with desktop OpenGL (Mesa llvmpipe
// works without a GPU); the context is destroyed before returning. Never throws:
// a failure is reported in the result.
EglProbe egl_offscreen_probe();

// Test hook: the next guarded region named `site` that runs on the calling
// thread calls mju_error(message) first, so that the error path of that entry
// point can be exercised. One-shot; throws on an unknown site.
void inject_mujoco_error(rust::Str site, rust::Str message);

// Loads a model (MJCF or URDF text, named `file_name` so that MuJoCo picks the
// parser by extension) from memory, sets the named joints' qpos, runs
// mj_kinematics, and returns for each named body its world position and
// quaternion (x y z qw qx qy qz).
rust::Vec<double> mujoco_body_poses(rust::Str model_text, rust::Str file_name, rust::Slice<const rust::String> joints,
                                    rust::Slice<const double> qpos, rust::Slice<const rust::String> bodies);

// The benchmark's reference: loads model text, then calls mj_step with zero
// controls, and nothing else, until `seconds` of simulated time have passed;
// the wall time covers the loop only (not the loading).
BareLoop bare_step_loop(rust::Str mjcf, double seconds);

// A MuJoCo model and its data, owned; freed on destruction.
class Simulation {
 public:
  Simulation(void* model, void* data);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;
  // Sets the actuator controls and runs `steps` physics steps; with
  // `gravity_compensation`, the robot joints named at creation get their bias
  // forces (gravity, Coriolis) fed forward (MuJoCo 2.2 has no gravcomp).
  void step(rust::Slice<const double> ctrl, size_t steps, bool gravity_compensation);
  // Joint positions of the named joints, in the given order.
  rust::Vec<double> joint_positions(rust::Slice<const rust::String> joints) const;
  // World pose x y z qw qx qy qz of a body.
  rust::Vec<double> body_pose(rust::Str body) const;
  // The bodies in contact with `body` now (each once, sorted by name), with
  // the total normal force on it from each, N.
  rust::Vec<BodyForce> body_contacts(rust::Str body) const;
  // The net contact wrench on `body` now from every contact but those with the
  // bodies named in `excluded` (an unknown name throws): force x y z (N) and
  // torque x y z about the body's frame origin (N m), both in the world frame.
  // Throws on an unknown body.
  rust::Vec<double> body_wrench(rust::Str body, rust::Slice<const rust::String> excluded) const;
  // Sets qpos of named joints and recomputes everything (mj_forward; no time passes).
  void set_joint_positions(rust::Slice<const rust::String> joints, rust::Slice<const double> values);
  // Marks the joints whose dofs get gravity compensation.
  void compensate(rust::Slice<const rust::String> joints);
  // Puts the named bodies (each the child of a free joint, at rest) to sleep:
  // their geoms get the collision masks given (which must leave out what
  // they rest on), their velocity is zeroed and their bias forces are fed
  // forward at every step, so that they stay exactly where they are. A
  // sleeping body wakes (its own masks back, no more feed forward) when
  // `wake` names it or when a step ends with a contact on it. Throws on an
  // unknown body or one without a free joint.
  void sleep(rust::Slice<const rust::String> bodies, int contype, int conaffinity);
  // Wakes a sleeping body (nothing for an awake one). Throws on an unknown body.
  void wake(rust::Str body);
  // Whether a body sleeps now. Throws on an unknown body.
  bool asleep(rust::Str body) const;
  // Sums over every step so far: solver iterations, steps that used every
  // iteration allowed, contacts, constraint rows; and the wall time in step().
  SolverStatistics statistics() const;
  double time() const;
  // How often MuJoCo found a bad (non-finite or huge) position, velocity or
  // acceleration and reset the state, or ran out of room for contacts or
  // constraints and dropped some: a simulation after that means nothing.
  int instabilities() const;
  size_t actuator_count() const;
  void* model() const { return model_; }
  void* data() const { return data_; }
  // A number no other Simulation of this process has had (addresses can be reused).
  std::uint64_t id() const { return id_; }
  // Throws if an earlier MuJoCo error interrupted a computation on the data:
  // MuJoCo stopped half way (its stack still marked, arrays half updated), so
  // the state means nothing and every later use of it is refused.
  void check_usable() const;

 private:
  // Runs the guarded region `site`, which changes the data: after a MuJoCo
  // error in it, the simulation is marked unusable and the error thrown.
  template <typename Body>
  void change(const char* site, Body&& body);

  void* model_;
  void* data_;
  std::uint64_t id_;
  // Why the state is undefined (empty while it is fine).
  std::string broken_;
  std::vector<int> compensated_dofs_;
  // Per body: sleeping (1) or not (0). Per geom: its masks while awake.
  std::vector<char> sleeping_;
  std::vector<int> awake_contype_;
  std::vector<int> awake_conaffinity_;
  // Sums of what every step so far reported (see statistics()).
  std::uint64_t steps_ = 0;
  std::uint64_t solver_iterations_ = 0;
  std::uint64_t capped_ = 0;
  std::uint64_t contacts_ = 0;
  std::uint64_t rows_ = 0;
  // Wall time spent in step(), s.
  double stepping_s_ = 0.0;
};

// Offscreen renderer: a surfaceless EGL context (Mesa llvmpipe, no GPU) and
// MuJoCo's visualiser, for the model of one Simulation (the one given to init).
// Its context is made current on the calling thread whenever it is used.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  void init(const Simulation& sim, int width, int height);
  // Renders the current state of `sim` (the Simulation given to init) from a
  // free camera; RGB rows top-down.
  rust::Vec<std::uint8_t> render(const Simulation& sim, rust::Slice<const double> lookat, double distance, double azimuth,
                                 double elevation);

 private:
  void make_current() const;

  void* display_ = nullptr;
  void* context_ = nullptr;
  void* scene_ = nullptr;
  void* gl_ = nullptr;
  // The renderer's own mjData for the model, into which render copies the
  // simulation's state (see Renderer::render).
  void* scratch_ = nullptr;
  // The model (and Simulation) init was given: render refuses any other.
  const void* model_ = nullptr;
  std::uint64_t simulation_id_ = 0;
  int width_ = 0;
  int height_ = 0;
  std::vector<unsigned char> pixels_;
};

std::unique_ptr<Renderer> renderer_new();

// Loads MJCF text into a simulation and runs mj_forward once.
std::unique_ptr<Simulation> simulation_new(rust::Str mjcf);

}  // namespace kumitate
