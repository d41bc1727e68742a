// The C ABI's contract as iwpgpe.h states it: a failed init leaves the
// storage byte for byte as it was, a NULL input gives a
// safe, counted command, a zeroed or garbage context is refused by
// every entry point, and the C defaults are the C++ defaults field
// by field.
#include <catch2/catch.hpp>

#include <climits>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <functional>
#include <string>
#include <memory>
#include <vector>
#include <type_traits>
#include <utility>

#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"
#include "iwpgpe/pgpe_config.hpp"
#include "iwpgpe/rng.hpp"
#include "c_abi_fixture.hpp"
#include "iwpgpe_c/iwpgpe.h"
#include "../support/c_output_limits.hpp"

namespace {

using iwpgpe_c_test::Context;
using iwpgpe_c_test::Plant;
using iwpgpe_c_test::small;
using iwpgpe_test::c_output_within_limits;

struct Storage {
  iwpgpe_storage s;
};

}  // namespace

TEST_CASE("a failed iwpgpe_init leaves a live context exactly as it was") {
  auto st = std::make_unique<Storage>();
  iwpgpe_config good = small(IWPGPE_TASK_REACHING, 4);
  for (float& t : good.torque_max_Nm) { t = 5.0f; }
  iwpgpe_context* ctx = nullptr;
  REQUIRE(iwpgpe_init(&st->s, sizeof st->s, &good, &ctx) == IWPGPE_OK);
  Plant p;
  iwpgpe_output out;
  for (int i = 0; i < 200; ++i) {
    const iwpgpe_input in = p.input(1);
    iwpgpe_tick(ctx, &in, &out);
    p.step(out.torque_Nm);
  }
  iwpgpe_input off = p.input(0);
  iwpgpe_tick(ctx, &off, &out);
  p.step(out.torque_Nm);
  REQUIRE(out.phase == IWPGPE_PHASE_FAULT);
  p.q[0] += 1.0;  // pushed away: the hold torque saturates at the configured 5 N·m

  // Every way an init can fail, on the live storage: the header's fields, a
  // cross-field condition, and each row of the schemas (so a new option is
  // covered without an edit) with a value its range refuses: NaN for a real
  // (one joint of a JOINTS row), 2 for a BOOL, for an enum -1 and ints above
  // 255 (an 8-bit cast would wrap 256 into enumerator 0) up to INT_MAX, for a U32 0
  // below a lower bound of 1, else UINT32_MAX above its upper bound (a U32
  // of range ANY has no such value).
  struct Breaker {
    const char* field;
    std::function<void(iwpgpe_config&)> apply;
  };
#define IWPGPE_BREAK_REAL(name, range, lo) {#name, [](iwpgpe_config& c) { c.name = NAN; }},
#define IWPGPE_BREAK_JOINTS(name, range, lo) {#name, [](iwpgpe_config& c) { c.name[3] = NAN; }},
#define IWPGPE_BREAK_BOOL(name, range, lo) {#name, [](iwpgpe_config& c) { c.name = 2; }},
#define IWPGPE_BREAK_ENUM_AT_(name, v) {#name " = " #v, [](iwpgpe_config& c) { c.name = (v); }},
#define IWPGPE_BREAK_ENUM_(name)                                                                     \
  IWPGPE_BREAK_ENUM_AT_(name, -1) IWPGPE_BREAK_ENUM_AT_(name, -256) IWPGPE_BREAK_ENUM_AT_(name, INT_MIN) \
  IWPGPE_BREAK_ENUM_AT_(name, 256) IWPGPE_BREAK_ENUM_AT_(name, 257) IWPGPE_BREAK_ENUM_AT_(name, 511)     \
  IWPGPE_BREAK_ENUM_AT_(name, 65536) IWPGPE_BREAK_ENUM_AT_(name, INT_MAX)
#define IWPGPE_BREAK_ESTIMATOR(name, range, lo) IWPGPE_BREAK_ENUM_(name)
#define IWPGPE_BREAK_WEIGHTING(name, range, lo) IWPGPE_BREAK_ENUM_(name)
#define IWPGPE_BREAK_BASELINE(name, range, lo) IWPGPE_BREAK_ENUM_(name)
#define IWPGPE_BREAK_STEP_RULE(name, range, lo) IWPGPE_BREAK_ENUM_(name)
#define IWPGPE_BREAK_WINDOW(name, range, lo) IWPGPE_BREAK_ENUM_(name)
#define IWPGPE_BREAK_FAULT_MODE(name, range, lo) IWPGPE_BREAK_ENUM_(name)
#define IWPGPE_BREAK_U32(name, range, lo) IWPGPE_BREAK_U32_##range(name, lo)
#define IWPGPE_BREAK_U32_CLOSED(name, lo) {#name, [](iwpgpe_config& c) { c.name = (lo) > 0 ? 0u : UINT32_MAX; }},
#define IWPGPE_BREAK_U32_HAND(name, lo) IWPGPE_BREAK_U32_CLOSED(name, lo)
#define IWPGPE_BREAK_U32_LO_OPEN(name, lo) IWPGPE_BREAK_U32_CLOSED(name, lo)
#define IWPGPE_BREAK_U32_ANY(name, lo)
#define IWPGPE_BREAKER_(name, kind, def, range, lo, ...) IWPGPE_BREAK_##kind(name, range, lo)
  const std::vector<Breaker> breakers = {
      {"abi_version", [](iwpgpe_config& c) { c.abi_version = 0u; }},
      {"task", [](iwpgpe_config& c) { c.task = 9; }},
      {"min_stddev > initial_stddev", [](iwpgpe_config& c) { c.min_stddev = 1e-20f; c.initial_stddev = 1e-20f; }},
      IWPGPE_CONTROLLER_TABLE(IWPGPE_BREAKER_) IWPGPE_PGPE_TABLE(IWPGPE_BREAKER_)
  };
#undef IWPGPE_BREAKER_
#undef IWPGPE_BREAK_U32_ANY
#undef IWPGPE_BREAK_U32_LO_OPEN
#undef IWPGPE_BREAK_U32_HAND
#undef IWPGPE_BREAK_U32_CLOSED
#undef IWPGPE_BREAK_U32
#undef IWPGPE_BREAK_FAULT_MODE
#undef IWPGPE_BREAK_WINDOW
#undef IWPGPE_BREAK_STEP_RULE
#undef IWPGPE_BREAK_BASELINE
#undef IWPGPE_BREAK_WEIGHTING
#undef IWPGPE_BREAK_ESTIMATOR
#undef IWPGPE_BREAK_ENUM_
#undef IWPGPE_BREAK_ENUM_AT_
#undef IWPGPE_BREAK_BOOL
#undef IWPGPE_BREAK_JOINTS
#undef IWPGPE_BREAK_REAL
  CHECK(breakers.size() > 60u);
  auto before = std::make_unique<Storage>();
  std::memcpy(&before->s, &st->s, sizeof st->s);
  for (const Breaker& breaker : breakers) {
    iwpgpe_config bad = good;
    for (float& t : bad.torque_max_Nm) { t = 50.0f; }
    breaker.apply(bad);
    iwpgpe_context* other = nullptr;
    CAPTURE(breaker.field);
    CHECK(iwpgpe_init(&st->s, sizeof st->s, &bad, &other) != IWPGPE_OK);
    CHECK(other == nullptr);
    CHECK(std::memcmp(&before->s, &st->s, sizeof st->s) == 0);
  }
  CHECK(iwpgpe_init(&st->s, sizeof st->s, nullptr, &ctx) == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_init(&st->s, sizeof st->s, &good, nullptr) == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_init(&st->s, 100u, &good, &ctx) == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_init(st->s.bytes + 4, sizeof st->s - 4u, &good, &ctx) == IWPGPE_INVALID_CONFIG);
  CHECK(std::memcmp(&before->s, &st->s, sizeof st->s) == 0);

  // The live context still runs with its own limits, and does not re-arm on
  // a held enable (the reported failure: −50 N·m, then re-armed).
  for (int i = 0; i < 100; ++i) {
    const iwpgpe_input in = p.input(i == 0 ? 0 : 1);
    iwpgpe_tick(ctx, &in, &out);
    p.step(out.torque_Nm);
    REQUIRE(c_output_within_limits(good, out));
    if (i > 1) { REQUIRE(out.phase != IWPGPE_PHASE_FAULT); }  // armed by the one edge
  }
}

