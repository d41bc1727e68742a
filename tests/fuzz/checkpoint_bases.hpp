// tests/fuzz/checkpoint_bases.hpp — the learners fuzz_checkpoint_load
// loads into and the deterministic states it saves as base blobs; shared
// with make_seeds.cpp so that the seeds are those very blobs.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace iwpgpe::fuzz::checkpoint_bases {

using PgpeFloat = PgpeLearner<float, 55, 64>;            // the C ABI's reaching learner
using PgpeDouble = PgpeLearner<double, 55, 64>;
using PgpeNoGenerations = PgpeLearner<float, 55, 64, 0>;
using PgpeSmall = PgpeLearner<double, 4, 8, 4>;
using ReinforceFloat = ReinforceLearner<float, 11, 5, 16>;
using ReinforceSmall = ReinforceLearner<double, 2, 2, 4>;

using Bytes = std::vector<std::uint8_t>;

/// A bounded objective: finite for every finite θ (a huge θ only saturates).
template <class V>
typename V::Scalar objective(const V& theta) {
  using S = typename V::Scalar;
  S r = 0;
  for (int i = 0; i < theta.size(); ++i) {
    const S d = theta(i) - static_cast<S>(0.3) * std::sin(static_cast<S>(i));
    S sq = d * d;
    if (!(sq < static_cast<S>(1e6))) { sq = static_cast<S>(1e6); }
    r -= sq;
  }
  return r;
}

template <class L>
Bytes save_of(const L& l) {
  Bytes b(L::kCheckpointBytes);
  std::size_t written = 0;
  if (l.save(b.data(), b.size(), &written) != Status::kOk || written != L::kCheckpointBytes) { b.clear(); }
  return b;
}

// ---- PGPE ------------------------------------------------------------------------

template <typename S, int P, std::size_t C, std::size_t G>
PgpeConfig<S> config_for(const PgpeLearner<S, P, C, G>*, int base) {
  using L = PgpeLearner<S, P, C, G>;
  PgpeConfig<S> c = L::default_config();
  if (base == 1) {
    c.samples_per_update = 4;
    c.reuse_window = static_cast<std::uint32_t>(C < 12U ? C : 12U);
    c.symmetric_sampling = true;
    c.weighting = Weighting::kSelfNormalized;
    c.window = ReuseWindow::kAdaptiveEss;
    c.min_update_ess = 1;
  }
  return c;
}

/// base 0: many updates (ring and generation store full), a draw pending at
/// the save; base 1: symmetric pairs, the first half of a pair recorded (a
/// mirror pending); base 2: configured, nothing else. `seed` varies the state.
template <typename S, int P, std::size_t C, std::size_t G>
void make_state(PgpeLearner<S, P, C, G>& l, int base, std::uint64_t seed) {
  using L = PgpeLearner<S, P, C, G>;
  (void)l.configure(config_for(&l, base), L::Vector::Zero(), seed);
  if (base == 2) { return; }
  const int rollouts = base == 0 ? (seed == 1U ? 90 : 12) : (seed == 1U ? 41 : 9);
  typename L::Vector theta;
  for (int i = 0; i < rollouts; ++i) {
    if (l.update_due()) { (void)l.update(); }
    if (l.draw(theta) != Status::kOk) { return; }
    (void)l.record_return(objective(theta));
  }
  if (base == 0 && !l.update_due()) { (void)l.draw(theta); }  // pending at the save
}

// ---- REINFORCE --------------------------------------------------------------------

template <typename S, int F, int A, std::size_t B>
ReinforceConfig<S> config_for(const ReinforceLearner<S, F, A, B>*, int base) {
  ReinforceConfig<S> c{};
  if (c.samples_per_update > B) { c.samples_per_update = static_cast<std::uint32_t>(B); }
  if (base == 1) {
    c.samples_per_update = 3;
    c.learn_stddev = false;
    c.step_rule = StepRule::kFixed;
    c.baseline = Baseline::kMean;
    c.learning_rate = static_cast<S>(0.01);
  }
  return c;
}

