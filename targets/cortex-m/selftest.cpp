// selftest.cpp — the core's property checks as a heap-free program (the
// on-target runner: Catch2 needs a heap). Each case prints "ok" or "FAIL"
// with its name; the last line is "selftest: N passed, M failed" and the
// exit status is 0 iff none failed. The same file builds for the host.
// The checks mirror tests/core, tests/control and tests/port (fewer samples).
#include <cmath>
#include <cstdint>

#include "fw_port.h"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/diagonal_gaussian.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/ring_buffer.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/port/ram_flash.hpp"
#include "iwpgpe/port/two_slot_store.hpp"

namespace {

using iwpgpe::Status;
int g_passed = 0;
int g_failed = 0;

void report(const char* name, bool ok) {
  fw_puts(ok ? "ok   " : "FAIL ");
  fw_puts(name);
  fw_puts("\n");
  ++(ok ? g_passed : g_failed);
}

// tests/core/test_rng.cpp: pcg-c-basic's pcg32-demo, seed 42, stream 54.
bool rng_reference_sequence() {
  iwpgpe::Pcg32 rng(42U, 54U);
  const std::uint32_t expected[] = {0xa15c02b7U, 0x7b47f409U, 0xba1d3330U, 0x83d2f293U, 0xbfa4784bU, 0xcbed606eU};
  bool ok = true;
  for (std::uint32_t value : expected) { ok = ok && rng.next_u32() == value; }
  return ok;
}

// Normal deviates: finite, mean and variance within 5 standard errors.
bool normal_moments() {
  iwpgpe::NormalSampler<float> normal(iwpgpe::Pcg32(7U));
  const int n = 4000;
  double sum = 0, sum2 = 0;
  bool finite = true;
  for (int i = 0; i < n; ++i) {
    const double z = static_cast<double>(normal.next());
    finite = finite && std::isfinite(z);
    sum += z;
    sum2 += z * z;
  }
  const double mean = sum / n, var = sum2 / n - mean * mean;
  return finite && std::fabs(mean) < 5.0 / std::sqrt(double(n)) && std::fabs(var - 1.0) < 5.0 * std::sqrt(2.0 / n);
}

// log p(θ|ρ) against the closed form Σ −½((θ−η)/τ)² − log τ − ½ log 2π, in double.
bool gaussian_log_density() {
  iwpgpe::DiagonalGaussian<float, 4> g;
  g.mean << 0.5f, -1.0f, 2.0f, 0.0f;
  g.stddev << 0.1f, 1.0f, 3.0f, 0.7f;
  iwpgpe::DiagonalGaussian<float, 4>::Vector theta;
  theta << 0.6f, 0.0f, -4.0f, 0.35f;
  double expected = 0;
  for (int i = 0; i < 4; ++i) {
    const double z = (double(theta[i]) - double(g.mean[i])) / double(g.stddev[i]);
    expected += -0.5 * z * z - std::log(double(g.stddev[i])) - 0.91893853320467274;
  }
  return std::fabs(double(g.log_density(theta)) - expected) < 1e-5 * (1.0 + std::fabs(expected));
}

// Ring: newest first by age, oldest by index, eviction at capacity, wrap.
bool ring_order_and_wrap() {
  iwpgpe::RingBuffer<int, 4> ring;
  bool ok = ring.empty() && ring.newest(0) == nullptr;
  for (int v = 1; v <= 4; ++v) { ok = ok && !ring.push(v); }
  ok = ok && ring.full() && ring.push(5) && ring.push(6) && ring.size() == 4;
  for (int age = 0; age < 4; ++age) { ok = ok && ring.at_age(std::size_t(age)) == 6 - age; }
  for (int i = 0; i < 4; ++i) {
    const int* v = ring.oldest(std::size_t(i));
    ok = ok && v != nullptr && *v == 3 + i;
  }
  return ok && ring.newest(4) == nullptr && ring.oldest(4) == nullptr;
}

using Learner = iwpgpe::PgpeLearner<float, 55, 64, 16>;
Learner g_learner;  // static storage, as on the robot

float toy_return(const Learner::Vector& theta) { return -(theta.array() - 0.3f).square().sum(); }

// draw/record/update: every refusal has its status and changes nothing.
bool learner_status_contract() {
  Learner& l = g_learner;
  bool ok = l.configure(Learner::default_config(), Learner::Vector::Zero(), 3U) == Status::kOk;
  Learner::Vector theta;
  ok = ok && l.record_return(1.0f) == Status::kNoPendingRollout;
  ok = ok && l.update() == Status::kNotReady;
  ok = ok && l.draw(theta) == Status::kOk && l.draw(theta) == Status::kRolloutInProgress;
  ok = ok && l.record_return(NAN) == Status::kNonFiniteInput && l.has_pending();
  ok = ok && l.discard_pending() == Status::kOk && l.discard_pending() == Status::kNoPendingRollout;
  while (ok && !l.update_due()) { ok = l.draw(theta) == Status::kOk && l.record_return(toy_return(theta)) == Status::kOk; }
  ok = ok && l.draw(theta) == Status::kUpdateDue && theta == l.mean();
  const std::uint32_t generation = l.generation();
  ok = ok && l.update() == Status::kOk && l.generation() == generation + 1U && !l.update_due();
  return ok && l.mean().allFinite() && (l.stddev().array() > 0.0f).all();
}

// E_{θ∼q}[p(θ)/q(θ)] = 1: importance weights of 3-D Gaussians average to 1.
bool importance_weights_unbiased() {
  iwpgpe::DiagonalGaussian<float, 3> p, q;
  p.mean << 0.2f, -0.1f, 0.0f;
  p.stddev << 1.0f, 0.8f, 1.2f;
  q.mean << 0.0f, 0.0f, 0.1f;
  q.stddev << 1.3f, 1.1f, 1.4f;  // wider than p: the weights' variance is finite
  iwpgpe::NormalSampler<float> normal(iwpgpe::Pcg32(11U));
  const int n = 4000;
  double sum = 0, sum2 = 0;
  iwpgpe::DiagonalGaussian<float, 3>::Vector theta;
  for (int i = 0; i < n; ++i) {
    q.sample(normal, theta);
    const double w = std::exp(double(p.log_density(theta)) - double(q.log_density(theta)));
    sum += w;
    sum2 += w * w;
  }
  const double mean = sum / n, se = std::sqrt((sum2 / n - mean * mean) / n);
  return std::fabs(mean - 1.0) < 5.0 * se + 1e-3;
}

// The controller on extreme random θ and random, partly non-finite input:
// every output finite and inside the configured limits, every tick.
using Ctl = iwpgpe::control::TickController<iwpgpe::control::ReachingBinding<float>, Learner>;
Ctl g_ctl;

bool inside(const Ctl::Output& o, const Ctl::Config& c) {
  return o.torque_Nm.allFinite() && o.desired_position_rad.allFinite() && o.desired_velocity_rad_s.allFinite() &&
         (o.torque_Nm.cwiseAbs().array() <= c.torque_max_Nm.array()).all() &&
         (o.desired_velocity_rad_s.cwiseAbs().array() <= c.velocity_max_rad_s.array()).all() &&
         (o.desired_position_rad.array() >= c.position_min_rad.array()).all() &&
         (o.desired_position_rad.array() <= c.position_max_rad.array()).all();
}

bool controller_limits(bool inject_non_finite) {
  Ctl& ctl = g_ctl;
  Ctl::Config c = Ctl::default_config();
  // Readings drawn at random every tick are no plant: their positions and
  // velocities disagree, which the stuck-reading check faults on (tested on
  // the host); off here, so that the rollouts run.
  c.check_stuck_reading = false;
  bool ok = ctl.learner().configure(Learner::default_config(), Learner::Vector::Zero(), 5U) == Status::kOk &&
            ctl.configure(c) == Status::kOk;
  iwpgpe::Pcg32 rng(inject_non_finite ? 17U : 13U);
  const auto uniform = [&rng](float lo, float hi) { return lo + (hi - lo) * rng.uniform_closed_open<float>(); };
  Ctl::Input in;
  Ctl::Output out;
  in.position_rad = c.start_posture_rad;
  in.enable = true;
  std::uint32_t rollout_ticks = 0, faults = 0;
  for (std::uint32_t t = 0; t < 6000U && ok; ++t) {
    if (ctl.phase() != iwpgpe::control::Phase::kRollout) {
      Ctl::Parameters theta;
      for (int i = 0; i < theta.size(); ++i) { theta[i] = uniform(-1e4f, 1e4f); }
      ok = ctl.request_evaluation(theta) == Status::kOk;
    }
    in.sequence = t;
    in.timestamp_s = double(t) * 1e-3;
    if (ctl.phase() == iwpgpe::control::Phase::kRollout) {
      for (int j = 0; j < 5; ++j) {
        in.position_rad[j] = uniform(c.position_min_rad[j] - 0.4f, c.position_max_rad[j] + 0.4f);
        in.velocity_rad_s[j] = uniform(-90.0f, 90.0f);
      }
      for (int m = 0; m < in.measurement.size(); ++m) { in.measurement[m] = uniform(-2.0f, 2.0f); }
      if (inject_non_finite && t % 97U == 0U) { in.velocity_rad_s[static_cast<int>(t % 5U)] = NAN; }
      ++rollout_ticks;
    } else {  // a perfect tracker: homing settles
      in.position_rad = out.desired_position_rad.allFinite() && t > 0 ? out.desired_position_rad : c.start_posture_rad;
      in.velocity_rad_s.setZero();
    }
    in.enable = !(out.phase == iwpgpe::control::Phase::kFault && in.enable && out.fault_reason != Status::kDisabled);
    ctl.tick(in, out);
    ok = inside(out, c);
    faults += out.phase == iwpgpe::control::Phase::kFault && out.fault_reason != Status::kDisabled ? 1U : 0U;
  }
  // Every tick inside the limits; rollouts did run; NaN input faulted.
  return ok && rollout_ticks > (inject_non_finite ? 100U : 2000U) && (faults > 0U) == inject_non_finite;
}

// tests/core/test_checkpoint.cpp on the MCU: a float learner saved and
// loaded continues to the same bytes; a damaged copy is refused, unchanged.
using SmallLearner = iwpgpe::PgpeLearner<float, 8, 16, 4>;
SmallLearner g_saved_learner, g_loaded_learner;
std::uint8_t g_blob[SmallLearner::kCheckpointBytes], g_blob2[SmallLearner::kCheckpointBytes];

void learn_small(SmallLearner& l, int rollouts) {
  SmallLearner::Vector theta;
  for (int i = 0; i < rollouts; ++i) {
    if (l.update_due()) { (void)l.update(); }
    if (l.draw(theta) != Status::kOk) { return; }
    (void)l.record_return(-(theta - SmallLearner::Vector::Constant(0.5f)).squaredNorm());
  }
}
bool same_bytes(const std::uint8_t* a, const std::uint8_t* b, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) {
    if (a[i] != b[i]) { return false; }
  }
  return true;
}

