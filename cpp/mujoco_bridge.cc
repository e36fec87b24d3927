#include "mujoco_bridge.h"
#include "pad_contacts.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "kumitate/src/sim/ffi.rs.h"

namespace kumitate {

namespace {

// ---------------------------------------------------------------------------
// MuJoCo errors: guarded regions.
//
// MuJoCo reports an error by calling mju_user_error, and that callback must
// not return (if it did, MuJoCo would carry on with a broken state; its
// default prints, waits for Enter and exits the process). Throwing a C++
// exception from it would unwind through MuJoCo's C frames, which is undefined
// behaviour. So, as MuJoCo's own Python bindings do, our handler longjmps back
// to a setjmp made just before the MuJoCo calls (run_trapped), and the entry
// point throws from there, in C++ code, after control is back.
//
// mju_user_error is one process-wide pointer: it is set once (install_handlers)
// and never changed. The jump target and the message are per thread (ErrorTrap),
// so that threads failing at the same time each jump to their own frame with
// their own message. An error on a thread that has no jump target armed (a
// MuJoCo call outside any guarded region, which would be a bug here) prints
// the message and aborts instead of returning into MuJoCo.
//
// MuJoCo's compiler (inside mj_loadXML) installs its own thread-local handler
// while it compiles, which throws and catches C++ exceptions inside its own
// C++ code: compile errors come back from mj_loadXML as text, never through
// ours.
//
// Rules of a guarded region (the callable given to guarded or trapped):
// - it only calls MuJoCo's C API and reads and writes plain C data: it creates
//   no object with a non-trivial destructor and nothing in it throws (C++ makes
//   a longjmp that skips a destructor undefined);
// - its results go out through variables of the caller captured by reference:
//   those live outside run_trapped, the frame that calls setjmp (which is never
//   inlined), so they keep what was stored in them when a longjmp comes back;
// - every C++ thing (strings, vectors, allocation, exceptions) happens before
//   or after it.
// mj_loadXML is the one MuJoCo call made outside a guarded region: it is C++
// inside (it holds a mutex and a parsed XML document while it works), and a
// longjmp through it would skip those destructors (the mutex would stay locked
// and every later load would hang). It returns its errors as text; an error
// that reached our handler from inside it anyway would find no jump target and
// abort, which is better than a hang or a corrupted parser.
// ---------------------------------------------------------------------------

constexpr std::size_t kMessageSize = 1024;

struct ErrorTrap {
  // Where the handler jumps; null outside a guarded region.
  std::jmp_buf* target = nullptr;
  // The last MuJoCo error on this thread.
  char message[kMessageSize] = {};
};

thread_local ErrorTrap trap;
// Test hook (inject_mujoco_error): the next guarded region of this name on this
// thread calls mju_error(injected_message) first.
thread_local std::string injected_site;
thread_local std::string injected_message;

// The names of the guarded regions, for inject_mujoco_error.
const char* const kSites[] = {"in-memory model file", "simulation_new", "step", "joint_positions",
                              "body_pose", "body_contacts", "body_wrench", "set_joint_positions", "compensate",
                              "sleep", "wake", "asleep", "renderer_init", "render", "mujoco_body_poses",
                              "bare_step_loop"};

[[noreturn]] void on_mujoco_error(const char* message) {
  ErrorTrap& t = trap;
  std::snprintf(t.message, sizeof(t.message), "%s", message != nullptr ? message : "(no message)");
  if (std::jmp_buf* target = t.target) {
    t.target = nullptr;  // run_trapped restores the outer target
    std::longjmp(*target, 1);
  }
  std::fprintf(stderr,
               "kumitate: MuJoCo reported an error outside a guarded call (a bug in cpp/mujoco_bridge.cc); "
               "aborting rather than returning into MuJoCo: %s\n",
               t.message);
  std::fflush(stderr);
  std::abort();
}

// MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the current
// folder; the warnings that matter are counted in mjData.warning and read by
// Simulation::instabilities.
void ignore_mujoco_warning(const char*) {}

void install_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    mju_user_error = on_mujoco_error;
    mju_user_warning = ignore_mujoco_warning;
  });
  install_pad_contacts();
}

// Runs `body` with this thread's jump target set to a frame here. Returns true
// if it finished, false (the message in trap.message) if MuJoCo reported an
// error inside it. Never inlined: the setjmp must stay in its own frame, apart
// from the caller's variables that `body` writes (see the rules above).
template <typename Body>
[[gnu::noinline]] bool run_trapped(Body& body) {
  ErrorTrap& t = trap;
  std::jmp_buf* const outer = t.target;
  std::jmp_buf here;
  t.target = &here;
  if (setjmp(here) != 0) {
    t.target = outer;
    return false;
  }
  body();
  t.target = outer;
  return true;
}

