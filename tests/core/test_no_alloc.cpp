// draw / record / update never touch the heap: counted, and guarded by
// Eigen's runtime malloc assertion (live in this executable).
#include <catch2/catch.hpp>

#include "alloc_counter.hpp"
#include "alloc_counter_canary.hpp"
#include "eigen_malloc_guard.hpp"
#include "iwpgpe/iwpgpe.hpp"

using namespace iwpgpe;
using iwpgpe_test::AllocationWindow;
using iwpgpe_test::EigenMallocForbidden;


namespace {
// Shapes of this test's own (not instantiated in lib/src) so the guarded
// code is compiled here.
constexpr int P = 7;
using Learner = PgpeLearner<double, P, 12, 4>;


template <typename L>
void run_updates(L& learner, int updates) {
  for (int k = 0; k < updates; ++k) {
    while (!learner.update_due()) {
      typename L::Vector theta;
      REQUIRE(learner.draw(theta) == Status::kOk);
      REQUIRE(learner.record_return(-theta.squaredNorm()) == Status::kOk);
    }
    REQUIRE(learner.update() == Status::kOk);
  }
}
}  // namespace

TEST_CASE("the allocation counter sees an allocation (so the checks below can fail)") {
  iwpgpe_test::check_counter_sees_an_allocation();
}

TEST_CASE("Eigen's runtime guard is live in this build") {
  // A dynamic-size Eigen object would assert with the guard on; check the
  // switch exists and is honoured by Eigen's allocator hook.
  Eigen::internal::set_is_malloc_allowed(false);
  CHECK_FALSE(Eigen::internal::is_malloc_allowed());
  Eigen::internal::set_is_malloc_allowed(true);
  CHECK(Eigen::internal::is_malloc_allowed());
}

TEST_CASE("IW-PGPE draw, record and update allocate nothing, for every estimator option") {
  const Weighting weightings[] = {Weighting::kPlain, Weighting::kSelfNormalized, Weighting::kTruncated,
                                  Weighting::kBalanceHeuristic};
  for (Weighting w : weightings) {
    for (ReuseWindow win : {ReuseWindow::kFixed, ReuseWindow::kAdaptiveEss}) {
      for (int variant = 0; variant < 3; ++variant) {
        PgpeConfig<double> c;
        c.weighting = w;
        c.window = win;
        c.learning_rate = 0.3;
        c.initial_stddev = 0.5;
        c.symmetric_sampling = (w == Weighting::kTruncated);
        c.samples_per_update = 4;
        c.reuse_window = 12;
        if (variant > 0) {  // every option after ABI 6 on, on the ClipUp (1) and the natural (2) step
          const PgpeConfig<double> e = PgpeConfig<double>::exercising_later_rows();
          c.step_rule = variant == 1 ? e.step_rule : StepRule::kNatural;
#define IWPGPE_TEST_LATER_ROW_(name, ...) c.name = e.name;
          IWPGPE_PGPE_TABLE_LATER(IWPGPE_TEST_LATER_ROW_)
#undef IWPGPE_TEST_LATER_ROW_
          if (variant == 1) { c.learning_rate = e.learning_rate; }
        }
        static Learner learner;  // static storage, as on the robot
        REQUIRE(learner.configure(c, Learner::Vector::Constant(1.0), 5U) == Status::kOk);
        AllocationWindow window;
        {
          EigenMallocForbidden guard;
          run_updates(learner, 20);
        }
        CHECK(window.allocations() == 0U);
      }
    }
  }
}

TEST_CASE("REINFORCE begin, act, record and update allocate nothing") {
  using R = ReinforceLearner<float, 3, 2, 6>;
  static R learner;
  ReinforceConfig<float> c;
  REQUIRE(learner.configure(c, R::Vector::Zero(), 2U) == Status::kOk);
  AllocationWindow window;
  {
    EigenMallocForbidden guard;
    for (int k = 0; k < 10; ++k) {
      while (!learner.update_due()) {
        REQUIRE(learner.begin_rollout() == Status::kOk);
        float ret = 0;
        for (int t = 0; t < 50; ++t) {
          R::Features phi(1.0f, 0.5f, -0.25f);
          R::Action u;
          REQUIRE(learner.act(phi, u) == Status::kOk);
          ret -= u.squaredNorm();
        }
        REQUIRE(learner.record_return(ret) == Status::kOk);
      }
      REQUIRE(learner.update() == Status::kOk);
    }
  }
  CHECK(window.allocations() == 0U);
}

TEST_CASE("checkpoint save, check and load allocate nothing, for both learner families") {
  static Learner learner;
  static Learner restored;
  REQUIRE(learner.configure(Learner::default_config(), Learner::Vector::Constant(0.5), 3U) == Status::kOk);
  run_updates(learner, 3);
  static std::uint8_t blob[Learner::kCheckpointBytes];
  using R = ReinforceLearner<float, 3, 2, 6>;
  static R reinforce;
  static std::uint8_t reinforce_blob[R::kCheckpointBytes];
  AllocationWindow window;
  {
    EigenMallocForbidden guard;
    REQUIRE(learner.save(blob, sizeof blob) == Status::kOk);
    REQUIRE(Learner::check_checkpoint(blob, sizeof blob) == Status::kOk);
    REQUIRE(restored.load(blob, sizeof blob) == Status::kOk);
    blob[100] = static_cast<std::uint8_t>(blob[100] ^ 1U);
    REQUIRE(restored.load(blob, sizeof blob) == Status::kCorruptData);
    REQUIRE(reinforce.save(reinforce_blob, sizeof reinforce_blob) == Status::kOk);
    REQUIRE(reinforce.load(reinforce_blob, sizeof reinforce_blob) == Status::kOk);
  }
  CHECK(window.allocations() == 0U);
}
