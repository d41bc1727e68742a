// iwpgpe_mujoco/mujoco_models.hpp — MJCF models generated from sim/'s
// parameter sets, loaded into MuJoCo from memory (2.2.2 needs a VFS for
// that). Host tooling (iwpgpe::mujoco_models, built only when MuJoCo is found),
// used by the MuJoCo cross-checks in tests/sim and by the renderers; the
// plants of iwpgpe::sim never see MuJoCo. Not under sim/'s embedded rules:
// it allocates (std::string, MuJoCo's own model and VFS) and MuJoCo aborts
// the process on an error (load_mjcf installs that handler).
#pragma once

#include <mujoco/mujoco.h>

#include <string>

#include "iwpgpe_sim/arm_params.hpp"
#include "iwpgpe/tasks/cart_pole_params.hpp"

namespace iwpgpe::sim::mujoco {

/// MJCF of the arm: same bodies, joints, inertias, armature and damping as
/// `p`; RK4 at 1 ms; gravity −y; no contacts, no joint limits (limits are
/// sim/'s own post-step logic). Capsule geoms are visual only (no mass).
/// `with_target` adds a red sphere at the reaching target p_T.
std::string arm_mjcf(const ArmParams<double>& p, bool with_target = false);

/// MJCF of the cart-pole: slide joint (x) + hinge (about +y, 0 = upright)
/// with the rod's inertia; the −kż part of the drive is slider damping
/// (b + k), the kαω part is applied by the caller as qfrc_applied[0].
std::string cart_pole_mjcf(const tasks::CartPoleParams<double>& p);

/// Loads MJCF text through an in-memory VFS. Installs a warning/error
/// handler first so MuJoCo writes no MUJOCO_LOG.TXT. Returns nullptr and
/// fills `error` on failure.
mjModel* load_mjcf(const std::string& xml, std::string& error);

/// Number of MuJoCo warnings seen since the handler was installed.
int mujoco_warning_count();

}  // namespace iwpgpe::sim::mujoco