// Whether a test armed an error for `site` on this thread; disarms it.
const char* take_injected(const char* site) {
  if (injected_site.empty() || injected_site != site) return nullptr;
  injected_site.clear();
  return injected_message.c_str();
}

// run_trapped for the guarded region `site` (with the test hook).
template <typename Body>
bool trapped(const char* site, Body&& body) {
  install_handlers();
  const char* const injected = take_injected(site);
  auto region = [&] {
    if (injected != nullptr) mju_error(injected);
    body();
  };
  return run_trapped(region);
}

[[noreturn]] void throw_mujoco_error(const char* site) {
  std::string text = std::string("MuJoCo error in ") + site + ": " + trap.message;
  throw std::runtime_error(text);
}

// A guarded region that throws (from here, in C++) when MuJoCo reported an error.
template <typename Body>
void guarded(const char* site, Body&& body) {
  if (!trapped(site, body)) throw_mujoco_error(site);
}

// A guarded region whose error cannot be reported (destructors): the freeing
// functions never call mju_error, this only keeps every MuJoCo call trapped.
template <typename Body>
void quietly(Body&& body) {
  install_handlers();
  (void)run_trapped(body);
}

struct ModelDeleter {
  void operator()(mjModel* m) const {
    quietly([m] { mj_deleteModel(m); });
  }
};
struct DataDeleter {
  void operator()(mjData* d) const {
    quietly([d] { mj_deleteData(d); });
  }
};
struct VfsDeleter {
  void operator()(mjVFS* v) const {
    quietly([v] { mj_deleteVFS(v); });
    delete v;
  }
};

std::vector<std::string> to_strings(rust::Slice<const rust::String> names) {
  std::vector<std::string> out;
  out.reserve(names.size());
  for (const auto& n : names) out.emplace_back(n.data(), n.size());
  return out;
}

std::vector<const char*> c_strings(const std::vector<std::string>& names) {
  std::vector<const char*> out;
  out.reserve(names.size());
  for (const auto& n : names) out.push_back(n.c_str());
  return out;
}

// mj_name2id of each name (-1 when absent), in the guarded region `site`.
std::vector<int> lookup(const char* site, const mjModel* m, mjtObj type, const std::vector<std::string>& names) {
  const std::vector<const char*> c = c_strings(names);
  std::vector<int> ids(names.size(), -1);
  const char* const* const cn = c.data();
  int* const out = ids.data();
  const std::size_t n = names.size();
  guarded(site, [&] {
    for (std::size_t i = 0; i < n; ++i) out[i] = mj_name2id(m, type, cn[i]);
  });
  return ids;
}

// Loads model text through an in-memory file `name` (MuJoCo picks the parser
// by its extension).
mjModel* load_model(const std::string& name, rust::Str text) {
  if (text.size() == 0) throw std::invalid_argument("the model text is empty");
  if (text.size() > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::length_error("the model text is too large for MuJoCo's in-memory files");
  // mjVFS is about 2 MB: on the heap. Value-initialised (empty), so that the
  // deleter is safe even if mj_defaultVFS never ran.
  std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS());
  mjVFS* const v = vfs.get();
  const char* const file = name.c_str();
  const char* const bytes = text.data();
  const int size = static_cast<int>(text.size());
  int made = -1;
  int index = -1;
  bool copied = false;
  guarded("in-memory model file", [&] {
    mj_defaultVFS(v);
    made = mj_makeEmptyFileVFS(v, file, size);
    if (made != 0) return;
    index = mj_findFileVFS(v, file);
    if (index < 0 || v->filesize[index] != size || v->filedata[index] == nullptr) return;
    std::memcpy(v->filedata[index], bytes, static_cast<std::size_t>(size));
    copied = true;
  });
  if (made == 1) throw std::runtime_error("cannot create the in-memory model file: MuJoCo's file system is full");
  if (made == 2) throw std::runtime_error("cannot create the in-memory model file: the name is taken");
  if (made != 0) throw std::runtime_error("cannot create the in-memory model file");
  if (index < 0) throw std::runtime_error("the in-memory model file was not found after it was made");
  if (!copied) throw std::runtime_error("the in-memory model file has the wrong size");
  char error[1000] = "";
  // Outside a guarded region, on purpose: see the notes at the top.
  mjModel* model = mj_loadXML(file, v, error, sizeof(error));
  if (model == nullptr) throw std::runtime_error(std::string("MuJoCo could not load the model: ") + error);
  return model;
}

std::atomic<std::uint64_t> next_simulation_id{1};

}  // namespace

rust::String mujoco_version() {
  // mj_version only returns a constant: it cannot fail.
  const int v = mj_version();
  return std::to_string(v / 100) + "." + std::to_string((v / 10) % 10) + "." + std::to_string(v % 10);
}