bool checkpoint_round_trip() {
  learn_small(g_saved_learner, 23);
  bool ok = g_saved_learner.save(g_blob, sizeof g_blob) == Status::kOk;
  ok = ok && g_loaded_learner.load(g_blob, sizeof g_blob) == Status::kOk;
  learn_small(g_saved_learner, 19);
  learn_small(g_loaded_learner, 19);
  ok = ok && g_saved_learner.save(g_blob, sizeof g_blob) == Status::kOk;
  ok = ok && g_loaded_learner.save(g_blob2, sizeof g_blob2) == Status::kOk;
  ok = ok && same_bytes(g_blob, g_blob2, sizeof g_blob) && g_loaded_learner.generation() > 3U;
  g_blob2[40] = static_cast<std::uint8_t>(g_blob2[40] ^ 4U);
  ok = ok && g_loaded_learner.load(g_blob2, sizeof g_blob2) == Status::kCorruptData;
  ok = ok && g_loaded_learner.save(g_blob2, sizeof g_blob2) == Status::kOk && same_bytes(g_blob, g_blob2, sizeof g_blob);
  return ok;
}

// The two-slot store on the MCU over its RAM model of NOR flash: a power
// cut in the middle of a save, then a reboot, loads the previous checkpoint.
iwpgpe::port::RamFlash<1024, 8> g_flash;
std::uint8_t g_read[SmallLearner::kCheckpointBytes];

