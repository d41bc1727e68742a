// iwpgpe_sim_render — not a test: renders the arm in the reaching task's
// start posture with the target p_T marked (red sphere; yellow dot = origin,
// the centre of the torso joints; green dot = the hand), headless through
// EGL + MuJoCo's offscreen buffer (iwpgpe_mujoco/offscreen_render.hpp),
// and writes a PNG.
// Usage: iwpgpe_sim_render [out.png]   (default sim/arm_start_posture.png in the cwd)
#include <mujoco/mujoco.h>

#include <cstdio>
#include <string>
#include <vector>

#include "iwpgpe/tasks/reaching_task.hpp"
#include "iwpgpe_mujoco/mujoco_models.hpp"
#include "iwpgpe_mujoco/offscreen_render.hpp"

int main(int argc, char** argv) {
  namespace mj = iwpgpe::sim::mujoco;
  const std::string out = argc > 1 ? argv[1] : "sim/arm_start_posture.png";
  std::string err;
  mjModel* m = mj::load_mjcf(mj::arm_mjcf(iwpgpe::sim::default_arm_params<double>(), true), err);
  if (m == nullptr) {
    std::fprintf(stderr, "MuJoCo: %s\n", err.c_str());
    return 1;
  }
  mjData* d = mj_makeData(m);
  bool ok = false;
  {
    mj::OffscreenRenderer renderer;
    if (!renderer.open(m, 1000, mjFONTSCALE_150, err)) {
      std::fprintf(stderr, "%s\n", err.c_str());
      mj_deleteData(d);
      mj_deleteModel(m);
      return 1;
    }
    const auto q0 = iwpgpe::tasks::ReachingTask<double>::start_posture_rad();
    for (int i = 0; i < 5; ++i) { d->qpos[i] = q0[i]; }
    mj_forward(m, d);
    renderer.update_scene(m, d);
    renderer.render();
    char label[200];
    const int hand = mj_name2id(m, mjOBJ_SITE, "hand");
    std::snprintf(label, sizeof label, "start posture (rad): %.2f %.2f %.2f %.2f %.2f\nhand (%.2f, %.2f, %.2f) m, target (0.50, 0.70, 0.00) m\nframe: x forward, y up, z right",
                  q0[0], q0[1], q0[2], q0[3], q0[4], d->site_xpos[3 * hand], d->site_xpos[3 * hand + 1],
                  d->site_xpos[3 * hand + 2]);
    renderer.overlay(label);
    std::vector<unsigned char> rgb;
    renderer.read_pixels(rgb);
    const mjrRect vp = renderer.viewport();
    ok = mj::write_png(out, vp.width, vp.height, mj::flip_rows(vp.width, vp.height, rgb));
    std::printf("%s %s (%dx%d)\n", ok ? "wrote" : "FAILED to write", out.c_str(), vp.width, vp.height);
  }
  mj_deleteData(d);
  mj_deleteModel(m);
  return ok ? 0 : 1;
}