void inject_mujoco_error(rust::Str site, rust::Str message) {
  const std::string s(site.data(), site.size());
  bool known = false;
  for (const char* k : kSites) known = known || s == k;
  if (!known) {
    std::string all;
    for (const char* k : kSites) all += std::string(all.empty() ? "" : ", ") + k;
    throw std::invalid_argument("no guarded region \"" + s + "\" (there are: " + all + ")");
  }
  injected_site = s;
  injected_message.assign(message.data(), message.size());
}

EglProbe egl_offscreen_probe() {
  EglProbe probe;
  probe.available = false;
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) {
    probe.reason = "eglGetPlatformDisplayEXT is not available";
    return probe;
  }
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) {
    probe.reason = "no surfaceless EGL display (is libegl-mesa0 installed?)";
    return probe;
  }
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) {
    probe.reason = "eglInitialize failed";
    return probe;
  }
  const char* v = eglQueryString(display, EGL_VENDOR);
  probe.vendor = std::string(v ? v : "") + " EGL " + std::to_string(major) + "." + std::to_string(minor);
  std::string failure;
  const EGLint config_attributes[] = {EGL_RED_SIZE,        8, EGL_GREEN_SIZE,   8,  EGL_BLUE_SIZE,     8,
                                      EGL_DEPTH_SIZE,      24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                      EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (eglChooseConfig(display, config_attributes, &config, 1, &count) != EGL_TRUE || count < 1) {
    failure = "no EGL config with desktop OpenGL and a depth buffer";
  } else if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    failure = "eglBindAPI(EGL_OPENGL_API) failed";
  } else {
    EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
    if (context == EGL_NO_CONTEXT) {
      failure = "eglCreateContext failed";
    } else {
      if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE)
        failure = "eglMakeCurrent without a surface failed";
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
  }
  // No eglTerminate: the display is shared by the whole process (a renderer
  // may be using it), and terminating it would invalidate its contexts.
  probe.available = failure.empty();
  probe.reason = failure;
  return probe;
}

rust::Vec<double> mujoco_body_poses(rust::Str model_text, rust::Str file_name, rust::Slice<const rust::String> joints,
                                    rust::Slice<const double> qpos, rust::Slice<const rust::String> bodies) {
  if (joints.size() != qpos.size()) throw std::invalid_argument("joint names and values differ in length");
  std::unique_ptr<mjModel, ModelDeleter> model(load_model(std::string(file_name.data(), file_name.size()), model_text));
  const mjModel* const m = model.get();
  const std::vector<std::string> joint_names = to_strings(joints);
  const std::vector<std::string> body_names = to_strings(bodies);
  const std::vector<const char*> joint_c = c_strings(joint_names);
  const std::vector<const char*> body_c = c_strings(body_names);
  std::vector<double> poses(7 * body_names.size(), 0.0);
  const char* const* const jn = joint_c.data();
  const char* const* const bn = body_c.data();
  const double* const q = qpos.data();
  double* const out = poses.data();
  const std::size_t nj = joint_names.size();
  const std::size_t nb = body_names.size();
  mjData* d = nullptr;
  long missing_joint = -1;
  long missing_body = -1;
  const bool ok = trapped("mujoco_body_poses", [&] {
    d = mj_makeData(m);
    if (d == nullptr) return;
    for (std::size_t k = 0; k < nj; ++k) {
      const int id = mj_name2id(m, mjOBJ_JOINT, jn[k]);
      if (id < 0) {
        missing_joint = static_cast<long>(k);
        return;
      }
      d->qpos[m->jnt_qposadr[id]] = q[k];
    }
    mj_kinematics(m, d);
    for (std::size_t b = 0; b < nb; ++b) {
      const int id = mj_name2id(m, mjOBJ_BODY, bn[b]);
      if (id < 0) {
        missing_body = static_cast<long>(b);
        return;
      }
      for (int i = 0; i < 3; ++i) out[7 * b + i] = d->xpos[3 * id + i];
      for (int i = 0; i < 4; ++i) out[7 * b + 3 + i] = d->xquat[4 * id + i];
    }
  });
  std::unique_ptr<mjData, DataDeleter> data(d);
  if (!ok) throw_mujoco_error("mujoco_body_poses");
  if (!data) throw std::runtime_error("MuJoCo could not allocate the model's data");
  if (missing_joint >= 0) throw std::invalid_argument("MuJoCo's model has no joint " + joint_names[missing_joint]);
  if (missing_body >= 0) throw std::invalid_argument("MuJoCo's model has no body " + body_names[missing_body]);
  rust::Vec<double> result;
  result.reserve(poses.size());
  for (double x : poses) result.push_back(x);
  return result;
}

