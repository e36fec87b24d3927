#include "mujoco_bridge.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <cmath>
#include <vector>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>

namespace kumitate {

namespace {

// MuJoCo's default error handler calls exit(): ours throws instead, and every
// entry point below catches, so an error becomes a returned message.
void throw_mujoco_error(const char* message) { throw std::runtime_error(message); }

// MuJoCo's default warning handler appends to MUJOCO_LOG.TXT in the current
// folder; the warnings that matter are counted in mjData.warning and read by
// Simulation::instabilities.
void ignore_mujoco_warning(const char*) {}

struct ModelDeleter {
  void operator()(mjModel* m) const { mj_deleteModel(m); }
};
struct DataDeleter {
  void operator()(mjData* d) const { mj_deleteData(d); }
};
struct VfsDeleter {
  void operator()(mjVFS* v) const {
    mj_deleteVFS(v);
    delete v;
  }
};

}  // namespace

rust::String mujoco_version() {
  const int v = mj_version();
  return std::to_string(v / 100) + "." + std::to_string((v / 10) % 10) + "." +
         std::to_string(v % 10);
}

rust::String egl_offscreen_probe(rust::String& vendor) {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(
      eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) return "eglGetPlatformDisplayEXT is not available";
  EGLDisplay display =
      get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return "no surfaceless EGL display (is libegl-mesa0 installed?)";
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) return "eglInitialize failed";
  const char* v = eglQueryString(display, EGL_VENDOR);
  vendor = std::string(v ? v : "") + " EGL " + std::to_string(major) + "." + std::to_string(minor);
  std::string failure;
  const EGLint config_attributes[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                                      EGL_DEPTH_SIZE, 24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT,
                                      EGL_SURFACE_TYPE, EGL_PBUFFER_BIT,
                                      EGL_NONE};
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
  return failure;
}

rust::String mujoco_body_poses(rust::Str model_text, rust::Str file_name, rust::Slice<const rust::String> joints,
                               rust::Slice<const double> qpos, rust::Slice<const rust::String> bodies,
                               rust::Vec<double>& out) {
  if (joints.size() != qpos.size()) return "joint names and values differ in length";
  mju_user_error = throw_mujoco_error;
  mju_user_warning = ignore_mujoco_warning;
  try {
    // mjVFS is about 2 MB: on the heap.
    std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
    mj_defaultVFS(vfs.get());
    const std::string name(file_name.data(), file_name.size());
    if (mj_makeEmptyFileVFS(vfs.get(), name.c_str(), static_cast<int>(model_text.size())) != 0)
      return "cannot create the in-memory file";
    const int index = mj_findFileVFS(vfs.get(), name.c_str());
    if (index < 0) return "the in-memory file was not created";
    std::memcpy(vfs->filedata[index], model_text.data(), model_text.size());
    char error[1000] = "";
    std::unique_ptr<mjModel, ModelDeleter> model(mj_loadXML(name.c_str(), vfs.get(), error, sizeof(error)));
    if (!model) return std::string("MuJoCo could not load the model: ") + error;
    std::unique_ptr<mjData, DataDeleter> data(mj_makeData(model.get()));
    for (size_t k = 0; k < joints.size(); ++k) {
      const std::string joint(joints[k].data(), joints[k].size());
      const int id = mj_name2id(model.get(), mjOBJ_JOINT, joint.c_str());
      if (id < 0) return "MuJoCo's model has no joint " + joint;
      data->qpos[model->jnt_qposadr[id]] = qpos[k];
    }
    mj_kinematics(model.get(), data.get());
    for (const auto& b : bodies) {
      const std::string body(b.data(), b.size());
      const int id = mj_name2id(model.get(), mjOBJ_BODY, body.c_str());
      if (id < 0) return "MuJoCo's model has no body " + body;
      for (int i = 0; i < 3; ++i) out.push_back(data->xpos[3 * id + i]);
      for (int i = 0; i < 4; ++i) out.push_back(data->xquat[4 * id + i]);
    }
    return "";
  } catch (const std::exception& e) {
    return std::string("MuJoCo error: ") + e.what();
  }
}

Simulation::Simulation(void* model, void* data) : model_(model), data_(data) {}

Simulation::~Simulation() {
  mj_deleteData(static_cast<mjData*>(data_));
  mj_deleteModel(static_cast<mjModel*>(model_));
}

double Simulation::time() const { return static_cast<mjData*>(data_)->time; }

size_t Simulation::actuator_count() const { return static_cast<size_t>(static_cast<mjModel*>(model_)->nu); }

rust::String Simulation::compensate(rust::Slice<const rust::String> joints) {
  const mjModel* m = static_cast<mjModel*>(model_);
  compensated_dofs_.clear();
  for (const auto& j : joints) {
    const std::string name(j.data(), j.size());
    const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (id < 0) return "no joint " + name;
    compensated_dofs_.push_back(m->jnt_dofadr[id]);
  }
  return "";
}