TEST_CASE("iwpgpe_tick with a NULL input writes a safe, counted command") {
  Context live(small(IWPGPE_TASK_CART_POLE, 4));
  iwpgpe_context* const ctx = live.ctx;
  iwpgpe_output out;
  for (int i = 0; i < 300; ++i) {
    const iwpgpe_input in = live.plant.input(1);
    iwpgpe_tick(ctx, &in, &out);
    live.plant.step(out.torque_Nm);
  }
  REQUIRE(out.phase != IWPGPE_PHASE_FAULT);
  std::memset(&out, 0x7F, sizeof out);  // the previous command must not survive
  iwpgpe_tick(ctx, nullptr, &out);
  CHECK(out.phase == IWPGPE_PHASE_FAULT);
  CHECK(out.status == IWPGPE_NON_FINITE_INPUT);
  CHECK(out.fault_reason == IWPGPE_NON_FINITE_INPUT);
  for (int j = 0; j < IWPGPE_JOINTS; ++j) { CHECK(out.torque_Nm[j] == 0.0f); }
  CHECK(c_output_within_limits(live.config, out));
  CHECK(out.clamped == 0);
  CHECK(iwpgpe_status_count(ctx, IWPGPE_NON_FINITE_INPUT) == 1u);
  iwpgpe_tick(ctx, nullptr, nullptr);  // nothing to write: nothing happens
  CHECK(iwpgpe_status_count(ctx, IWPGPE_NON_FINITE_INPUT) == 1u);
}