Simulation::Simulation(void* model, void* data)
    : model_(model), data_(data), id_(next_simulation_id.fetch_add(1, std::memory_order_relaxed)) {
  const mjModel* const m = static_cast<mjModel*>(model_);
  sleeping_.assign(static_cast<std::size_t>(m->nbody), 0);
  awake_contype_.assign(m->geom_contype, m->geom_contype + m->ngeom);
  awake_conaffinity_.assign(m->geom_conaffinity, m->geom_conaffinity + m->ngeom);
}

Simulation::~Simulation() {
  DataDeleter()(static_cast<mjData*>(data_));
  ModelDeleter()(static_cast<mjModel*>(model_));
}

void Simulation::check_usable() const {
  if (!broken_.empty())
    throw std::logic_error("an earlier MuJoCo error (" + broken_ + ") left this simulation's state undefined");
}

template <typename Body>
void Simulation::change(const char* site, Body&& body) {
  check_usable();
  if (!trapped(site, body)) {
    broken_ = std::string(site) + ": " + trap.message;
    throw_mujoco_error(site);
  }
}

double Simulation::time() const { return static_cast<mjData*>(data_)->time; }

size_t Simulation::actuator_count() const { return static_cast<size_t>(static_cast<mjModel*>(model_)->nu); }

void Simulation::compensate(rust::Slice<const rust::String> joints) {
  const mjModel* m = static_cast<mjModel*>(model_);
  const std::vector<std::string> names = to_strings(joints);
  const std::vector<int> ids = lookup("compensate", m, mjOBJ_JOINT, names);
  std::vector<int> dofs;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0) throw std::invalid_argument("no joint " + names[k]);
    dofs.push_back(m->jnt_dofadr[ids[k]]);
  }
  compensated_dofs_ = std::move(dofs);
}

namespace {

// Wakes sleeping body `b`: its geoms' own masks back, no more feed forward.
// Plain C data only: called inside guarded regions.
void wake_body(const mjModel* m, mjData* d, int b, char* sleeping, const int* contype, const int* conaffinity) {
  sleeping[b] = 0;
  const int g0 = m->body_geomadr[b];
  for (int g = g0; g0 >= 0 && g < g0 + m->body_geomnum[b]; ++g) {
    m->geom_contype[g] = contype[g];
    m->geom_conaffinity[g] = conaffinity[g];
  }
  for (int v = m->body_dofadr[b]; v >= 0 && v < m->body_dofadr[b] + m->body_dofnum[b]; ++v) d->qfrc_applied[v] = 0.0;
}

}  // namespace

void Simulation::step(rust::Slice<const double> ctrl, size_t steps, bool gravity_compensation) {
  const mjModel* const m = static_cast<mjModel*>(model_);
  mjData* const d = static_cast<mjData*>(data_);
  if (ctrl.size() != static_cast<size_t>(m->nu)) throw std::invalid_argument("wrong number of controls");
  const double* const c = ctrl.data();
  const int* const dofs = compensated_dofs_.data();
  const std::size_t ndofs = compensated_dofs_.size();
  char* const sleeping = sleeping_.data();
  const int* const contype = awake_contype_.data();
  const int* const conaffinity = awake_conaffinity_.data();
  const auto started = std::chrono::steady_clock::now();
  change("step", [&] {
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = c[i];
    for (size_t k = 0; k < steps; ++k) {
      // The bias forces of the state the last step started from: one step
      // (2.5 ms) old, which costs no extra mj_forward. A sleeping body has
      // not moved since, so its own are exact and it stays where it is.
      if (gravity_compensation)
        for (std::size_t j = 0; j < ndofs; ++j) d->qfrc_applied[dofs[j]] = d->qfrc_bias[dofs[j]];
      for (int b = 0; b < m->nbody; ++b)
        if (sleeping[b])
          for (int v = m->body_dofadr[b]; v < m->body_dofadr[b] + m->body_dofnum[b]; ++v) d->qfrc_applied[v] = d->qfrc_bias[v];
      mj_step(m, d);
      ++steps_;
      solver_iterations_ += static_cast<std::uint64_t>(d->solver_iter);
      if (d->solver_iter >= m->opt.iterations) ++capped_;
      contacts_ += static_cast<std::uint64_t>(d->ncon);
      rows_ += static_cast<std::uint64_t>(d->nefc);
      // Something touched a sleeping body: it takes part from the next step on.
      for (int i = 0; i < d->ncon; ++i)
        for (int g : {d->contact[i].geom1, d->contact[i].geom2})
          if (sleeping[m->geom_bodyid[g]]) wake_body(m, d, m->geom_bodyid[g], sleeping, contype, conaffinity);
    }
  });
  stepping_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  for (int i = 0; i < m->nq; ++i)
    if (!std::isfinite(d->qpos[i])) throw std::runtime_error("the simulation diverged (non-finite state)");
}