rust::String Simulation::step(rust::Slice<const double> ctrl, size_t steps, bool gravity_compensation) {
  mjModel* m = static_cast<mjModel*>(model_);
  mjData* d = static_cast<mjData*>(data_);
  if (ctrl.size() != static_cast<size_t>(m->nu)) return "wrong number of controls";
  mju_user_error = throw_mujoco_error;
  mju_user_warning = ignore_mujoco_warning;
  try {
    for (int i = 0; i < m->nu; ++i) d->ctrl[i] = ctrl[i];
    for (size_t k = 0; k < steps; ++k) {
      // The bias forces of the state the last step started from: one step
      // (2 ms) old, which costs no extra mj_forward.
      if (gravity_compensation)
        for (int dof : compensated_dofs_) d->qfrc_applied[dof] = d->qfrc_bias[dof];
      mj_step(m, d);
    }
    for (int i = 0; i < m->nq; ++i)
      if (!std::isfinite(d->qpos[i])) return "the simulation diverged (non-finite state)";
  } catch (const std::exception& e) {
    return std::string("MuJoCo error: ") + e.what();
  }
  return "";
}

int Simulation::instabilities() const {
  const mjData* d = static_cast<mjData*>(data_);
  return d->warning[mjWARN_BADQACC].number + d->warning[mjWARN_BADQVEL].number + d->warning[mjWARN_BADQPOS].number +
         d->warning[mjWARN_CONTACTFULL].number + d->warning[mjWARN_CNSTRFULL].number;
}

rust::String Simulation::joint_positions(rust::Slice<const rust::String> joints, rust::Vec<double>& out) const {
  const mjModel* m = static_cast<mjModel*>(model_);
  const mjData* d = static_cast<mjData*>(data_);
  for (const auto& j : joints) {
    const std::string name(j.data(), j.size());
    const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (id < 0) return "no joint " + name;
    out.push_back(d->qpos[m->jnt_qposadr[id]]);
  }
  return "";
}

rust::String Simulation::set_joint_positions(rust::Slice<const rust::String> joints, rust::Slice<const double> values) {
  mjModel* m = static_cast<mjModel*>(model_);
  mjData* d = static_cast<mjData*>(data_);
  if (joints.size() != values.size()) return "names and values differ in length";
  for (size_t k = 0; k < joints.size(); ++k) {
    const std::string name(joints[k].data(), joints[k].size());
    const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
    if (id < 0) return "no joint " + name;
    d->qpos[m->jnt_qposadr[id]] = values[k];
  }
  mj_forward(m, d);
  return "";
}

rust::String Simulation::body_pose(rust::Str body, rust::Vec<double>& out) const {
  const mjModel* m = static_cast<mjModel*>(model_);
  const mjData* d = static_cast<mjData*>(data_);
  const std::string name(body.data(), body.size());
  const int id = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (id < 0) return "no body " + name;
  for (int i = 0; i < 3; ++i) out.push_back(d->xpos[3 * id + i]);
  for (int i = 0; i < 4; ++i) out.push_back(d->xquat[4 * id + i]);
  return "";
}

rust::String Simulation::body_contacts(rust::Str body, rust::Vec<rust::String>& out) const {
  const mjModel* m = static_cast<mjModel*>(model_);
  mjData* d = static_cast<mjData*>(data_);
  const std::string name(body.data(), body.size());
  const int id = mj_name2id(m, mjOBJ_BODY, name.c_str());
  if (id < 0) return "no body " + name;
  std::map<std::string, double> force;
  for (int c = 0; c < d->ncon; ++c) {
    const mjContact& contact = d->contact[c];
    const int b1 = m->geom_bodyid[contact.geom1];
    const int b2 = m->geom_bodyid[contact.geom2];
    if (b1 != id && b2 != id) continue;
    const int other = b1 == id ? b2 : b1;
    const char* other_name = mj_id2name(m, mjOBJ_BODY, other);
    mjtNum wrench[6];
    mj_contactForce(m, d, c, wrench);
    force[other_name ? other_name : "world"] += wrench[0];
  }
  for (const auto& [other, f] : force) out.push_back(other + "=" + std::to_string(f));
  return "";
}

std::unique_ptr<Simulation> simulation_new(rust::Str mjcf, rust::String& error) {
  mju_user_error = throw_mujoco_error;
  mju_user_warning = ignore_mujoco_warning;
  try {
    std::unique_ptr<mjVFS, VfsDeleter> vfs(new mjVFS);
    mj_defaultVFS(vfs.get());
    const char* name = "scene.xml";
    if (mj_makeEmptyFileVFS(vfs.get(), name, static_cast<int>(mjcf.size())) != 0) {
      error = "cannot create the in-memory file";
      return nullptr;
    }
    const int index = mj_findFileVFS(vfs.get(), name);
    std::memcpy(vfs->filedata[index], mjcf.data(), mjcf.size());
    char message[1000] = "";
    mjModel* model = mj_loadXML(name, vfs.get(), message, sizeof(message));
    if (!model) {
      error = std::string("MuJoCo could not load the model: ") + message;
      return nullptr;
    }
    mjData* data = mj_makeData(model);
    mj_forward(model, data);
    return std::make_unique<Simulation>(model, data);
  } catch (const std::exception& e) {
    error = std::string("MuJoCo error: ") + e.what();
    return nullptr;
  }
}