bool two_slot_power_cut() {
  using Store = iwpgpe::port::TwoSlotStore<1024, 4>;
  static_assert(Store::kMaxBlobBytes >= SmallLearner::kCheckpointBytes, "a slot holds the checkpoint");
  bool ok = true;
  {
    Store store(g_flash);
    ok = g_saved_learner.save(g_blob, sizeof g_blob) == Status::kOk && store.save(g_blob, sizeof g_blob) == Status::kOk;
  }
  learn_small(g_saved_learner, 7);
  ok = ok && g_saved_learner.save(g_blob2, sizeof g_blob2) == Status::kOk && !same_bytes(g_blob, g_blob2, sizeof g_blob);
  for (std::size_t cut : {std::size_t{1}, sizeof g_blob / 2, sizeof g_blob - 1}) {
    g_flash.cut_power_after_programmed_bytes(cut, iwpgpe::port::PowerCutDamage::kPartial, 3U);
    {
      Store store(g_flash);
      ok = ok && store.save(g_blob2, sizeof g_blob2) != Status::kOk;
    }
    g_flash.power_on();  // the reboot
    Store rebooted(g_flash);
    std::size_t size = 0;
    ok = ok && rebooted.load(g_read, sizeof g_read, &size) == Status::kOk && size == sizeof g_blob &&
         same_bytes(g_read, g_blob, size) && g_loaded_learner.load(g_read, size) == Status::kOk;
  }
  Store store(g_flash);
  std::size_t size = 0;
  ok = ok && store.save(g_blob2, sizeof g_blob2) == Status::kOk &&
       store.load(g_read, sizeof g_read, &size) == Status::kOk && same_bytes(g_read, g_blob2, sizeof g_blob2);
  return ok;
}

}  // namespace

extern "C" int main(void);
extern "C" int main(void) {
  report("rng: PCG32 reference sequence (seed 42, stream 54)", rng_reference_sequence());
  report("rng: normal deviates have mean 0, variance 1", normal_moments());
  report("gaussian: log-density equals the closed form", gaussian_log_density());
  report("ring buffer: order by age and index, eviction, wrap", ring_order_and_wrap());
  report("learner: draw/record/update status contract", learner_status_contract());
  report("importance weights: mean 1 under the behaviour distribution", importance_weights_unbiased());
  report("controller: extreme theta, random input: outputs inside the limits", controller_limits(false));
  report("controller: non-finite input: no NaN leaves the tick", controller_limits(true));
  report("checkpoint: a float learner saved and loaded continues bit for bit; damage refused", checkpoint_round_trip());
  report("two-slot store: power cut mid-save, reboot loads the last complete checkpoint", two_slot_power_cut());
  fw_puts("selftest: ");
  fw_put_u32(std::uint32_t(g_passed));
  fw_puts(" passed, ");
  fw_put_u32(std::uint32_t(g_failed));
  fw_puts(" failed\n");
  return g_failed == 0 ? 0 : 1;
}