namespace {

// The id of the body named `name` (looked up in the guarded region `site`); throws when there is none.
int body_id(const char* site, const mjModel* m, rust::Str name) {
  const std::vector<std::string> names{std::string(name.data(), name.size())};
  const int id = lookup(site, m, mjOBJ_BODY, names)[0];
  if (id < 0) throw std::invalid_argument("no body " + names[0]);
  return id;
}

}  // namespace

void Simulation::sleep(rust::Slice<const rust::String> bodies, int contype, int conaffinity) {
  const mjModel* const m = static_cast<mjModel*>(model_);
  mjData* const d = static_cast<mjData*>(data_);
  check_usable();
  const std::vector<std::string> names = to_strings(bodies);
  const std::vector<int> ids = lookup("sleep", m, mjOBJ_BODY, names);
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0) throw std::invalid_argument("no body " + names[k]);
    const int b = ids[k];
    if (m->body_jntnum[b] != 1 || m->jnt_type[m->body_jntadr[b]] != mjJNT_FREE)
      throw std::invalid_argument("body " + names[k] + " has no free joint: it cannot sleep");
  }
  const int* const id = ids.data();
  const std::size_t n = ids.size();
  char* const sleeping = sleeping_.data();
  change("sleep", [&] {
    for (std::size_t k = 0; k < n; ++k) {
      const int b = id[k];
      sleeping[b] = 1;
      const int g0 = m->body_geomadr[b];
      for (int g = g0; g0 >= 0 && g < g0 + m->body_geomnum[b]; ++g) {
        m->geom_contype[g] = contype;
        m->geom_conaffinity[g] = conaffinity;
      }
      for (int v = m->body_dofadr[b]; v < m->body_dofadr[b] + m->body_dofnum[b]; ++v) d->qvel[v] = 0.0;
    }
    // The bias forces (fed forward from the next step) of the bodies at rest.
    mj_forward(m, d);
  });
}

void Simulation::wake(rust::Str body) {
  const mjModel* const m = static_cast<mjModel*>(model_);
  mjData* const d = static_cast<mjData*>(data_);
  check_usable();
  const int b = body_id("wake", m, body);
  char* const sleeping = sleeping_.data();
  const int* const contype = awake_contype_.data();
  const int* const conaffinity = awake_conaffinity_.data();
  change("wake", [&] {
    if (sleeping[b]) wake_body(m, d, b, sleeping, contype, conaffinity);
  });
}

bool Simulation::asleep(rust::Str body) const {
  check_usable();
  return sleeping_[static_cast<std::size_t>(body_id("asleep", static_cast<mjModel*>(model_), body))] != 0;
}

SolverStatistics Simulation::statistics() const {
  return SolverStatistics{steps_, solver_iterations_, capped_, contacts_, rows_, stepping_s_};
}

int Simulation::instabilities() const {
  const mjData* d = static_cast<mjData*>(data_);
  return d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQVEL].number + d->warning[mjWARN_BADQPOS].number +
         d->warning[mjWARN_CONTACTFULL].number + d->warning[mjWARN_CNSTRFULL].number;
}

rust::Vec<double> Simulation::joint_positions(rust::Slice<const rust::String> joints) const {
  const mjModel* m = static_cast<mjModel*>(model_);
  const mjData* d = static_cast<mjData*>(data_);
  check_usable();
  const std::vector<std::string> names = to_strings(joints);
  const std::vector<int> ids = lookup("joint_positions", m, mjOBJ_JOINT, names);
  rust::Vec<double> out;
  out.reserve(ids.size());
  for (std::size_t k = 0; k < ids.size(); ++k) {
    if (ids[k] < 0) throw std::invalid_argument("no joint " + names[k]);
    out.push_back(d->qpos[m->jnt_qposadr[ids[k]]]);
  }
  return out;
}

void Simulation::set_joint_positions(rust::Slice<const rust::String> joints, rust::Slice<const double> values) {
  const mjModel* const m = static_cast<mjModel*>(model_);
  mjData* const d = static_cast<mjData*>(data_);
  if (joints.size() != values.size()) throw std::invalid_argument("names and values differ in length");
  const std::vector<std::string> names = to_strings(joints);
  const std::vector<const char*> c = c_strings(names);
  std::vector<int> ids(names.size(), -1);
  const char* const* const cn = c.data();
  int* const id = ids.data();
  const double* const v = values.data();
  const std::size_t n = names.size();
  long missing = -1;
  // Names first, then the values: nothing changes when a name is wrong.
  change("set_joint_positions", [&] {
    for (std::size_t k = 0; k < n; ++k) {
      id[k] = mj_name2id(m, mjOBJ_JOINT, cn[k]);
      if (id[k] < 0) {
        missing = static_cast<long>(k);
        return;
      }
    }
    for (std::size_t k = 0; k < n; ++k) d->qpos[m->jnt_qposadr[id[k]]] = v[k];
    mj_forward(m, d);
  });
  if (missing >= 0) throw std::invalid_argument("no joint " + names[missing]);
}