std::unique_ptr<Renderer> renderer_new() { return std::make_unique<Renderer>(); }

Renderer::Renderer() {}

Renderer::~Renderer() {
  if (gl_) {
    mjr_freeContext(static_cast<mjrContext*>(gl_));
    delete static_cast<mjrContext*>(gl_);
  }
  if (scene_) {
    mjv_freeScene(static_cast<mjvScene*>(scene_));
    delete static_cast<mjvScene*>(scene_);
  }
  if (display_) {
    EGLDisplay display = static_cast<EGLDisplay>(display_);
    eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (context_) eglDestroyContext(display, static_cast<EGLContext>(context_));
  }
}

rust::String Renderer::init(const Simulation& sim, int width, int height) {
  auto get_platform_display = reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display == nullptr) return "eglGetPlatformDisplayEXT is not available";
  EGLDisplay display = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  if (display == EGL_NO_DISPLAY) return "no surfaceless EGL display";
  EGLint major = 0, minor = 0;
  if (eglInitialize(display, &major, &minor) != EGL_TRUE) return "eglInitialize failed";
  display_ = display;
  const EGLint attributes[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24,
                               EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
  EGLConfig config;
  EGLint count = 0;
  if (eglChooseConfig(display, attributes, &config, 1, &count) != EGL_TRUE || count < 1) return "no EGL config";
  if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) return "eglBindAPI failed";
  EGLContext context = eglCreateContext(display, config, EGL_NO_CONTEXT, nullptr);
  if (context == EGL_NO_CONTEXT) return "eglCreateContext failed";
  context_ = context;
  if (eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context) != EGL_TRUE) return "eglMakeCurrent failed";
  mju_user_error = throw_mujoco_error;
  mju_user_warning = ignore_mujoco_warning;
  try {
    const mjModel* m = static_cast<const mjModel*>(sim.model());
    if (width > m->vis.global.offwidth || height > m->vis.global.offheight) return "frame larger than the model's offscreen buffer";
    auto* scene = new mjvScene;
    mjv_defaultScene(scene);
    mjv_makeScene(m, scene, 4000);
    scene_ = scene;
    auto* gl = new mjrContext;
    mjr_defaultContext(gl);
    mjr_makeContext(m, gl, mjFONTSCALE_100);
    gl_ = gl;
    mjr_setBuffer(mjFB_OFFSCREEN, gl);
    if (gl->currentBuffer != mjFB_OFFSCREEN) return "no offscreen buffer";
  } catch (const std::exception& e) {
    return std::string("MuJoCo error: ") + e.what();
  }
  width_ = width;
  height_ = height;
  return "";
}

rust::String Renderer::render(const Simulation& sim, rust::Slice<const double> lookat, double distance, double azimuth,
                              double elevation, rust::Vec<uint8_t>& rgb) {
  if (!gl_) return "the renderer is not initialised";
  if (lookat.size() != 3) return "lookat needs 3 numbers";
  try {
    const mjModel* m = static_cast<const mjModel*>(sim.model());
    mjData* d = static_cast<mjData*>(sim.data());
    mjvCamera camera;
    mjv_defaultCamera(&camera);
    camera.type = mjCAMERA_FREE;
    for (int i = 0; i < 3; ++i) camera.lookat[i] = lookat[i];
    camera.distance = distance;
    camera.azimuth = azimuth;
    camera.elevation = elevation;
    mjvOption option;
    mjv_defaultOption(&option);
    mjv_updateScene(m, d, &option, nullptr, &camera, mjCAT_ALL, static_cast<mjvScene*>(scene_));
    mjrRect viewport = {0, 0, width_, height_};
    mjr_render(viewport, static_cast<mjvScene*>(scene_), static_cast<mjrContext*>(gl_));
    std::vector<unsigned char> pixels(static_cast<size_t>(3 * width_ * height_));
    mjr_readPixels(pixels.data(), nullptr, viewport, static_cast<mjrContext*>(gl_));
    rgb.reserve(pixels.size());
    for (int row = height_ - 1; row >= 0; --row)  // MuJoCo's rows are bottom-up
      for (int k = 0; k < 3 * width_; ++k) rgb.push_back(pixels[static_cast<size_t>(row * 3 * width_ + k)]);
  } catch (const std::exception& e) {
    return std::string("MuJoCo error: ") + e.what();
  }
  return "";
}

}  // namespace kumitate