TEST_CASE("a zeroed, garbage or misaligned context is refused by every entry point") {
  auto st = std::make_unique<Storage>();
  iwpgpe::Pcg32 rng(99U);
  for (int round = 0; round < 3; ++round) {
    if (round == 0) {
      std::memset(&st->s, 0, sizeof st->s);
    } else {
      for (auto& b : st->s.bytes) { b = static_cast<unsigned char>(rng.next_u32()); }
    }
    iwpgpe_context* ctx = reinterpret_cast<iwpgpe_context*>(round == 2 ? st->s.bytes + 1 : st->s.bytes);
    iwpgpe_output out;
    std::memset(&out, 0x55, sizeof out);
    const iwpgpe_input in = Plant{}.input(1);
    iwpgpe_tick(ctx, &in, &out);
    CHECK(out.phase == IWPGPE_PHASE_FAULT);
    CHECK(out.status == IWPGPE_INVALID_CONFIG);
    for (int j = 0; j < IWPGPE_JOINTS; ++j) {
      CHECK(out.torque_Nm[j] == 0.0f);
      CHECK(out.desired_velocity_rad_s[j] == 0.0f);
    }
    iwpgpe_tick(ctx, nullptr, &out);
    CHECK(out.status == IWPGPE_INVALID_CONFIG);
    float theta[IWPGPE_MAX_PARAMS] = {};
    CHECK(iwpgpe_mean(ctx, theta, IWPGPE_MAX_PARAMS) == 0u);
    CHECK(iwpgpe_mean_stddev(ctx) == 0.0f);
    CHECK(iwpgpe_last_return(ctx) == 0.0f);
    CHECK(iwpgpe_discarded_rollouts(ctx) == 0u);
    CHECK(iwpgpe_status_count(ctx, IWPGPE_OK) == 0u);
    CHECK(iwpgpe_request_learning(ctx) == IWPGPE_INVALID_CONFIG);
    CHECK(iwpgpe_request_evaluation_of_mean(ctx) == IWPGPE_INVALID_CONFIG);
  }
  iwpgpe_output out;
  iwpgpe_tick(nullptr, nullptr, &out);
  CHECK(out.status == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_mean(nullptr, nullptr, 0) == 0u);
  // A failed init on zeroed storage leaves it zeroed: still not a context.
  std::memset(&st->s, 0, sizeof st->s);
  iwpgpe_config bad = small(IWPGPE_TASK_REACHING, 4);
  bad.discount = -1.0f;
  iwpgpe_context* ctx = nullptr;
  CHECK(iwpgpe_init(&st->s, sizeof st->s, &bad, &ctx) == IWPGPE_INVALID_CONFIG);
  iwpgpe_tick(reinterpret_cast<iwpgpe_context*>(&st->s), nullptr, &out);
  CHECK(out.status == IWPGPE_INVALID_CONFIG);
}