rust::Vec<double> Simulation::body_pose(rust::Str body) const {
  const mjModel* m = static_cast<mjModel*>(model_);
  const mjData* d = static_cast<mjData*>(data_);
  check_usable();
  const std::vector<std::string> names{std::string(body.data(), body.size())};
  const int id = lookup("body_pose", m, mjOBJ_BODY, names)[0];
  if (id < 0) throw std::invalid_argument("no body " + names[0]);
  rust::Vec<double> out;
  out.reserve(7);
  for (int i = 0; i < 3; ++i) out.push_back(d->xpos[3 * id + i]);
  for (int i = 0; i < 4; ++i) out.push_back(d->xquat[4 * id + i]);
  return out;
}

rust::Vec<BodyForce> Simulation::body_contacts(rust::Str body) const {
  const mjModel* const m = static_cast<mjModel*>(model_);
  const mjData* const d = static_cast<mjData*>(data_);
  check_usable();
  const std::string name(body.data(), body.size());
  const char* const cname = name.c_str();
  const int ncon = d->ncon > 0 ? d->ncon : 0;
  // Per contact: the other body (-1 when the contact does not involve `body`),
  // its name and the normal force.
  std::vector<int> other(static_cast<std::size_t>(ncon), -1);
  std::vector<const char*> other_name(static_cast<std::size_t>(ncon), nullptr);
  std::vector<double> normal(static_cast<std::size_t>(ncon), 0.0);
  int* const po = other.data();
  const char** const pn = other_name.data();
  double* const pf = normal.data();
  int id = -1;
  guarded("body_contacts", [&] {
    id = mj_name2id(m, mjOBJ_BODY, cname);
    if (id < 0) return;
    for (int c = 0; c < ncon; ++c) {
      const mjContact* contact = d->contact + c;
      const int b1 = m->geom_bodyid[contact->geom1];
      const int b2 = m->geom_bodyid[contact->geom2];
      if (b1 != id && b2 != id) continue;
      po[c] = b1 == id ? b2 : b1;
      pn[c] = mj_id2name(m, mjOBJ_BODY, po[c]);
      mjtNum wrench[6];
      mj_contactForce(m, d, c, wrench);
      pf[c] = wrench[0];
    }
  });
  if (id < 0) throw std::invalid_argument("no body " + name);
  std::map<std::string, double> force;
  for (int c = 0; c < ncon; ++c)
    if (other[c] >= 0) force[other_name[c] ? other_name[c] : "world"] += normal[c];
  rust::Vec<BodyForce> out;
  for (const auto& [body_name, f] : force) out.push_back(BodyForce{rust::String(body_name), f});
  return out;
}

// The contact force of `contact` on body `id` (one of its two bodies) in the
// world frame, and its torque about the body's frame origin, added to
// `wrench`. MuJoCo's contact frame has the normal (from geom1 to geom2) as its
// first row, the tangents as the next two; mj_contactForce gives the force
// and torque that geom1 exerts on geom2 in that frame, so geom1's body gets
// their opposite. Plain C data only: called inside a guarded region.
void add_contact_wrench(const mjModel* m, const mjData* d, int c, int id, double* wrench) {
  const mjContact* contact = d->contact + c;
  mjtNum local[6];
  mj_contactForce(m, d, c, local);
  const double sign = m->geom_bodyid[contact->geom2] == id ? 1.0 : -1.0;
  double force[3] = {0.0, 0.0, 0.0};
  double torque[3] = {0.0, 0.0, 0.0};
  for (int axis = 0; axis < 3; ++axis)
    for (int i = 0; i < 3; ++i) {
      force[i] += sign * local[axis] * contact->frame[3 * axis + i];
      torque[i] += sign * local[3 + axis] * contact->frame[3 * axis + i];
    }
  const double* origin = d->xpos + 3 * id;
  const double r[3] = {contact->pos[0] - origin[0], contact->pos[1] - origin[1], contact->pos[2] - origin[2]};
  const double moment[3] = {r[1] * force[2] - r[2] * force[1], r[2] * force[0] - r[0] * force[2], r[0] * force[1] - r[1] * force[0]};
  for (int i = 0; i < 3; ++i) {
    wrench[i] += force[i];
    wrench[3 + i] += torque[i] + moment[i];
  }
}