/// One REINFORCE rollout of `ticks` ticks over fixed features; its return.
template <typename S, int F, int A, std::size_t B>
S reinforce_rollout(ReinforceLearner<S, F, A, B>& l, int ticks) {
  using L = ReinforceLearner<S, F, A, B>;
  typename L::Features phi;
  for (int f = 0; f < F; ++f) { phi(f) = std::cos(static_cast<S>(f)); }
  typename L::Action u;
  S r = 0;
  for (int t = 0; t < ticks; ++t) {
    (void)l.act(phi, u);
    for (int a = 0; a < A; ++a) {
      S sq = (u(a) - static_cast<S>(0.2)) * (u(a) - static_cast<S>(0.2));
      if (!(sq < static_cast<S>(1e6))) { sq = static_cast<S>(1e6); }
      r -= sq;
    }
  }
  return r;
}

/// base 0: trained, a rollout open at the save; base 1: other options,
/// trained; base 2: configured only.
template <typename S, int F, int A, std::size_t B>
void make_state(ReinforceLearner<S, F, A, B>& l, int base, std::uint64_t seed) {
  using L = ReinforceLearner<S, F, A, B>;
  (void)l.configure(config_for(&l, base), L::Vector::Zero(), seed);
  if (base == 2) { return; }
  const int rollouts = seed == 1U ? 23 : 4;
  typename L::Vector theta;
  for (int i = 0; i < rollouts; ++i) {
    if (l.update_due()) { (void)l.update(); }
    if (l.draw(theta) != Status::kOk) { return; }
    (void)l.record_return(reinforce_rollout(l, 3));
  }
  if (base == 0 && !l.update_due() && l.draw(theta) == Status::kOk) { (void)reinforce_rollout(l, 2); }
}

// ---- the C ABI ----------------------------------------------------------------------

/// The configuration of a C ABI base: base 1 the paper's learner, else the
/// default; short trials (T = 20) so that a few hundred ticks update.
inline iwpgpe_config abi_config(int task, int base, std::uint64_t seed) {
  iwpgpe_config c;
  if (base == 1) {
    (void)iwpgpe_paper_config(task, &c);
  } else {
    (void)iwpgpe_default_config(task, &c);
  }
  c.rollout_ticks = 20;
  c.homing_min_duration_s = 0.02f;
  c.settle_ticks = 2;
  c.seed = seed;
  return c;
}

/// `ticks` enabled ticks of a perfectly tracking plant (each reading is the
/// last command); the measurements are constants.
inline void abi_run(iwpgpe_context* ctx, const iwpgpe_config& c, int ticks, std::uint32_t& sequence, double& time_s) {
  iwpgpe_input in;
  std::memset(&in, 0, sizeof in);
  for (int j = 0; j < IWPGPE_JOINTS; ++j) { in.position_rad[j] = c.start_posture_rad[j]; }
  in.measurement[0] = 0.3f;
  in.measurement[2] = c.task == IWPGPE_TASK_CART_POLE ? 3.14159265f : 0.1f;
  iwpgpe_output out;
  for (int t = 0; t < ticks; ++t) {
    in.sequence = ++sequence;
    time_s += static_cast<double>(c.period_s);
    in.timestamp_s = time_s;
    in.enable = t == 0 ? 0 : 1;
    iwpgpe_tick(ctx, &in, &out);
    // A perfect tracker: at ψ^des a period later, its velocity reading the
    // backward difference (so position and velocity agree, as a real joint's).
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      in.velocity_rad_s[j] = (out.desired_position_rad[j] - in.position_rad[j]) / c.period_s;
      in.position_rad[j] = out.desired_position_rad[j];
    }
  }
}

/// A context of `task` in `storage` in the state of `base` (0, 1: trained
/// for 1500 ticks, ending mid-trial; 2: fresh). nullptr if init failed.
inline iwpgpe_context* make_abi_state(iwpgpe_storage& storage, int task, int base, std::uint64_t seed) {
  const iwpgpe_config c = abi_config(task, base, seed);
  iwpgpe_context* ctx = nullptr;
  if (iwpgpe_init(&storage, sizeof storage, &c, &ctx) != IWPGPE_OK) { return nullptr; }
  if (base != 2) {
    std::uint32_t sequence = 0;
    double time_s = 0;
    abi_run(ctx, c, seed == 1U ? 1510 : 300, sequence, time_s);
  }
  return ctx;
}

inline Bytes abi_save_of(const iwpgpe_context* ctx, int task) {
  Bytes b(iwpgpe_checkpoint_size(task));
  std::size_t written = 0;
  if (iwpgpe_save(ctx, b.data(), b.size(), &written) != IWPGPE_OK || written != b.size()) { b.clear(); }
  return b;
}

}  // namespace iwpgpe::fuzz::checkpoint_bases
