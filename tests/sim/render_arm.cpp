// iwpgpe_sim_render — not a test: renders the arm in the reaching task's
// start posture with the target p_T marked (red sphere; yellow dot = origin,
// the centre of the torso joints; green dot = the hand), headless through
// EGL + MuJoCo's offscreen buffer, and writes a PNG.
// Usage: iwpgpe_sim_render [out.png]   (default sim/arm_start_posture.png in the cwd)
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>

#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "iwpgpe/tasks/reaching_task.hpp"
#include "mujoco_models.hpp"

namespace {

std::uint32_t crc32(const unsigned char* p, std::size_t n, std::uint32_t c = 0xFFFFFFFFU) {
  for (std::size_t i = 0; i < n; ++i) {
    c ^= p[i];
    for (int k = 0; k < 8; ++k) { c = (c >> 1) ^ (0xEDB88320U & (0U - (c & 1U))); }
  }
  return c;
}
void put32(std::vector<unsigned char>& v, std::uint32_t x) {
  for (int s = 24; s >= 0; s -= 8) { v.push_back(static_cast<unsigned char>(x >> s)); }
}
void chunk(std::vector<unsigned char>& out, const char* type, const std::vector<unsigned char>& data) {
  put32(out, static_cast<std::uint32_t>(data.size()));
  std::vector<unsigned char> td(type, type + 4);
  td.insert(td.end(), data.begin(), data.end());
  out.insert(out.end(), td.begin(), td.end());
  put32(out, crc32(td.data(), td.size()) ^ 0xFFFFFFFFU);
}
// Minimal PNG writer: RGB8, zlib "stored" (uncompressed) deflate blocks.
bool write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgb_bottom_up) {
  std::vector<unsigned char> raw;
  for (int y = h - 1; y >= 0; --y) {
    raw.push_back(0);
    const auto* row = &rgb_bottom_up[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) * 3];
    raw.insert(raw.end(), row, row + static_cast<std::size_t>(w) * 3);
  }
  std::vector<unsigned char> z = {0x78, 0x01};
  std::uint32_t a = 1, b = 0;
  for (unsigned char c : raw) { a = (a + c) % 65521U; b = (b + a) % 65521U; }
  for (std::size_t off = 0; off < raw.size(); off += 65535) {
    const std::size_t n = std::min<std::size_t>(65535, raw.size() - off);
    z.push_back(off + n == raw.size() ? 1 : 0);
    z.push_back(static_cast<unsigned char>(n & 0xFF));
    z.push_back(static_cast<unsigned char>(n >> 8));
    z.push_back(static_cast<unsigned char>(~n & 0xFF));
    z.push_back(static_cast<unsigned char>((~n >> 8) & 0xFF));
    z.insert(z.end(), raw.begin() + static_cast<long>(off), raw.begin() + static_cast<long>(off + n));
  }
  put32(z, (b << 16) | a);
  std::vector<unsigned char> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  std::vector<unsigned char> ihdr;
  put32(ihdr, static_cast<std::uint32_t>(w));
  put32(ihdr, static_cast<std::uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 2, 0, 0, 0});
  chunk(png, "IHDR", ihdr);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", {});
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr) { return false; }
  const bool ok = std::fwrite(png.data(), 1, png.size(), f) == png.size();
  return std::fclose(f) == 0 && ok;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string out = argc > 1 ? argv[1] : "sim/arm_start_posture.png";
  // Headless: Mesa's surfaceless platform (no X, no GPU needed), else the default display.
  EGLDisplay dpy = EGL_NO_DISPLAY;
  const auto get_platform_display =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (get_platform_display != nullptr) {
    dpy = get_platform_display(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  }
  if (dpy == EGL_NO_DISPLAY) { dpy = eglGetDisplay(EGL_DEFAULT_DISPLAY); }
  if (dpy == EGL_NO_DISPLAY || eglInitialize(dpy, nullptr, nullptr) != EGL_TRUE) {
    std::fprintf(stderr, "EGL: no display\n");
    return 1;
  }
  const EGLint cfg_attr[] = {EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8, EGL_DEPTH_SIZE, 24,
                             EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig cfg;
  EGLint ncfg = 0;
  if (eglChooseConfig(dpy, cfg_attr, &cfg, 1, &ncfg) != EGL_TRUE || ncfg < 1 || eglBindAPI(EGL_OPENGL_API) != EGL_TRUE) {
    std::fprintf(stderr, "EGL: no OpenGL config\n");
    return 1;
  }
  EGLContext ctx = eglCreateContext(dpy, cfg, EGL_NO_CONTEXT, nullptr);
  if (ctx == EGL_NO_CONTEXT || eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx) != EGL_TRUE) {
    std::fprintf(stderr, "EGL: no context\n");
    return 1;
  }
  std::string err;
  mjModel* m = iwpgpe::sim::testing::load_mjcf(
      iwpgpe::sim::testing::arm_mjcf(iwpgpe::sim::default_arm_params<double>(), true), err);
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo: %s\n", err.c_str());
    return 1;
  }
  mjData* d = mj_makeData(m);
  const auto q0 = iwpgpe::tasks::ReachingTask<double>::start_posture_rad();
  for (int i = 0; i < 5; ++i) { d->qpos[i] = q0[i]; }
  mj_forward(m, d);

  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  mjv_defaultScene(&scn);
  mjv_defaultCamera(&cam);
  mjv_defaultOption(&opt);
  mjr_defaultContext(&con);
  mjv_makeScene(m, &scn, 1000);
  mjr_makeContext(m, &con, mjFONTSCALE_150);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = mj_name2id(m, mjOBJ_CAMERA, "view");
  opt.sitegroup[0] = 1;
  const mjrRect vp = {0, 0, m->vis.global.offwidth, m->vis.global.offheight};
  mjv_updateScene(m, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
  mjr_render(vp, &scn, &con);
  char label[200];
  const int hand = mj_name2id(m, mjOBJ_SITE, "hand");
  std::snprintf(label, sizeof label, "start posture (rad): %.2f %.2f %.2f %.2f %.2f\nhand (%.2f, %.2f, %.2f) m, target (0.50, 0.70, 0.00) m\nframe: x forward, y up, z right",
                q0[0], q0[1], q0[2], q0[3], q0[4], d->site_xpos[3 * hand], d->site_xpos[3 * hand + 1],
                d->site_xpos[3 * hand + 2]);
  mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, label, nullptr, &con);
  std::vector<unsigned char> rgb(static_cast<std::size_t>(vp.width) * static_cast<std::size_t>(vp.height) * 3);
  mjr_readPixels(rgb.data(), nullptr, vp, &con);
  const bool ok = write_png(out, vp.width, vp.height, rgb);
  std::printf("%s %s (%dx%d)\n", ok ? "wrote" : "FAILED to write", out.c_str(), vp.width, vp.height);
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  mj_deleteData(d);
  mj_deleteModel(m);
  eglDestroyContext(dpy, ctx);
  eglTerminate(dpy);
  return ok ? 0 : 1;
}
