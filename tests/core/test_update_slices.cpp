// PgpeLearner::update_slice(): an update spread over bounded slices (one per
// control tick) gives update()'s bits for every estimator option, refuses
// to draw until its last slice, starts afresh when the state it reads
// changes, and is cut into more than one slice.
#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <vector>

#include "iwpgpe/pgpe_learner.hpp"

using namespace iwpgpe;

namespace {

constexpr int P = 55;  // the reaching shape
using Learner = PgpeLearner<float, P, 64>;
using Vec = Learner::Vector;
using Report = Learner::Report;

float toy_return(const Vec& t) {
  return -(t.array() - 0.3F).square().sum() + 2.0F * t[0] - 0.5F * t[7];
}

bool same_bits(const Vec& a, const Vec& b) { return std::memcmp(a.data(), b.data(), sizeof(float) * P) == 0; }

bool same_report(const Report& a, const Report& b) {
  return a.status == b.status && a.window == b.window && a.generation == b.generation &&
         std::memcmp(&a.effective_sample_size, &b.effective_sample_size, sizeof(float)) == 0 &&
         std::memcmp(&a.step_norm, &b.step_norm, sizeof(float)) == 0 &&
         std::memcmp(&a.baseline, &b.baseline, sizeof(float)) == 0 &&
         std::memcmp(&a.kl_divergence, &b.kl_divergence, sizeof(float)) == 0 &&
         std::memcmp(&a.mean_return, &b.mean_return, sizeof(float)) == 0;
}

/// Collects rollouts until an update is due.
void collect(Learner& l) {
  while (!l.update_due()) {
    Vec th;
    REQUIRE(l.draw(th) == Status::kOk);
    REQUIRE(l.record_return(toy_return(th)) == Status::kOk);
  }
}

/// What can interrupt an update under way between two slices.
enum class Interrupt { kNone, kCheckpoint, kGradient, kSetOptions };

/// update() on `a`, update_slice() until finished on `b` (with `what` after
/// its second slice); both must end in the same bits. Returns b's slices.
int sliced_update_matches(Learner& a, Learner& b, Interrupt what) {
  collect(a);
  collect(b);
  Report ra;
  const Status sa = a.update(&ra);
  Report rb;
  rb.window = 0xDEADU;  // a slice that does not finish must leave the report alone
  Status sb = Status::kOk;
  bool finished = false;
  int slices = 0;
  while (!finished) {
    sb = b.update_slice(finished, &rb);
    ++slices;
    REQUIRE(slices < 1000);
    if (!finished) {
      CHECK(sb == Status::kOk);
      CHECK(rb.window == 0xDEADU);
      CHECK(b.update_due());
      CHECK(b.update_in_progress());
      Vec th;
      CHECK(b.draw(th) == Status::kUpdateDue);
      CHECK(same_bits(th, b.mean()));
      if (slices == 2) {
        switch (what) {
          case Interrupt::kNone: break;
          case Interrupt::kCheckpoint: {
            static std::vector<std::uint8_t> blob(Learner::kCheckpointBytes);
            REQUIRE(b.save(blob.data(), blob.size()) == Status::kOk);
            REQUIRE(b.load(blob.data(), blob.size()) == Status::kOk);
            CHECK_FALSE(b.update_in_progress());  // the load starts it afresh
            break;
          }
          case Interrupt::kGradient: {
            Vec dm;
            Vec ds;
            (void)b.gradient(dm, ds);
            CHECK_FALSE(b.update_in_progress());
            break;
          }
          case Interrupt::kSetOptions:
            REQUIRE(b.set_options(b.config()) == Status::kOk);
            CHECK_FALSE(b.update_in_progress());
            break;
        }
      }
    }
  }
  CHECK_FALSE(b.update_in_progress());
  CHECK_FALSE(b.update_due());
  CHECK(sa == sb);
  CHECK(same_report(ra, rb));
  CHECK(same_bits(a.mean(), b.mean()));
  CHECK(same_bits(a.stddev(), b.stddev()));
  CHECK(a.generation() == b.generation());
  return slices;
}

PgpeConfig<float> variant(int k) {
  PgpeConfig<float> c;
  switch (k) {
    case 0: break;  // the default
    case 1: c = PgpeConfig<float>::paper(); break;
    case 2: c.window = ReuseWindow::kAdaptiveEss; break;
    case 3: c.weighting = Weighting::kSelfNormalized; break;
    case 4: c.weighting = Weighting::kTruncated; break;
    case 5: c.estimator = Estimator::kOnPolicy; break;
    case 6: c.inner_steps = 3; break;
    case 7: c.stddev_path_gain = 0.3F; break;
    case 8: c.step_rule = StepRule::kNormalized; break;
    case 9:
      c.samples_per_update = 5;
      c.symmetric_sampling = false;
      c.reuse_window = 64;
      c.window = ReuseWindow::kAdaptiveEss;
      break;
    case 10:  // every option after ABI 6 on: ClipUp, ranks, the fresh path, shape-only τ, restarts
      c = PgpeConfig<float>::exercising_later_rows();
      break;
    case 11:  // the same on the natural step
      c = PgpeConfig<float>::exercising_later_rows();
      c.step_rule = StepRule::kNatural;
      c.learning_rate = 0.3F;
      break;
    case 12:  // ... on the normalised step (the bounded relative τ change, the mean-step bound)
      c = PgpeConfig<float>::exercising_later_rows();
      c.step_rule = StepRule::kNormalized;
      c.learning_rate = 0.3F;
      break;
    default: break;
  }
  return c;
}

}  // namespace

