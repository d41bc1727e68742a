// iwpgpe_mujoco/offscreen_render.hpp — headless rendering of a MuJoCo
// model: an EGL OpenGL context (Mesa's surfaceless platform, so no X server
// or GPU is needed; else the default display), MuJoCo's offscreen buffer at
// the model's vis.global.offwidth × offheight, its fixed camera "view" and
// site group 0 shown; and a PNG writer. Host tooling (iwpgpe::mujoco_render,
// built only when MuJoCo, EGL, OpenGL and zlib are found), used by
// iwpgpe-host-sim-filmstrip and iwpgpe_sim_render (the README picture).
// Allocates (MuJoCo's scene and context, std::vector pixels); failures are
// reported as false plus an error text, nothing throws.
#pragma once

#include <mujoco/mujoco.h>

#include <string>
#include <vector>

namespace iwpgpe::sim::mujoco {

class OffscreenRenderer {
 public:
  OffscreenRenderer() = default;
  OffscreenRenderer(const OffscreenRenderer&) = delete;
  OffscreenRenderer& operator=(const OffscreenRenderer&) = delete;
  /// Frees the MuJoCo render context and scene, then the EGL context and
  /// display (the model and its data stay the caller's).
  ~OffscreenRenderer();

  /// Makes the EGL context current and MuJoCo's scene (room for
  /// `max_geoms` geoms) and offscreen render context for `m`, camera "view".
  /// False (error filled, nothing left open) when EGL has no display, no
  /// OpenGL config or no context. Call once; `m` must outlive the renderer.
  bool open(const mjModel* m, int max_geoms, mjtFontScale font_scale, std::string& error);

  /// The offscreen viewport (the model's offwidth × offheight), px.
  mjrRect viewport() const noexcept { return viewport_; }
  /// The scene, for geoms added between update_scene() and render().
  mjvScene& scene() noexcept { return scene_; }

  /// Scene of `d` from the camera (after mj_forward), then render() draws it.
  void update_scene(const mjModel* m, mjData* d);
  void render();
  /// Text in the top-left corner of the last render().
  void overlay(const char* text);
  /// The rendered frame, RGB8, bottom row first (OpenGL's order);
  /// `rgb` is resized to width × height × 3.
  void read_pixels(std::vector<unsigned char>& rgb);

 private:
  void* display_ = nullptr;  // EGLDisplay
  void* context_ = nullptr;  // EGLContext
  bool scene_made_ = false;
  mjvScene scene_{};
  mjvCamera camera_{};
  mjvOption option_{};
  mjrContext render_context_{};
  mjrRect viewport_{0, 0, 0, 0};
};

/// Writes an RGB8 image (`rgb_top_down`: top row first, width × height × 3
/// bytes) as a zlib-compressed PNG. False when compression or the file
/// write fails.
bool write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb_top_down);

/// Flips an RGB8 image between bottom-row-first and top-row-first.
std::vector<unsigned char> flip_rows(int width, int height, const std::vector<unsigned char>& rgb);

}  // namespace iwpgpe::sim::mujoco