namespace {
// A C field equals its C++ member (bool as 0/1, an enumerator as its value, every joint).
bool same_field(float c, float cpp) { return c == cpp; }
bool same_field(std::uint32_t c, std::uint32_t cpp) { return c == cpp; }
bool same_field(int c, bool cpp) { return c == (cpp ? 1 : 0); }
template <class E, std::enable_if_t<std::is_enum<E>::value, int> = 0>
bool same_field(int c, E cpp) { return c == static_cast<int>(cpp); }
template <class V>
bool same_field(const float (&c)[IWPGPE_JOINTS], const V& cpp) {
  for (int j = 0; j < IWPGPE_JOINTS; ++j) {
    if (!(c[j] == cpp[j])) { return false; }
  }
  return true;
}
std::uint64_t fnv1a(std::uint64_t h, const char* s) {
  for (; *s != '\0'; ++s) { h = (h ^ static_cast<unsigned char>(*s)) * 0x100000001B3ULL; }
  return h;
}
std::uint64_t fnv1a(std::uint64_t h, std::size_t v) {
  for (int i = 0; i < 8; ++i) { h = (h ^ ((v >> (8 * i)) & 0xFFU)) * 0x100000001B3ULL; }
  return h;
}
}  // namespace

TEST_CASE("iwpgpe_config's layout is the ABI's: every field's name, offset and size") {
  // The struct is expanded from the schema tables. The ABI 6 part is frozen:
  // a row of it moved, retyped or inserted changes this hash, and then
  // IWPGPE_ABI_VERSION_BASE's 6 must change too (and this value, from the new
  // layout). The rows after ABI 6 (the LATER blocks) follow it in table
  // order, each at the next offset its alignment allows, and add one ABI
  // version each: checked, not pinned, so that a new option needs no edit.
  std::uint64_t h = 0xCBF29CE484222325ULL;
  std::size_t end = 0;  // of the fields so far
  const auto round_up = [](std::size_t n, std::size_t a) { return (n + a - 1U) / a * a; };
#define IWPGPE_LAYOUT_(name, ...)                                                                                \
  h = fnv1a(fnv1a(fnv1a(h, #name), offsetof(iwpgpe_config, name)), sizeof(std::declval<iwpgpe_config&>().name)); \
  CHECK(offsetof(iwpgpe_config, name) >= end);                                                                   \
  end = offsetof(iwpgpe_config, name) + sizeof(std::declval<iwpgpe_config&>().name);
  IWPGPE_LAYOUT_(abi_version, 0)
  IWPGPE_LAYOUT_(task, 0)
  IWPGPE_CONTROLLER_TABLE_ABI3(IWPGPE_LAYOUT_)
  IWPGPE_PGPE_TABLE_ABI3(IWPGPE_LAYOUT_)
  IWPGPE_LAYOUT_(seed, 0)
  IWPGPE_CONTROLLER_TABLE_ABI4(IWPGPE_LAYOUT_)
  IWPGPE_PGPE_TABLE_ABI5(IWPGPE_LAYOUT_)
  IWPGPE_CONTROLLER_TABLE_ABI6(IWPGPE_LAYOUT_)
#undef IWPGPE_LAYOUT_
  // The ABI 6 struct's size: its fields' end padded to the struct's alignment.
  const std::size_t abi6_size = round_up(end, alignof(iwpgpe_config));
  h = fnv1a(h, abi6_size);
  CHECK(abi6_size == 376u);           // ABI 6 on every target (no pointers, 8-byte seed)
  CHECK(h == 0x1677B948F5F0047CULL);  // ABI 6, as written by hand before the tables
  unsigned later_rows = 0;
#define IWPGPE_LATER_LAYOUT_(name, ...)                                                                       \
  CHECK(offsetof(iwpgpe_config, name) == round_up(end, alignof(decltype(std::declval<iwpgpe_config&>().name)))); \
  end = offsetof(iwpgpe_config, name) + sizeof(std::declval<iwpgpe_config&>().name);                          \
  ++later_rows;
  IWPGPE_PGPE_TABLE_LATER(IWPGPE_LATER_LAYOUT_)
  IWPGPE_CONTROLLER_TABLE_LATER(IWPGPE_LATER_LAYOUT_)
#undef IWPGPE_LATER_LAYOUT_
  CHECK(sizeof(iwpgpe_config) == round_up(end, alignof(iwpgpe_config)));  // nothing after the last row
  CHECK(IWPGPE_ABI_VERSION_BASE == 6u + later_rows);
  CHECK(iwpgpe_abi_version() == IWPGPE_ABI_VERSION);
}

TEST_CASE("the C default configuration is the C++ default, field by field") {
  using Cpp = iwpgpe::PgpeConfig<float>;
  const auto same_learner = [](const iwpgpe_config& c, const Cpp& l) {
#define IWPGPE_SAME_(name, ...) CHECK(same_field(c.name, l.name));
    IWPGPE_PGPE_TABLE(IWPGPE_SAME_)
#undef IWPGPE_SAME_
  };
  const auto same_controller = [](const iwpgpe_config& c, const auto& binding_start_rad, std::uint32_t ticks,
                                  float gamma) {
    iwpgpe::control::ControllerConfig<float, IWPGPE_JOINTS> k;  // the C++ default, with the task's posture, T and γ
    for (int j = 0; j < IWPGPE_JOINTS; ++j) { k.start_posture_rad[j] = binding_start_rad[j]; }
    k.rollout_ticks = ticks;
    k.discount = gamma;
#define IWPGPE_SAME_(name, ...) CHECK(same_field(c.name, k.name));
    IWPGPE_CONTROLLER_TABLE(IWPGPE_SAME_)
#undef IWPGPE_SAME_
  };
  using Reach = iwpgpe::control::ReachingBinding<float>;
  using Cart = iwpgpe::control::CartPoleBinding<float>;
  iwpgpe_config c;
  REQUIRE(iwpgpe_default_config(IWPGPE_TASK_REACHING, &c) == IWPGPE_OK);
  CHECK(c.abi_version == IWPGPE_ABI_VERSION);
  CHECK(c.task == IWPGPE_TASK_REACHING);
  CHECK(c.seed == 0u);
  same_learner(c, Cpp{});
  same_controller(c, Reach::start_posture_rad(), static_cast<std::uint32_t>(Reach::kTicks), Reach::kGamma);
  REQUIRE(iwpgpe_default_config(IWPGPE_TASK_CART_POLE, &c) == IWPGPE_OK);
  same_learner(c, Cpp{});
  same_controller(c, Cart::start_posture_rad(), static_cast<std::uint32_t>(Cart::kTicks), Cart::kGamma);
  REQUIRE(iwpgpe_paper_config(IWPGPE_TASK_REACHING, &c) == IWPGPE_OK);
  same_learner(c, Cpp::paper());
  same_controller(c, Reach::start_posture_rad(), static_cast<std::uint32_t>(Reach::kTicks), Reach::kGamma);

  // Both presets build a context; NULL or an unknown task is refused and writes nothing.
  auto st = std::make_unique<Storage>();
  iwpgpe_context* ctx = nullptr;
  for (int task : {IWPGPE_TASK_REACHING, IWPGPE_TASK_CART_POLE}) {
    REQUIRE(iwpgpe_default_config(task, &c) == IWPGPE_OK);
    CHECK(iwpgpe_init(&st->s, sizeof st->s, &c, &ctx) == IWPGPE_OK);
    REQUIRE(iwpgpe_paper_config(task, &c) == IWPGPE_OK);
    CHECK(iwpgpe_init(&st->s, sizeof st->s, &c, &ctx) == IWPGPE_OK);
  }
  iwpgpe_config untouched;
  std::memset(&untouched, 0x3C, sizeof untouched);
  iwpgpe_config copy = untouched;
  CHECK(iwpgpe_default_config(IWPGPE_TASK_COUNT, &copy) == IWPGPE_INVALID_CONFIG);
  CHECK(iwpgpe_paper_config(-1, &copy) == IWPGPE_INVALID_CONFIG);
  CHECK(std::memcmp(&copy, &untouched, sizeof copy) == 0);
  CHECK(iwpgpe_default_config(IWPGPE_TASK_REACHING, nullptr) == IWPGPE_INVALID_CONFIG);
}

TEST_CASE("C names come from the tables, versions") {
  CHECK(std::string(iwpgpe_status_name(IWPGPE_MALFORMED_FRAME)) == "malformed_frame");
  CHECK(std::string(iwpgpe_status_name(IWPGPE_STATUS_COUNT)) == "unknown");
  CHECK(std::string(iwpgpe_phase_name(IWPGPE_PHASE_UPDATE)) == "update");
  CHECK(std::string(iwpgpe_phase_name(IWPGPE_PHASE_COUNT)) == "unknown");
  CHECK(iwpgpe_abi_version() == IWPGPE_ABI_VERSION);
#ifdef IWPGPE_PROJECT_VERSION_MAJOR
  CHECK(IWPGPE_VERSION_MAJOR == IWPGPE_PROJECT_VERSION_MAJOR);
  CHECK(IWPGPE_VERSION_MINOR == IWPGPE_PROJECT_VERSION_MINOR);
  CHECK(IWPGPE_VERSION_PATCH == IWPGPE_PROJECT_VERSION_PATCH);
#endif
}

TEST_CASE("C ABI: measured torques reach the drive check, a drive off its command faults drive_mismatch") {
  Context live(small(IWPGPE_TASK_REACHING, 4));
  iwpgpe_output out;
  float delivered_Nm[IWPGPE_JOINTS] = {};
  const auto run = [&](int ticks, float offset_Nm, std::uint32_t valid) {
    for (int i = 0; i < ticks; ++i) {
      iwpgpe_input in = live.plant.input(1);
      for (int j = 0; j < IWPGPE_JOINTS; ++j) { in.torque_Nm[j] = delivered_Nm[j] + (j == 2 ? offset_Nm : 0.0f); }
      in.torque_valid = valid;
      iwpgpe_tick(live.ctx, &in, &out);
      live.plant.step(out.torque_Nm);
      for (int j = 0; j < IWPGPE_JOINTS; ++j) { delivered_Nm[j] = out.torque_Nm[j]; }
    }
  };
  run(300, 0.0f, 0x1Fu);  // a healthy drive: its reading is the command
  REQUIRE(out.phase != IWPGPE_PHASE_FAULT);
  run(10, 5.0f, 0x1Bu);   // 5 N·m off on joint 2, but joint 2 reports no sensor: ignored
  REQUIRE(out.phase != IWPGPE_PHASE_FAULT);
  run(2, 5.0f, 0x1Fu);    // now measured: two ticks over the tolerance, not yet three
  REQUIRE(out.phase != IWPGPE_PHASE_FAULT);
  run(2, 5.0f, 0x1Fu);    // the third faults on the tick after
  CHECK(out.phase == IWPGPE_PHASE_FAULT);
  CHECK(out.fault_reason == IWPGPE_DRIVE_MISMATCH);
  CHECK(iwpgpe_status_count(live.ctx, IWPGPE_DRIVE_MISMATCH) >= 1u);
  CHECK(c_output_within_limits(live.config, out));
}
