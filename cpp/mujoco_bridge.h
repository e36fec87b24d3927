// Facade over MuJoCo 2.2.2 and EGL for kumitate: plain values cross the
// boundary, never MuJoCo's own structs.
#pragma once
#include "rust/cxx.h"

#include <memory>
#include <vector>

namespace kumitate {

// mj_version() as "major.minor.patch" (MuJoCo encodes 2.2.2 as 222).
rust::String mujoco_version();

// Tries to create a surfaceless EGL context with desktop OpenGL (Mesa llvmpipe
// works without a GPU). Returns "" on success and a reason otherwise; the
// context is destroyed before returning. `vendor` receives EGL_VENDOR.
rust::String egl_offscreen_probe(rust::String& vendor);

// Loads a model (MJCF or URDF text, named `file_name` so that MuJoCo picks the
// parser by extension) from memory, sets the named joints' qpos, runs
// mj_kinematics, and appends for each named body its world position and
// quaternion (x y z qw qx qy qz) to `out`. Returns "" or the error.
rust::String mujoco_body_poses(rust::Str model_text, rust::Str file_name, rust::Slice<const rust::String> joints,
                               rust::Slice<const double> qpos, rust::Slice<const rust::String> bodies,
                               rust::Vec<double>& out);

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
  rust::String step(rust::Slice<const double> ctrl, size_t steps, bool gravity_compensation);
  // Joint positions of the named joints, in the given order.
  rust::String joint_positions(rust::Slice<const rust::String> joints, rust::Vec<double>& out) const;
  // World pose x y z qw qx qy qz of a body.
  rust::String body_pose(rust::Str body, rust::Vec<double>& out) const;
  // Names of the bodies in contact with `body` now (each once, sorted), with
  // the total normal force on it from each, N: "name=force".
  rust::String body_contacts(rust::Str body, rust::Vec<rust::String>& out) const;
  // Sets qpos of named joints and recomputes kinematics (no time passes).
  rust::String set_joint_positions(rust::Slice<const rust::String> joints, rust::Slice<const double> values);
  // Marks the joints whose dofs get gravity compensation.
  rust::String compensate(rust::Slice<const rust::String> joints);
  double time() const;
  // How often MuJoCo found a bad (non-finite or huge) position, velocity or
  // acceleration and reset the state, or ran out of room for contacts or
  // constraints and dropped some: a simulation after that means nothing.
  int instabilities() const;
  size_t actuator_count() const;
  void* model() const { return model_; }
  void* data() const { return data_; }

 private:
  void* model_;
  void* data_;
  std::vector<int> compensated_dofs_;
};

// Offscreen renderer: a surfaceless EGL context (Mesa llvmpipe, no GPU) and
// MuJoCo's visualiser; the context stays current on the creating thread.
class Renderer {
 public:
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  rust::String init(const Simulation& sim, int width, int height);
  // Renders the current state from a free camera; RGB rows top-down into `rgb`.
  rust::String render(const Simulation& sim, rust::Slice<const double> lookat, double distance, double azimuth,
                      double elevation, rust::Vec<uint8_t>& rgb);

 private:
  void* display_ = nullptr;
  void* context_ = nullptr;
  void* scene_ = nullptr;
  void* gl_ = nullptr;
  int width_ = 0;
  int height_ = 0;
};

std::unique_ptr<Renderer> renderer_new();

// Loads MJCF text (and any in-memory assets it names) into a simulation.
std::unique_ptr<Simulation> simulation_new(rust::Str mjcf, rust::String& error);

}  // namespace kumitate