TEST_CASE("an update spread over slices gives update()'s bits for every estimator option") {
  for (int k = 0; k < 13; ++k) {
    INFO("variant " << k);
    Learner a;
    Learner b;
    REQUIRE(a.configure(variant(k), Vec::Zero(), 11U) == Status::kOk);
    REQUIRE(b.configure(variant(k), Vec::Zero(), 11U) == Status::kOk);
    for (int u = 0; u < 40; ++u) { (void)sliced_update_matches(a, b, Interrupt::kNone); }
  }
}

TEST_CASE("an update interrupted by a checkpoint, gradient() or set_options starts afresh with the same bits") {
  for (Interrupt what : {Interrupt::kCheckpoint, Interrupt::kGradient, Interrupt::kSetOptions}) {
    Learner a;
    Learner b;
    REQUIRE(a.configure(variant(0), Vec::Zero(), 5U) == Status::kOk);
    REQUIRE(b.configure(variant(0), Vec::Zero(), 5U) == Status::kOk);
    for (int u = 0; u < 25; ++u) { (void)sliced_update_matches(a, b, u % 3 == 2 ? what : Interrupt::kNone); }
  }
}

TEST_CASE("a full-window default update takes several slices, more with a cold density table") {
  Learner a;
  Learner b;
  REQUIRE(a.configure(variant(0), Vec::Zero(), 3U) == Status::kOk);
  REQUIRE(b.configure(variant(0), Vec::Zero(), 3U) == Status::kOk);
  int warm = 0;
  for (int u = 0; u < 20; ++u) { warm = sliced_update_matches(a, b, Interrupt::kNone); }
  // M = 32 rows: each needs one new cell (the newest generation) plus its
  // mixture, the two new rows all 16 (kSliceCells = 64 a slice: 2 slices,
  // the set-up in the first); then the weights with the values, and b*
  // (from the table), the gradient and the step in one.
  CHECK(warm >= 4);
  CHECK(warm <= 16);
  // After a load the table is cold: every row needs all 16 cells.
  std::vector<std::uint8_t> blob(Learner::kCheckpointBytes);
  collect(b);
  REQUIRE(b.save(blob.data(), blob.size()) == Status::kOk);
  REQUIRE(b.load(blob.data(), blob.size()) == Status::kOk);
  const int cold = sliced_update_matches(a, b, Interrupt::kNone);
  CHECK(cold > warm);
}

TEST_CASE("update_slice without a due update is refused and finished at once") {
  Learner l;
  bool finished = false;
  Report r;
  CHECK(l.update_slice(finished, &r) == Status::kNotReady);
  CHECK(finished);
  CHECK(r.status == Status::kNotReady);
  CHECK_FALSE(l.update_in_progress());
}
