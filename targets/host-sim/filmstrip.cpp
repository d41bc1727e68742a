// iwpgpe-host-sim-filmstrip — renders the reaching trial recorded by
// `iwpgpe-host-sim --task reaching --trace FILE` as a filmstrip: a few frames
// of the sim arm (MuJoCo's offscreen EGL renderer, the model and camera of
// sim/README's picture), the target p_T as a red sphere, the hand's path so
// far in green and the rest of it in grey. One PNG, frames side by side.
//
//   iwpgpe-host-sim-filmstrip TRACE.csv OUT.png [t_s ...]   (default times 0 0.1 0.2 0.4 1)
#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <mujoco/mujoco.h>
#include <zlib.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "iwpgpe/tasks/reaching_task.hpp"
#include "mujoco_models.hpp"  // tests/sim: the MJCF of the sim arm, shared with iwpgpe_sim_render

namespace {

struct Sample {
  double t_s;
  double q[5];
  double hand[3];
};

bool read_trace(const std::string& path, std::vector<Sample>& out, std::string& err) {
  std::ifstream f(path);
  if (!f) { err = "cannot read " + path; return false; }
  std::string line;
  if (!std::getline(f, line) || line.rfind("tick,t_s,q1_rad,q2_rad,q3_rad,q4_rad,q5_rad,hand_x_m,hand_y_m,hand_z_m", 0) != 0) {
    err = path + ": not a reaching --trace file (header)";
    return false;
  }
  while (std::getline(f, line)) {
    std::stringstream ss(line);
    std::string tok;
    std::vector<double> v;
    while (std::getline(ss, tok, ',')) { v.push_back(std::strtod(tok.c_str(), nullptr)); }
    if (v.size() < 10) { err = path + ": short line"; return false; }
    Sample s{v[1], {v[2], v[3], v[4], v[5], v[6]}, {v[7], v[8], v[9]}};
    out.push_back(s);
  }
  if (out.empty()) { err = path + ": no samples"; return false; }
  return true;
}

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
// PNG, RGB8, zlib-compressed; `rgb` top row first.
bool write_png(const std::string& path, int w, int h, const std::vector<unsigned char>& rgb) {
  std::vector<unsigned char> raw;
  const auto row_bytes = static_cast<std::size_t>(w) * 3;
  for (int y = 0; y < h; ++y) {
    raw.push_back(0);
    const auto* row = &rgb[static_cast<std::size_t>(y) * row_bytes];
    raw.insert(raw.end(), row, row + row_bytes);
  }
  uLongf zn = compressBound(static_cast<uLong>(raw.size()));
  std::vector<unsigned char> z(zn);
  if (compress2(z.data(), &zn, raw.data(), static_cast<uLong>(raw.size()), 9) != Z_OK) { return false; }
  z.resize(zn);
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
  if (argc < 3) {
    std::fprintf(stderr, "usage: iwpgpe-host-sim-filmstrip TRACE.csv OUT.png [t_s ...]\n");
    return 2;
  }
  std::vector<Sample> trace;
  std::string err;
  if (!read_trace(argv[1], trace, err)) {
    std::fprintf(stderr, "filmstrip: %s\n", err.c_str());
    return 2;
  }
  std::vector<double> times;
  for (int i = 3; i < argc; ++i) { times.push_back(std::strtod(argv[i], nullptr)); }
  if (times.empty()) { times = {0.0, 0.1, 0.2, 0.4, 1.0}; }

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
  mjModel* m = iwpgpe::sim::testing::load_mjcf(
      iwpgpe::sim::testing::arm_mjcf(iwpgpe::sim::default_arm_params<double>(), true), err);
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo: %s\n", err.c_str());
    return 1;
  }
  m->vis.global.offwidth = 480;
  m->vis.global.offheight = 400;
  mjData* d = mj_makeData(m);
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  mjrContext con;
  mjv_defaultScene(&scn);
  mjv_defaultCamera(&cam);
  mjv_defaultOption(&opt);
  mjr_defaultContext(&con);
  mjv_makeScene(m, &scn, 3000);
  mjr_makeContext(m, &con, mjFONTSCALE_100);
  mjr_setBuffer(mjFB_OFFSCREEN, &con);
  cam.type = mjCAMERA_FIXED;
  cam.fixedcamid = mj_name2id(m, mjOBJ_CAMERA, "view");
  opt.sitegroup[0] = 1;
  const mjrRect vp = {0, 0, m->vis.global.offwidth, m->vis.global.offheight};
  const int fw = vp.width, fh = vp.height, nf = static_cast<int>(times.size());
  const int gap = 4;
  const int W = nf * fw + (nf - 1) * gap;
  std::vector<unsigned char> strip(static_cast<std::size_t>(W) * static_cast<std::size_t>(fh) * 3, 255);
  std::vector<unsigned char> frame(static_cast<std::size_t>(fw) * static_cast<std::size_t>(fh) * 3);
  const auto target = iwpgpe::tasks::ReachingTask<double>::target_m();
  const double dt = trace.size() > 1 ? trace[1].t_s - trace[0].t_s : 0.001;
  for (int k = 0; k < nf; ++k) {
    std::size_t idx = 0;
    while (idx + 1 < trace.size() && trace[idx].t_s + 0.5 * dt < times[static_cast<std::size_t>(k)]) { ++idx; }
    const Sample& s = trace[idx];
    for (int i = 0; i < 5; ++i) { d->qpos[i] = s.q[i]; }
    mj_forward(m, d);
    mjv_updateScene(m, d, &opt, nullptr, &cam, mjCAT_ALL, &scn);
    // hand path: every 5th sample; green up to this frame, grey after it
    for (std::size_t j = 0; j < trace.size() && scn.ngeom < scn.maxgeom; j += 5) {
      const mjtNum size[3] = {0.009, 0.009, 0.009};
      const mjtNum pos[3] = {trace[j].hand[0], trace[j].hand[1], trace[j].hand[2]};
      const float past[4] = {0.1f, 0.75f, 0.2f, 1.0f}, future[4] = {0.55f, 0.55f, 0.55f, 0.35f};
      mjv_initGeom(&scn.geoms[scn.ngeom], mjGEOM_SPHERE, size, pos, nullptr, j <= idx ? past : future);
      ++scn.ngeom;
    }
    mjr_render(vp, &scn, &con);
    const double dist = std::sqrt((s.hand[0] - target[0]) * (s.hand[0] - target[0]) +
                                  (s.hand[1] - target[1]) * (s.hand[1] - target[1]) +
                                  (s.hand[2] - target[2]) * (s.hand[2] - target[2]));
    char label[160];
    std::snprintf(label, sizeof label, "t = %.2f s\nhand %.1f cm from target", s.t_s, 100.0 * dist);
    mjr_overlay(mjFONT_NORMAL, mjGRID_TOPLEFT, vp, label, nullptr, &con);
    mjr_readPixels(frame.data(), nullptr, vp, &con);
    for (int y = 0; y < fh; ++y) {  // bottom-up → top-down, into column k
      const auto* src = &frame[static_cast<std::size_t>(fh - 1 - y) * static_cast<std::size_t>(fw) * 3];
      auto* dst = &strip[(static_cast<std::size_t>(y) * static_cast<std::size_t>(W) +
                          static_cast<std::size_t>(k) * static_cast<std::size_t>(fw + gap)) * 3];
      std::copy(src, src + static_cast<std::size_t>(fw) * 3, dst);
    }
  }
  const bool ok = write_png(argv[2], W, fh, strip);
  std::printf("%s %s (%dx%d, %d frames; final hand distance %.2f cm)\n", ok ? "wrote" : "FAILED to write", argv[2], W, fh,
              nf, 100.0 * std::sqrt((trace.back().hand[0] - target[0]) * (trace.back().hand[0] - target[0]) +
                                    (trace.back().hand[1] - target[1]) * (trace.back().hand[1] - target[1]) +
                                    (trace.back().hand[2] - target[2]) * (trace.back().hand[2] - target[2])));
  mjr_freeContext(&con);
  mjv_freeScene(&scn);
  mj_deleteData(d);
  mj_deleteModel(m);
  eglDestroyContext(dpy, ctx);
  eglTerminate(dpy);
  return ok ? 0 : 1;
}