rust::Vec<double> Simulation::body_wrench(rust::Str body, rust::Slice<const rust::String> excluded) const {
  const mjModel* const m = static_cast<mjModel*>(model_);
  const mjData* const d = static_cast<mjData*>(data_);
  check_usable();
  const std::vector<std::string> name{std::string(body.data(), body.size())};
  const int id = lookup("body_wrench", m, mjOBJ_BODY, name)[0];
  if (id < 0) throw std::invalid_argument("no body " + name[0]);
  const std::vector<std::string> others = to_strings(excluded);
  const std::vector<int> skip = lookup("body_wrench", m, mjOBJ_BODY, others);
  for (std::size_t k = 0; k < skip.size(); ++k)
    if (skip[k] < 0) throw std::invalid_argument("no body " + others[k]);
  const int* const ps = skip.data();
  const std::size_t nskip = skip.size();
  const int ncon = d->ncon > 0 ? d->ncon : 0;
  double wrench[6] = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  guarded("body_wrench", [&] {
    for (int c = 0; c < ncon; ++c) {
      const mjContact* contact = d->contact + c;
      const int b1 = m->geom_bodyid[contact->geom1];
      const int b2 = m->geom_bodyid[contact->geom2];
      if (b1 != id && b2 != id) continue;
      const int other = b1 == id ? b2 : b1;
      bool excluded_body = false;
      for (std::size_t k = 0; k < nskip; ++k) excluded_body = excluded_body || ps[k] == other;
      if (!excluded_body) add_contact_wrench(m, d, c, id, wrench);
    }
  });
  rust::Vec<double> out;
  out.reserve(6);
  for (double w : wrench) out.push_back(w);
  return out;
}

std::unique_ptr<Simulation> simulation_new(rust::Str mjcf) {
  std::unique_ptr<mjModel, ModelDeleter> model(load_model("scene.xml", mjcf));
  const mjModel* const m = model.get();
  mjData* d = nullptr;
  const bool ok = trapped("simulation_new", [&] {
    d = mj_makeData(m);
    if (d != nullptr) mj_forward(m, d);
  });
  std::unique_ptr<mjData, DataDeleter> data(d);
  if (!ok) throw_mujoco_error("simulation_new");
  if (!data) throw std::runtime_error("MuJoCo could not allocate the model's data");
  auto sim = std::make_unique<Simulation>(model.get(), data.get());
  model.release();
  data.release();
  return sim;
}

BareLoop bare_step_loop(rust::Str mjcf, double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0 || seconds > 1e6)
    throw std::invalid_argument("the simulated time must be between 0 and 1e6 s");
  std::unique_ptr<mjModel, ModelDeleter> model(load_model("scene.xml", mjcf));
  const mjModel* const m = model.get();
  mjData* d = nullptr;
  std::uint64_t steps = 0;
  double simulated = 0.0;
  std::chrono::steady_clock::time_point started, finished;
  const bool ok = trapped("bare_step_loop", [&] {
    d = mj_makeData(m);
    if (d == nullptr) return;
    started = std::chrono::steady_clock::now();
    while (d->time < seconds) {
      mj_step(m, d);
      ++steps;
    }
    finished = std::chrono::steady_clock::now();
    simulated = d->time;
  });
  std::unique_ptr<mjData, DataDeleter> data(d);
  if (!ok) throw_mujoco_error("bare_step_loop");
  if (!data) throw std::runtime_error("MuJoCo could not allocate the model's data");
  return BareLoop{steps, simulated, std::chrono::duration<double>(finished - started).count()};
}

std::unique_ptr<Renderer> renderer_new() { return std::make_unique<Renderer>(); }

Renderer::Renderer() {}

Renderer::~Renderer() {
  EGLDisplay display = static_cast<EGLDisplay>(display_);
  EGLContext context = static_cast<EGLContext>(context_);
  if (gl_) {
    // MuJoCo's GL objects (textures, framebuffers, display lists) live in our
    // context: delete them while it is current on this thread. If it cannot be
    // made current, make none current, so that the deletions touch no other
    // renderer's context (the objects go with our context below anyway).
    if (display == nullptr || context == nullptr ||
        eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) {
      if (display != nullptr) eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    }
    auto* gl = static_cast<mjrContext*>(gl_);
    quietly([gl] { mjr_freeContext(gl); });
    delete gl;
  }
  if (scene_) {
    auto* scene = static_cast<mjvScene*>(scene_);
    quietly([scene] { mjv_freeScene(scene); });
    delete scene;
  }
  if (scratch_) DataDeleter()(static_cast<mjData*>(scratch_));
  if (display != nullptr) {
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context != nullptr) eglDestroyContext(display, context);
  }
}

void Renderer::make_current() const {
  if (eglMakeCurrent(static_cast<EGLDisplay>(display_), EGL_NO_SURFACE, EGL_NO_SURFACE,
                     static_cast<EGLContext>(context_)) != EGL_TRUE) {
    char text[64];
    std::snprintf(text, sizeof(text), "eglMakeCurrent failed (EGL error 0x%x)", static_cast<unsigned>(eglGetError()));
    throw std::runtime_error(text);
  }
}

