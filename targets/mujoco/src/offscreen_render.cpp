#include "iwpgpe_mujoco/offscreen_render.hpp"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <zlib.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>

namespace iwpgpe::sim::mujoco {

OffscreenRenderer::~OffscreenRenderer() {
  if (scene_made_) {
    mjr_freeContext(&render_context_);
    mjv_freeScene(&scene_);
  }
  if (context_ != nullptr) { eglDestroyContext(static_cast<EGLDisplay>(display_), static_cast<EGLContext>(context_)); }
  if (display_ != nullptr) { eglTerminate(static_cast<EGLDisplay>(display_)); }
}

bool OffscreenRenderer::open(const mjModel* m, int max_geoms, mjtFontScale font_scale, std::string& error) {
  EGLDisplay dpy = EGL_NO_DISPLAY;
  const auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display != nullptr) {
    dpy = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  }
  if (dpy == EGL_NO_DISPLAY) { dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY); }
  if (dpy == EGL_NO_DISPLAY || eglInitialize(dpy, nullptr, nullptr) != EGL_TRUE) {
    error = "EGL: no display";
    return false;
  }
  display_ = dpy;
  const EGLint cfg_attr[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24,
                             EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg;
  EGLint ncfg = 0;
  if (eglChooseConfig(dpy, cfg_attr, &cfg, 1, &ncfg) != EGL_TRUE || ncfg < 1 || eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    error = "EGL: no OpenGL config";
    return false;
  }
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT) {
    error = "EGL: no context";
    return false;
  }
  context_ = ctx;
  if (eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx) != EGL_TRUE) {
    error = "EGL: no context";
    return false;
  }
  mjv_defaultScene(&scene_);
  mjv_defaultCamera(&camera_);
  mjv_defaultOption(&option_);
  mjr_defaultContext(&render_context_);
  mjv_makeScene(m, &scene_, max_geoms);
  mjr_makeContext(m, &render_context_, font_scale);
  scene_made_ = true;
  mjr_setBuffer(mjFB_OFFSCREEN, &render_context_);
  camera_.type = mjCAMERA_FIXED;
  camera_.fixedcamid = mj_name2id(m, mjOBJ_CAMERA, "view");
  option_.sitegroup[0] = 1;
  viewport_ = {0, 0, m->vis.global.offwidth, m->vis.global.offheight};
  return true;
}

void OffscreenRenderer::update_scene(const mjModel* m, mjData* d) {
  mjv_updateScene(m, d, &option_, nullptr, &camera_, mjCAT_ALL, &scene_);
}

void OffscreenRenderer::render() { mjr_render(viewport_, &scene_, &render_context_); }

void OffscreenRenderer::overlay(const char* text) {
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, viewport_, text, nullptr, &render_context_);
}

void OffscreenRenderer::read_pixels(std::vector<unsigned char>& rgb) {
  rgb.resize(static_cast<std::size_t>(viewport_.width) * static_cast<std::size_t>(viewport_.height) * 3);
  mjr_readPixels(rgb.data(), nullptr, viewport_, &render_context_);
}

std::vector<unsigned char> flip_rows(int width, int height, const std::vector<unsigned char>& rgb) {
  const auto row_bytes = static_cast<std::size_t>(width) * 3;
  std::vector<unsigned char> out(rgb.size());
  for (int y = 0; y < height; ++y) {
    const auto* src = &rgb[static_cast<std::size_t>(height - 1 - y) * row_bytes];
    std::copy(src, src + row_bytes, &out[static_cast<std::size_t>(y) * row_bytes]);
  }
  return out;
}

namespace {

void put32(std::vector<unsigned char>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) { v.push_back(static_cast<unsigned char>(x >> s)); }
}
void chunk(std::vector<unsigned char>& out, const char* type, const std::vector<unsigned char>& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  std::vector<unsigned char> td(type, type + 4);
  td.insert(td.end(), data.begin(), data.end());
  out.insert(out.end(), td.begin(), td.end());
  put32(out, static_cast<std::uint32_t>(crc32(0L, td.data(), static_cast<uInt>(td.size()))));
}

}  // namespace

bool write_png(const std::string& path, int width, int height, const std::vector<unsigned char>& rgb_top_down) {
  std::vector<unsigned char> raw;
  const auto row_bytes = static_cast<std::size_t>(width) * 3;
  for (int y = 0; y < height; ++y) {
    raw.push_back(0);  // filter: none
    const auto* row = &rgb_top_down[static_cast<std::size_t>(y) * row_bytes];
    raw.insert(raw.end(), row, row + row_bytes);
  }
  uLongf zn = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> z(zn);
  if (compress2(z.data(), &zn, raw.data(), static_cast<uLong>(raw.size()), 9) != Z_OK) { return false; }
  z.resize(zn);
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<unsigned char> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(width));
  put32(ihdr, static_cast<std::uint32_t>(height));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});  // 8 bits, RGB, deflate, no filter, no interlace
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", {});
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) { return false; }
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace iwpgpe::sim::mujoco
