// The phase transition table of the C user's manual (iwpgpe_c/iwpgpe.h,
// "phase transitions"), both ways: the table is read from the header's text
// and must equal the one held here as data; then a context is driven through
// the C ABI alone over many trials, updates, faults of every input kind and
// checkpoint loads, and every pair (out.phase of a tick, out.phase of the one
// before) must be a row of the table, and every row must be seen. A change
// of behaviour, or of the header's table, fails here. Also what the header
// says of each phase's length: a rollout that ends in homing ran T ticks
// (rollout_tick 0 .. T-1), a record is one tick, an update several.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <memory>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "c_abi_fixture.hpp"
#include "iwpgpe_c/iwpgpe.h"

namespace {

using Transition = std::pair<int, int>;  // (phase of the tick before, phase of this tick)

constexpr int kF = IWPGPE_PHASE_FAULT;
constexpr int kH = IWPGPE_PHASE_HOMING;
constexpr int kRo = IWPGPE_PHASE_ROLLOUT;
constexpr int kRe = IWPGPE_PHASE_RECORD;
constexpr int kU = IWPGPE_PHASE_UPDATE;

/// The header's table, as data.
const std::set<Transition> kTable = {
    {kF, kF},   {kF, kH},                                           //
    {kH, kH},   {kH, kRo}, {kH, kRe}, {kH, kU}, {kH, kF},           //
    {kRo, kRo}, {kRo, kH}, {kRo, kF},                               //
    {kRe, kH},  {kRe, kU}, {kRe, kF},                               //
    {kU, kU},   {kU, kH},  {kU, kF},                                //
};

std::string name(int phase) { return iwpgpe_phase_name(phase); }
std::string text(const Transition& t) { return name(t.first) + " -> " + name(t.second); }

int phase_of(const std::string& s) {
  for (int p = 0; p < IWPGPE_PHASE_COUNT; ++p) {
    if (s == iwpgpe_phase_name(p)) { return p; }
  }
  return -1;
}

/// The rows of the header's "phase transitions" comment: its lines
/// " *   <phase> -> <phase>   <why>", by iwpgpe_phase_name. A line of the
/// block with "->" that is no such row fails.
std::set<Transition> header_table() {
  std::ifstream f(IWPGPE_C_HEADER);
  REQUIRE(f.good());
  std::string line;
  bool in_block = false;
  std::set<Transition> rows;
  const std::regex row(R"(^\s*\*\s+([a-z]+)\s+->\s+([a-z]+)(\s.*)?$)");
  while (std::getline(f, line)) {
    if (!in_block) {
      in_block = line.find("---- phase transitions") != std::string::npos;
      continue;
    }
    if (line.find("*/") != std::string::npos) { break; }
    if (line.find("->") == std::string::npos) { continue; }
    std::smatch m;
    INFO("header line: " << line);
    REQUIRE(std::regex_match(line, m, row));
    const int from = phase_of(m[1].str());
    const int to = phase_of(m[2].str());
    REQUIRE(from >= 0);
    REQUIRE(to >= 0);
    CHECK(rows.insert({from, to}).second);  // no row twice
  }
  REQUIRE(in_block);
  return rows;
}

enum class Event { kNone, kNonFinite, kNoInput, kStale, kJump, kEnableOff, kLoad };
constexpr Event kFaults[] = {Event::kNonFinite, Event::kNoInput, Event::kStale,
                             Event::kJump,      Event::kEnableOff, Event::kLoad};

/// A context over the fixture's plant, ticked through the C ABI only, with
/// faults drawn at random (a fixed seed): more often where a rarer
/// transition starts (the tick after a record, an update's second tick).
struct Driver {
  iwpgpe_c_test::Context c;
  std::mt19937 rng;
  iwpgpe_output out{};
  iwpgpe_input last_in{};
  int enable = 1;
  std::vector<std::uint8_t> checkpoint;
  std::map<Transition, std::uint64_t> seen;
  std::uint32_t run_ticks = 0;           // ticks of the phase run so far
  std::uint32_t longest_update = 0;
  std::uint32_t update_runs = 0;
  std::uint32_t rollouts_to_homing = 0;  // rollout runs that ran to their end
  std::uint64_t faults = 0;
  std::uint64_t loads = 0;

  Driver(const iwpgpe_config& cfg, std::uint32_t seed) : c(cfg), rng(seed) {
    checkpoint = c.save();
    out.phase = -1;
  }
  bool chance(double p) { return std::uniform_real_distribution<double>(0, 1)(rng) < p; }

