// iwpgpe-host-sim-filmstrip — renders the reaching trial recorded by
// `iwpgpe-host-sim --task reaching --trace FILE` as a filmstrip: a few frames
// of the sim arm (MuJoCo's offscreen EGL renderer, the model and camera of
// sim/README's picture), the target p_T as a red sphere, the hand's path so
// far in green and the rest of it in grey. One PNG, frames side by side.
//
//   iwpgpe-host-sim-filmstrip TRACE.csv OUT.png [t_s ...]   (default times 0 0.1 0.2 0.4 1)
#include <mujoco/mujoco.h>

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
#include "iwpgpe_mujoco/mujoco_models.hpp"
#include "iwpgpe_mujoco/offscreen_render.hpp"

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

// Renders the frames at `times` (s) side by side into `out_png`; 0 done,
// 1 no EGL context or the PNG not written.
int render_strip(const mjModel* m, mjData* d, const std::vector<Sample>& trace, const std::vector<double>& times,
                 const char* out_png) {
  namespace mj = iwpgpe::sim::mujoco;
  mj::OffscreenRenderer renderer;
  std::string err;
  if (!renderer.open(m, 3000, mjFONTSCALE_100, err)) {
    std::fprintf(stderr, "%s\n", err.c_str());
    return 1;
  }
  const mjrRect vp = renderer.viewport();
  const int fw = vp.width, fh = vp.height, nf = static_cast<int>(times.size());
  const int gap = 4;
  const int W = nf * fw + (nf - 1) * gap;
  std::vector<unsigned char> strip(static_cast<std::size_t>(W) * static_cast<std::size_t>(fh) * 3, 255);
  std::vector<unsigned char> frame;
  const auto target = iwpgpe::tasks::ReachingTask<double>::target_m();
  const double dt = trace.size() > 1 ? trace[1].t_s - trace[0].t_s : 0.001;
  for (int k = 0; k < nf; ++k) {
    std::size_t idx = 0;
    while (idx + 1 < trace.size() && trace[idx].t_s + 0.5 * dt < times[static_cast<std::size_t>(k)]) { ++idx; }
    const Sample& s = trace[idx];
    for (int i = 0; i < 5; ++i) { d->qpos[i] = s.q[i]; }
    mj_forward(m, d);
    renderer.update_scene(m, d);
    // hand path: every 5th sample; green up to this frame, grey after it
    mjvScene& scn = renderer.scene();
    for (std::size_t j = 0; j < trace.size() && scn.ngeom < scn.maxgeom; j += 5) {
      const mjtNum size[3] = {0.009, 0.009, 0.009};
      const mjtNum pos[3] = {trace[j].hand[0], trace[j].hand[1], trace[j].hand[2]};
      const float past[4] = {0.1f, 0.75f, 0.2f, 1.0f}, future[4] = {0.55f, 0.55f, 0.55f, 0.35f};
      mjv_initGeom(&scn.geoms[scn.ngeom], mjGEOM_SPHERE, size, pos, nullptr, j <= idx ? past : future);
      ++scn.ngeom;
    }
    renderer.render();
    const double dist = std::sqrt((s.hand[0] - target[0]) * (s.hand[0] - target[0]) +
                                  (s.hand[1] - target[1]) * (s.hand[1] - target[1]) +
                                  (s.hand[2] - target[2]) * (s.hand[2] - target[2]));
    char label[160];
    std::snprintf(label, sizeof label, "t = %.2f s\nhand %.1f cm from target", s.t_s, 100.0 * dist);
    renderer.overlay(label);
    renderer.read_pixels(frame);
    for (int y = 0; y < fh; ++y) {  // bottom-up → top-down, into column k
      const auto* src = &frame[static_cast<std::size_t>(fh - 1 - y) * static_cast<std::size_t>(fw) * 3];
      auto* dst = &strip[(static_cast<std::size_t>(y) * static_cast<std::size_t>(W) +
                          static_cast<std::size_t>(k) * static_cast<std::size_t>(fw + gap)) * 3];
      std::copy(src, src + static_cast<std::size_t>(fw) * 3, dst);
    }
  }
  const bool ok = mj::write_png(out_png, W, fh, strip);
  std::printf("%s %s (%dx%d, %d frames; final hand distance %.2f cm)\n", ok ? "wrote" : "FAILED to write", out_png, W, fh,
              nf, 100.0 * std::sqrt((trace.back().hand[0] - target[0]) * (trace.back().hand[0] - target[0]) +
                                    (trace.back().hand[1] - target[1]) * (trace.back().hand[1] - target[1]) +
                                    (trace.back().hand[2] - target[2]) * (trace.back().hand[2] - target[2])));
  return ok ? 0 : 1;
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

  namespace mj = iwpgpe::sim::mujoco;
  mjModel* m = mj::load_mjcf(mj::arm_mjcf(iwpgpe::sim::default_arm_params<double>(), true), err);
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo: %s\n", err.c_str());
    return 1;
  }
  m->vis.global.offwidth = 480;
  m->vis.global.offheight = 400;
  mjData* d = mj_makeData(m);
  const int status = render_strip(m, d, trace, times, argv[2]);
  mj_deleteData(d);
  mj_deleteModel(m);
  return status;
}