void Renderer::init(const Simulation& sim, int width, int height) {
  if (display_ != nullptr) throw std::logic_error("the renderer is already initialised");
  if (width <= 0 || height <= 0) throw std::invalid_argument("the frame size must be positive");
  auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) throw std::runtime_error("eglGetPlatformDisplayEXT is not available");
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) throw std::runtime_error("no surfaceless EGL display");
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) throw std::runtime_error("eglInitialize failed");
  display_ = display;
  const EGLint attributes[] = {EGL_RED_SIZE,        8, EGL_GREEN_SIZE,   8,  EGL_BLUE_SIZE,     8,
                               EGL_DEPTH_SIZE,      24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                               EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (eglChooseConfig(display, attributes, &config, 1, &count) != EGL_TRUE || count < 1)
    throw std::runtime_error("no EGL config");
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) throw std::runtime_error("eglBindAPI failed");
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT) throw std::runtime_error("eglCreateContext failed");
  context_ = context;
  make_current();
  const mjModel* const m = static_cast<const mjModel*>(sim.model());
  if (width > m->vis.global.offwidth || height > m->vis.global.offheight)
    throw std::invalid_argument("frame larger than the model's offscreen buffer");
  // Value-initialised, and owned by the renderer before MuJoCo fills them, so
  // that the destructor frees whatever a failed initialisation made.
  auto* scene = new mjvScene();
  scene_ = scene;
  auto* gl = new mjrContext();
  gl_ = gl;
  mjData* scratch = nullptr;
  int buffer = -1;
  const bool ok = trapped("renderer_init", [&] {
    mjv_defaultScene(scene);
    mjv_makeScene(m, scene, 4000);
    mjr_defaultContext(gl);
    mjr_makeContext(m, gl, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, gl);
    buffer = gl->currentBuffer;
    scratch = mj_makeData(m);
  });
  scratch_ = scratch;
  if (!ok) throw_mujoco_error("renderer_init");
  if (buffer != mjFB_OFFSCREEN) throw std::runtime_error("no offscreen buffer");
  if (scratch == nullptr) throw std::runtime_error("MuJoCo could not allocate the renderer's data");
  pixels_.assign(3 * static_cast<std::size_t>(width) * static_cast<std::size_t>(height), 0);
  model_ = m;
  simulation_id_ = sim.id();
  width_ = width;
  height_ = height;
}

rust::Vec<std::uint8_t> Renderer::render(const Simulation& sim, rust::Slice<const double> lookat, double distance,
                                         double azimuth, double elevation) {
  if (model_ == nullptr) throw std::logic_error("the renderer is not initialised");
  // The scene and the GL context (meshes, textures) were made for one model.
  if (sim.id() != simulation_id_ || sim.model() != model_)
    throw std::invalid_argument("this renderer was made for another simulation's model");
  if (lookat.size() != 3) throw std::invalid_argument("lookat needs 3 numbers");
  sim.check_usable();
  make_current();
  const mjModel* const m = static_cast<const mjModel*>(sim.model());
  const mjData* const d = static_cast<const mjData*>(sim.data());
  // mjv_updateScene takes a non-const mjData* (MuJoCo 2.2 counts a full scene
  // in d->warning), while the simulation is only lent here (&Simulation in
  // Rust, const here). Rather than writing through a const reference, the
  // state is copied into the renderer's own mjData for the same model and the
  // scene is built from the copy: the simulation is left exactly as it was,
  // Renderer::render keeps its signature, and the copy (a memcpy of the data
  // buffer) costs little next to drawing a frame with llvmpipe.
  mjData* const scratch = static_cast<mjData*>(scratch_);
  mjvScene* const scene = static_cast<mjvScene*>(scene_);
  mjrContext* const gl = static_cast<mjrContext*>(gl_);
  unsigned char* const pixels = pixels_.data();
  const double* const target = lookat.data();
  const mjrRect viewport = {0, 0, width_, height_};
  mjvCamera camera;
  mjvOption option;
  guarded("render", [&] {
    mj_copyData(scratch, m, d);
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FREE;
    for (int i = 0; i < 3; ++i) camera.lookat[i] = target[i];
    camera.distance = distance;
    camera.azimuth = azimuth;
    camera.elevation = elevation;
    mjv_defaultOption(&option);
    mjv_updateScene(m, scratch, &option, nullptr, &camera, mjCAT_ALL, scene);
    mjr_render(viewport, scene, gl);
    mjr_readPixels(pixels, nullptr, viewport, gl);
  });
  rust::Vec<std::uint8_t> rgb;
  rgb.reserve(pixels_.size());
  const std::size_t row_bytes = 3 * static_cast<std::size_t>(width_);
  for (int row = height_ - 1; row >= 0; --row)  // MuJoCo's rows are bottom-up
    for (std::size_t k = 0; k < row_bytes; ++k) rgb.push_back(pixels_[static_cast<std::size_t>(row) * row_bytes + k]);
  return rgb;
}

}  // namespace kumitate