  Event draw_event() {
    double p = 0;
    switch (out.phase) {
      case kH: p = 0.002; break;
      case kRo: p = 0.003; break;
      case kRe: p = 0.3; break;                        // the tick after a record
      case kU: p = run_ticks == 1U ? 0.3 : 0.0; break;  // an update's second tick
      default: break;                                  // none in fault: the re-arm comes
    }
    if (!chance(p)) { return Event::kNone; }
    return kFaults[std::uniform_int_distribution<int>(0, 5)(rng)];
  }

  void step() {
    const int before = out.phase;
    const Event e = draw_event();
    if (e != Event::kNone) { ++faults; }
    iwpgpe_input in = c.plant.input(enable);
    bool advance = true;
    switch (e) {
      case Event::kNone: break;
      case Event::kNonFinite: in.position_rad[1] = NAN; break;
      case Event::kStale:  // the last sample again
        in = last_in;
        advance = false;
        break;
      case Event::kJump:  // 100 periods missed
        c.plant.sequence += 100U;
        in = c.plant.input(enable);
        break;
      case Event::kEnableOff: in.enable = 0; break;
      case Event::kLoad:
        REQUIRE(iwpgpe_load(c.ctx, checkpoint.data(), checkpoint.size()) == IWPGPE_OK);
        ++loads;
        break;
      case Event::kNoInput: break;
    }
    const std::uint32_t updates = out.updates;
    iwpgpe_tick(c.ctx, e == Event::kNoInput ? nullptr : &in, &out);
    if (e != Event::kNoInput) { last_in = in; }
    observe(before);
    if (advance) { c.plant.step(out.torque_Nm); }
    // The operator: enable off for a tick whenever a fault is latched, then on.
    enable = out.phase == kF && enable == 1 ? 0 : 1;
    if (out.phase != kH && out.phase != kRo) { c.reset_plant(); }
    if (out.updates != updates && chance(0.5)) { checkpoint = c.save(); }  // loads go back to varied states
  }

  void observe(int before) {
    REQUIRE(out.phase >= 0);
    REQUIRE(out.phase < IWPGPE_PHASE_COUNT);
    if (before < 0) {
      run_ticks = 1;
      return;
    }
    ++seen[{before, out.phase}];
    if (out.phase == kRo) {
      const std::uint32_t t = before == kRo ? run_ticks : 0U;
      CHECK(out.rollout_tick == t);  // rollout_tick counts 0 .. T-1
    }
    if (before == out.phase) {
      ++run_ticks;
      return;
    }
    // The run of `before` ended after run_ticks ticks.
    if (before == kRo && out.phase == kH) {
      CHECK(run_ticks == c.config.rollout_ticks);
      ++rollouts_to_homing;
    }
    if (before == kRe) { CHECK(run_ticks == 1U); }
    if (before == kU) {
      ++update_runs;
      if (run_ticks > longest_update) { longest_update = run_ticks; }
    }
    run_ticks = 1;
  }
};

}  // namespace

TEST_CASE("the C header's phase transition table is the one this test holds") {
  const std::set<Transition> rows = header_table();
  for (const Transition& t : rows) {
    INFO("in the header, not in this test: " << text(t));
    CHECK(kTable.count(t) == 1U);
  }
  for (const Transition& t : kTable) {
    INFO("in this test, not in the header: " << text(t));
    CHECK(rows.count(t) == 1U);
  }
}

TEST_CASE("every phase transition through the C ABI is a row of the header's table, and every row happens") {
  const int task = GENERATE(IWPGPE_TASK_REACHING, IWPGPE_TASK_CART_POLE);
  const std::uint32_t seed = GENERATE(1U, 2U);
  INFO("task " << task << ", seed " << seed);
  auto d = std::make_unique<Driver>(iwpgpe_c_test::small(task, 8U), seed);
  for (int i = 0; i < 3000000 && !(d->out.updates >= 200U && d->seen.size() >= kTable.size()); ++i) { d->step(); }

  std::ostringstream summary;
  for (const auto& kv : d->seen) { summary << text(kv.first) << ": " << kv.second << "\n"; }
  INFO("transitions seen (" << d->faults << " faults drawn, " << d->loads << " loads, " << d->out.updates
                            << " updates):\n"
                            << summary.str());
  for (const auto& kv : d->seen) {
    INFO("seen, not in the header's table: " << text(kv.first) << " (" << kv.second << " times)");
    CHECK(kTable.count(kv.first) == 1U);
  }
  for (const Transition& t : kTable) {
    INFO("in the header's table, never seen: " << text(t));
    CHECK(d->seen.count(t) == 1U);
  }
  CHECK(d->out.updates >= 200U);
  CHECK(d->rollouts_to_homing >= 400U);
  // "several ticks": an update is no single tick.
  CHECK(d->update_runs >= 200U);
  CHECK(d->longest_update >= 2U);
}
