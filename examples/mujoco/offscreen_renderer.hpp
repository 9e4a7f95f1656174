#pragma once
// Headless pictures of a MuJoCo task: MuJoCo's own renderer (mjr_*) on an OpenGL context that Mesa's EGL gives on
// its surfaceless platform (EGL_MESA_platform_surfaceless). No X server, no display and no GPU are needed: Mesa
// renders in software (llvmpipe) when there is no GPU. EGL rather than OSMesa because Debian's libmujoco loads its
// GL functions from the current context, which EGL provides through libglvnd as any desktop GL does, and because
// the same code uses a GPU when the machine has one. Debian: libegl-dev, libegl-mesa0, libgl1-mesa-dri. The pictures
// go to files or a video through common/frame_sink.hpp.

#include "mujoco_env.hpp"

#include <mapg/core/error.hpp>

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <ios>
#include <string>
#include <vector>

namespace mapg::mujoco {

/// One offscreen OpenGL context and MuJoCo scene for a model: `render(data)` draws the state of `data` with a camera
/// that tracks a body from the side, and returns the picture as RGB rows, top row first.
class OffscreenRenderer {
public:
  /// `model` is copied (its offscreen buffer is sized to the picture). mapg::Error when EGL or the context fails.
  OffscreenRenderer(const Model& model, int width = 640, int height = 480)
      : width_(width), height_(height), pixels_(static_cast<std::size_t>(width) * height * 3) {
    require(width > 0 && height > 0, "mujoco.OffscreenRenderer", "needs a positive size", width * height);
    start_egl();
    model_ = mj_copyModel(nullptr, model.get());
    if (model_ == nullptr) fail("mujoco.OffscreenRenderer", "mj_copyModel failed");
    model_->vis.global.offwidth = width;
    model_->vis.global.offheight = height;
    // A plane of half-size 0 is drawn without end: a runner 200 m down the track still has a floor under it.
    for (int g = 0; g < model_->ngeom; ++g) {
      if (model_->geom_type[g] == mjGEOM_PLANE) model_->geom_size[3 * g] = model_->geom_size[3 * g + 1] = 0;
    }
    mjv_defaultScene(&scene_);
    mjv_defaultCamera(&camera_);
    mjv_defaultOption(&option_);
    mjr_defaultContext(&context_);
    mjv_makeScene(model_, &scene_, 2000);
    mjr_makeContext(model_, &context_, mjFONTSCALE_100);
    mjr_setBuffer(mjFB_OFFSCREEN, &context_);
    if (context_.currentBuffer != mjFB_OFFSCREEN) fail("mujoco.OffscreenRenderer", "no offscreen buffer");
    // A free camera whose point of interest is set to the tracked body at every picture: MuJoCo's own tracking
    // camera follows through a filter, and lags behind a fast runner.
    camera_.type = mjCAMERA_FREE;
    body_ = model_->nbody > 1 ? 1 : 0;  // the torso: the first body after the world
    camera_.azimuth = 90.0;  // from the side: the planar tasks move along x, in the picture's plane
    camera_.elevation = -15.0;
    camera_.distance = 3.0;
  }
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  ~OffscreenRenderer() {
    mjr_freeContext(&context_);
    mjv_freeScene(&scene_);
    if (model_ != nullptr) mj_deleteModel(model_);
    eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
    if (egl_context_ != EGL_NO_CONTEXT) eglDestroyContext(display_, egl_context_);
    if (display_ != EGL_NO_DISPLAY) eglTerminate(display_);
  }

  [[nodiscard]] int width() const noexcept { return width_; }
  [[nodiscard]] int height() const noexcept { return height_; }

  /// The camera tracks body `body` (1: the first body after the world, the torso of every task here) at `distance`.
  void track(int body, double distance) {
    require(body >= 0 && body < model_->nbody, "mujoco.OffscreenRenderer.track", "needs a body of the model", body);
    body_ = body;
    camera_.distance = distance;
  }

  /// Draws `data` (of the model given at construction; its positions are used as they are, after mj_forward or a
  /// step) and `text` in the top left corner; returns width · height · 3 bytes, RGB, top row first.
  const std::vector<unsigned char>& render(const Data& data, const std::string& text = {}) {
    const mjrRect viewport{0, 0, width_, height_};
    for (int i = 0; i < 3; ++i) camera_.lookat[i] = data.get()->xpos[3 * body_ + i];
    mjv_updateScene(model_, const_cast<mjData*>(data.get()), &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
    mjr_render(viewport, &scene_, &context_);
    if (!text.empty()) mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport, text.c_str(), nullptr, &context_);
    rows_.resize(pixels_.size());
    mjr_readPixels(rows_.data(), nullptr, viewport, &context_);
    // OpenGL's first row is the bottom one.
    const std::size_t row = static_cast<std::size_t>(width_) * 3;
    for (int y = 0; y < height_; ++y) {
      std::copy_n(rows_.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(height_ - 1 - y)), row,
                  pixels_.begin() + static_cast<std::ptrdiff_t>(row * static_cast<std::size_t>(y)));
    }
    return pixels_;
  }

private:
  void start_egl() {
    const auto get_display =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    if (get_display == nullptr) fail("mujoco.OffscreenRenderer", "EGL has no eglGetPlatformDisplayEXT");
    display_ = get_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
    EGLint major = 0;
    EGLint minor = 0;
    if (display_ == EGL_NO_DISPLAY || eglInitialize(display_, &major, &minor) != EGL_TRUE) {
      fail("mujoco.OffscreenRenderer", "EGL's surfaceless platform did not start (error 0x", std::hex, eglGetError(),
           "); it needs Mesa's EGL (Debian: libegl-mesa0, libgl1-mesa-dri)");
    }
    const EGLint attributes[] = {EGL_RED_SIZE,   8,  EGL_GREEN_SIZE,      8,  EGL_BLUE_SIZE,      8,
                                 EGL_ALPHA_SIZE, 8,  EGL_DEPTH_SIZE,      24, EGL_STENCIL_SIZE,   8,
                                 EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_NONE};
    EGLConfig config{};
    EGLint configs = 0;
    if (eglChooseConfig(display_, attributes, &config, 1, &configs) != EGL_TRUE || configs < 1) {
      fail("mujoco.OffscreenRenderer", "EGL offers no RGBA8 config with depth and stencil for desktop OpenGL");
    }
    if (eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) fail("mujoco.OffscreenRenderer", "EGL cannot bind desktop OpenGL");
    egl_context_ = eglCreateContext(display_, config, EGL_NO_CONTEXT, nullptr);
    if (egl_context_ == EGL_NO_CONTEXT ||
        eglMakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, egl_context_) != EGL_TRUE) {
      fail("mujoco.OffscreenRenderer", "EGL could not make an OpenGL context current (error 0x", std::hex,
           eglGetError(), ")");
    }
  }

  int width_;
  int height_;
  std::vector<unsigned char> pixels_;
  std::vector<unsigned char> rows_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext egl_context_ = EGL_NO_CONTEXT;
  mjModel* model_ = nullptr;
  int body_ = 0;  ///< the body the camera looks at
  mjvScene scene_{};
  mjvCamera camera_{};
  mjvOption option_{};
  mjrContext context_{};
};

}  // namespace mapg::mujoco
