// fuzz_checkpoint_load — the checkpoint loaders (iwpgpe/checkpoint.hpp):
// PgpeLearner::load, ReinforceLearner::load and the C ABI's iwpgpe_load, fed
// raw bytes (the framing checks) and valid blobs with the fuzzer's mutations
// and a recomputed CRC (the semantic checks). Asserted for every blob:
//  - the status is one of the documented ones, and the framing checks give
//    exactly what the format comment's order prescribes (header length,
//    magic, version, signature, total size, then too few bytes, reserved
//    field, CRC), from an independent reading of the header; past the
//    framing only kOk or kCorruptData; check_checkpoint() agrees with load();
//  - a refused blob leaves the learner byte for byte as it was (its whole
//    object representation; through the C ABI: its checkpoint and every
//    observable count);
//  - an accepted blob: save() gives back exactly the bytes loaded (the
//    format is canonical) and a fresh learner loading them saves the same;
//    both then draw, record and update in lockstep to identical states
//    (the loaded state determines the future), every status documented,
//    every value finite, τ / σ inside the configured bounds, and the result
//    is again a valid checkpoint. Through the C ABI the context is disarmed
//    (FAULT, DISABLED) and goes on ticking inside its limits.
// Input format: checkpoint_format.hpp; the bases: checkpoint_bases.hpp.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <vector>

#include "checkpoint_bases.hpp"
#include "checkpoint_format.hpp"
#include "fuzz_support.hpp"
#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/crc32.hpp"
#include "iwpgpe_c/iwpgpe.h"
#include "../support/c_output_limits.hpp"

namespace {

namespace fmt = iwpgpe::fuzz::checkpoint_format;
namespace bases = iwpgpe::fuzz::checkpoint_bases;
using bases::Bytes;
using iwpgpe::Status;
using iwpgpe::fuzz::Reader;

// ---- the framing, read independently from checkpoint.hpp's comment ----------------

std::uint32_t le32(const std::uint8_t* p) {
  return static_cast<std::uint32_t>(p[0]) | (static_cast<std::uint32_t>(p[1]) << 8U) |
         (static_cast<std::uint32_t>(p[2]) << 16U) | (static_cast<std::uint32_t>(p[3]) << 24U);
}
unsigned le16(const std::uint8_t* p) { return static_cast<unsigned>(p[0] | (p[1] << 8)); }

/// What the framing checks must answer for `size` bytes, given a valid blob
/// `valid` of this learner (its signature bytes 6..15 and its size).
Status expected_framing(const std::uint8_t* data, std::size_t size, const Bytes& valid) {
  const std::size_t total = valid.size();
  if (data == nullptr || size < 24U) { return Status::kTruncated; }
  if (le32(data) != 0x43505749U) { return Status::kCorruptData; }
  if (le16(data + 4) != iwpgpe::checkpoint::kFormatVersion) { return Status::kVersionMismatch; }
  if (std::memcmp(data + 6, valid.data() + 6, 10) != 0) { return Status::kShapeMismatch; }
  if (le32(data + 16) != total) { return Status::kCorruptData; }
  if (size < total) { return Status::kTruncated; }
  if (le32(data + 20) != 0U) { return Status::kCorruptData; }
  if (le32(data + total - 4U) != iwpgpe::crc32(data, total - 4U)) { return Status::kCorruptData; }
  return Status::kOk;
}

bool documented_load_status(Status s) {
  return s == Status::kOk || s == Status::kTruncated || s == Status::kCorruptData || s == Status::kVersionMismatch ||
         s == Status::kShapeMismatch;
}

/// The base blob's header is the documented one.
void check_header(const Bytes& b, unsigned kind, unsigned scalar_bytes, unsigned d0, unsigned d1, unsigned capacity,
                  unsigned generations) {
  IWPGPE_FUZZ_CHECK(b.size() >= 28U);
  IWPGPE_FUZZ_CHECK(le32(b.data()) == 0x43505749U && std::memcmp(b.data(), "IWPC", 4) == 0);
  IWPGPE_FUZZ_CHECK(le16(b.data() + 4) == iwpgpe::checkpoint::kFormatVersion && b[6] == kind && b[7] == scalar_bytes);
  IWPGPE_FUZZ_CHECK(le16(b.data() + 8) == d0 && le16(b.data() + 10) == d1 && le16(b.data() + 12) == capacity &&
                    le16(b.data() + 14) == generations);
  IWPGPE_FUZZ_CHECK(le32(b.data() + 16) == b.size() && le32(b.data() + 20) == 0U);
  IWPGPE_FUZZ_CHECK(le32(b.data() + b.size() - 4U) == iwpgpe::crc32(b.data(), b.size() - 4U));
}

// ---- the blob under test ------------------------------------------------------------

/// The bytes to load, in a heap block of exactly their size (ASan sees any
/// read past it), built from the input according to the mode.
struct Blob {
  std::unique_ptr<std::uint8_t[]> bytes;
  std::size_t size = 0;
  const std::uint8_t* data() const { return bytes.get(); }
};

void seal_if_whole(Blob& b, std::size_t total) {
  if (b.size >= total) {
    const std::uint32_t crc = iwpgpe::crc32(b.data(), total - 4U);
    for (unsigned i = 0; i < 4U; ++i) { b.bytes[total - 4U + i] = static_cast<std::uint8_t>(crc >> (8U * i)); }
  }
}

Blob make_blob(unsigned mode, const std::uint8_t* rest, std::size_t rest_size, const Bytes& base) {
  Blob b;
  if (mode == fmt::kModeRaw || mode == fmt::kModeBlobCrcFixed) {
    b.size = rest_size;
    b.bytes.reset(new std::uint8_t[rest_size == 0 ? 1U : rest_size]);
    if (rest_size > 0) { std::memcpy(b.bytes.get(), rest, rest_size); }
    if (mode == fmt::kModeBlobCrcFixed) { seal_if_whole(b, base.size()); }
    return b;
  }
  Reader r(rest, rest_size);
  const std::size_t total = base.size();
  switch (r.u8() % 4U) {
    case fmt::kSizeTruncated: b.size = r.u16() % total; break;
    case fmt::kSizeExtended: b.size = total + 1U + r.u8(); break;
    default: b.size = total; break;
  }
  b.bytes.reset(new std::uint8_t[b.size == 0 ? 1U : b.size]);
  for (std::size_t i = 0; i < b.size; ++i) { b.bytes[i] = i < total ? base[i] : std::uint8_t{0xA5}; }
  while (!r.empty() && b.size > 0) {
    const std::size_t offset = (r.u16() | (static_cast<std::size_t>(r.u8()) << 16U)) % total;
    const std::size_t length = 1U + r.u8() % 16U;
    for (std::size_t i = 0; i < length; ++i) {
      const std::uint8_t v = r.u8();
      if (offset + i < b.size) { b.bytes[offset + i] = v; }
    }
  }
  if (mode == fmt::kModePatchCrcFixed) { seal_if_whole(b, total); }
  return b;
}

// ---- C++ learners -------------------------------------------------------------------

template <class V>
bool finite(const V& v) {
  return v.allFinite();
}

/// N + 2 steps of a loaded learner: the updates that fall due (every status
/// documented, the exploration bounds kept: bounds_ok()), and step() for the
/// rest, which returns false to end the run early (then without the final
/// bounds check). PGPE and REINFORCE differ only in bounds_ok and step.
template <class L, class BoundsOk, class Step>
void run_steps(L& l, const BoundsOk& bounds_ok, const Step& step) {
  const int steps = static_cast<int>(l.config().samples_per_update) + 2;
  for (int i = 0; i < steps; ++i) {
    if (l.update_due()) {
      typename L::Report report;
      const Status s = l.update(&report);
      IWPGPE_FUZZ_CHECK(s == Status::kOk || s == Status::kDegenerateUpdate || s == Status::kNonFiniteUpdate);
      IWPGPE_FUZZ_CHECK(report.status == s && bounds_ok() && !l.update_due());
      continue;
    }
    if (!step()) { return; }
  }
  IWPGPE_FUZZ_CHECK(bounds_ok());
}

/// PGPE: N + 2 draw/record steps with the updates that fall due. Every
/// status documented, every value finite, τ within its bounds.
template <typename S, int P, std::size_t C, std::size_t G>
void use(iwpgpe::PgpeLearner<S, P, C, G>& l) {
  using L = iwpgpe::PgpeLearner<S, P, C, G>;
  typename L::Vector theta;
  const auto tau_ok = [&l] {
    return finite(l.mean()) && finite(l.stddev()) && (l.stddev().array() >= l.config().min_stddev).all() &&
           (l.stddev().array() <= l.config().max_stddev).all();
  };
  IWPGPE_FUZZ_CHECK(tau_ok() && !l.has_pending());
  run_steps(l, tau_ok, [&l, &theta] {
    const Status s = l.draw(theta);
    if (s == Status::kNonFiniteUpdate) {  // η + τz overflowed: nothing pending, θ = η
      IWPGPE_FUZZ_CHECK(!l.has_pending() && theta == l.mean());
      return false;
    }
    IWPGPE_FUZZ_CHECK(s == Status::kOk && finite(theta) && l.has_pending());
    IWPGPE_FUZZ_CHECK(l.record_return(bases::objective(theta)) == Status::kOk && !l.has_pending());
    return true;
  });
}

/// REINFORCE: the same with 3-tick rollouts.
template <typename S, int F, int A, std::size_t B>
void use(iwpgpe::ReinforceLearner<S, F, A, B>& l) {
  using L = iwpgpe::ReinforceLearner<S, F, A, B>;
  typename L::Vector theta;
  const auto sigma_ok = [&l] {
    return finite(l.mean()) && finite(l.action_stddev()) &&
           (l.action_stddev().array() >= l.config().min_action_stddev).all() &&
           (l.action_stddev().array() <= l.config().max_action_stddev).all();
  };
  IWPGPE_FUZZ_CHECK(sigma_ok() && !l.in_rollout());
  run_steps(l, sigma_ok, [&l, &theta] {
    IWPGPE_FUZZ_CHECK(l.draw(theta) == Status::kOk && theta == l.mean() && l.in_rollout());
    const S r = bases::reinforce_rollout(l, 3);
    const Status s = l.record_return(r);
    // A score that overflowed (a huge σ or Θ) is refused; the rollout stays open.
    IWPGPE_FUZZ_CHECK(s == Status::kOk || s == Status::kNonFiniteInput);
    if (s != Status::kOk) { IWPGPE_FUZZ_CHECK(l.discard_pending() == Status::kOk); }
    IWPGPE_FUZZ_CHECK(!l.in_rollout());
    return true;
  });
}

/// The object representation of a learner, for "changed nothing".
template <class L>
Bytes object_bytes(const L& l) {
  Bytes b(sizeof(L));
  std::memcpy(b.data(), static_cast<const void*>(&l), sizeof(L));
  return b;
}

template <class L>
struct Case {
  /// The base blobs (the base states with seed 1), built once per process.
  struct State {
    Bytes blob[fmt::kBaseCount];
  };
  static State& state() {
    static State* s = [] {
      auto* st = new State;
      L* l = new L;
      for (int b = 0; b < fmt::kBaseCount; ++b) {
        bases::make_state(*l, b, 1U);
        st->blob[b] = bases::save_of(*l);
        IWPGPE_FUZZ_CHECK(st->blob[b].size() == L::kCheckpointBytes);
        const auto sig = L::checkpoint_signature();
        check_header(st->blob[b], static_cast<unsigned>(sig.kind), sizeof(typename L::ScalarType), sig.dimension0,
                     sig.dimension1, sig.capacity, sig.generation_capacity);
      }
      delete l;
      return st;
    }();
    return *s;
  }

  static void run(unsigned mode, int base, const std::uint8_t* rest, std::size_t rest_size) {
    State& st = state();
    const Blob blob = make_blob(mode, rest, rest_size, st.blob[base]);
    // The learner loaded into: the same kind of state from another seed
    // (so that an accepted load is visible), a draw pending in base 0.
    static L* target = new L;
    static L* fresh = new L;
    bases::make_state(*target, base, 99U);
    const Bytes before_save = bases::save_of(*target);
    const Bytes before_object = object_bytes(*target);

    const Status framing = expected_framing(blob.data(), blob.size, st.blob[base]);
    const Status checked = L::check_checkpoint(blob.data(), blob.size);
    const Status s = target->load(blob.data(), blob.size);
    IWPGPE_FUZZ_CHECK(documented_load_status(s) && checked == s);
    // With the framing intact, the content decides: ok, corrupt, or a counter
    // block written by a library with more status codes (a version).
    IWPGPE_FUZZ_CHECK(framing == Status::kOk
                          ? (s == Status::kOk || s == Status::kCorruptData || s == Status::kVersionMismatch)
                          : s == framing);
    if (mode == fmt::kModePatch && framing == Status::kOk) {
      // Without a recomputed CRC, only an unchanged blob passes the framing.
      IWPGPE_FUZZ_CHECK(std::memcmp(blob.data(), st.blob[base].data(), L::kCheckpointBytes) == 0);
    }
    if (s != Status::kOk) {
      IWPGPE_FUZZ_CHECK(object_bytes(*target) == before_object);
      IWPGPE_FUZZ_CHECK(bases::save_of(*target) == before_save);
      return;
    }
    // Canonical: saving gives back exactly what was loaded.
    const Bytes loaded(blob.data(), blob.data() + L::kCheckpointBytes);
    IWPGPE_FUZZ_CHECK(bases::save_of(*target) == loaded);
    bases::make_state(*fresh, 2, 7U);
    IWPGPE_FUZZ_CHECK(fresh->load(loaded.data(), loaded.size()) == Status::kOk);
    IWPGPE_FUZZ_CHECK(bases::save_of(*fresh) == loaded);
    // Usable, and the loaded state alone decides what follows.
    use(*target);
    use(*fresh);
    const Bytes after = bases::save_of(*target);
    IWPGPE_FUZZ_CHECK(after.size() == L::kCheckpointBytes && bases::save_of(*fresh) == after);
    IWPGPE_FUZZ_CHECK(L::check_checkpoint(after.data(), after.size()) == Status::kOk);
  }
};

// ---- the C ABI ------------------------------------------------------------------------

iwpgpe_storage g_scratch;  // builds the bases
iwpgpe_storage g_target;   // the context loaded into

struct AbiBases {
  Bytes before[2][fmt::kBaseCount];  // the pre-load learner states (seed 99)
  Bytes blob[2][fmt::kBaseCount];    // the base blobs (seed 1)
};

AbiBases& abi_bases() {
  static AbiBases* a = [] {
    auto* s = new AbiBases;
    for (int task = 0; task < 2; ++task) {
      for (int b = 0; b < fmt::kBaseCount; ++b) {
        iwpgpe_context* base = bases::make_abi_state(g_scratch, task, b, 1U);
        IWPGPE_FUZZ_CHECK(base != nullptr);
        s->blob[task][b] = bases::abi_save_of(base, task);
        iwpgpe_context* before = bases::make_abi_state(g_scratch, task, b, 99U);
        IWPGPE_FUZZ_CHECK(before != nullptr);
        s->before[task][b] = bases::abi_save_of(before, task);
        IWPGPE_FUZZ_CHECK(s->blob[task][b].size() == iwpgpe_checkpoint_size(task));
        check_header(s->blob[task][b], 1U, 4U, task == 0 ? IWPGPE_REACHING_PARAMS : IWPGPE_CART_POLE_PARAMS, 0U,
                     IWPGPE_RING_CAPACITY, IWPGPE_GENERATION_CAPACITY);
      }
    }
    return s;
  }();
  return *a;
}

/// Everything a caller can observe of a context without ticking it.
struct AbiView {
  Bytes checkpoint;
  std::uint32_t counts[IWPGPE_STATUS_COUNT] = {};
  std::uint32_t discarded = 0;
  float last_return = 0;
  float theta[IWPGPE_MAX_PARAMS] = {};
  bool operator==(const AbiView& o) const {
    return checkpoint == o.checkpoint && std::memcmp(counts, o.counts, sizeof counts) == 0 &&
           discarded == o.discarded && std::memcmp(&last_return, &o.last_return, sizeof last_return) == 0 &&
           std::memcmp(theta, o.theta, sizeof theta) == 0;
  }
};

AbiView view_of(const iwpgpe_context* ctx, int task) {
  AbiView v;
  v.checkpoint = bases::abi_save_of(ctx, task);
  for (int s = 0; s < IWPGPE_STATUS_COUNT; ++s) { v.counts[s] = iwpgpe_status_count(ctx, s); }
  v.discarded = iwpgpe_discarded_rollouts(ctx);
  v.last_return = iwpgpe_last_return(ctx);
  (void)iwpgpe_mean(ctx, v.theta, IWPGPE_MAX_PARAMS);
  return v;
}

bool within(const iwpgpe_config& c, const iwpgpe_output& o) {
  return iwpgpe_test::c_output_within_limits(c, o) && o.phase >= 0 && o.phase < IWPGPE_PHASE_COUNT && o.status >= 0 && o.status < IWPGPE_STATUS_COUNT;
}

/// The C ABI's save / size entry points with odd arguments.
void abi_extras(const iwpgpe_context* ctx, int task, Reader& r) {
  const std::size_t n = iwpgpe_checkpoint_size(task);
  const int any_task = r.i32();
  const std::size_t any_size = iwpgpe_checkpoint_size(any_task);
  IWPGPE_FUZZ_CHECK(any_size == (any_task == IWPGPE_TASK_REACHING    ? std::size_t{IWPGPE_REACHING_CHECKPOINT_SIZE}
                                 : any_task == IWPGPE_TASK_CART_POLE ? std::size_t{IWPGPE_CART_POLE_CHECKPOINT_SIZE}
                                                                     : 0U));
  IWPGPE_FUZZ_CHECK(n <= IWPGPE_CHECKPOINT_SIZE);
  Bytes buffer(n + 16U, 0x5A);
  std::size_t written = 12345;
  const std::size_t capacity = r.u16() % (n + 16U);
  const int s = iwpgpe_save(ctx, buffer.data(), capacity, &written);
  if (capacity < n) {
    IWPGPE_FUZZ_CHECK(s == IWPGPE_TRUNCATED && written == 0U);
    for (std::uint8_t x : buffer) { IWPGPE_FUZZ_CHECK(x == 0x5A); }
  } else {
    IWPGPE_FUZZ_CHECK(s == IWPGPE_OK && written == n);
    for (std::size_t i = n; i < buffer.size(); ++i) { IWPGPE_FUZZ_CHECK(buffer[i] == 0x5A); }
  }
  written = 12345;
  IWPGPE_FUZZ_CHECK(iwpgpe_save(ctx, nullptr, n, &written) == IWPGPE_TRUNCATED && written == 0U);
  IWPGPE_FUZZ_CHECK(iwpgpe_save(ctx, buffer.data(), n, nullptr) == IWPGPE_OK);
  written = 12345;
  IWPGPE_FUZZ_CHECK(iwpgpe_save(nullptr, buffer.data(), n, &written) == IWPGPE_INVALID_CONFIG && written == 0U);
  IWPGPE_FUZZ_CHECK(iwpgpe_load(nullptr, buffer.data(), n) == IWPGPE_INVALID_CONFIG);
}

void run_abi(int task, unsigned mode, int base, bool extras, const std::uint8_t* rest, std::size_t rest_size) {
  AbiBases& a = abi_bases();
  const Bytes& valid = a.blob[task][base];
  Reader extra_reader(rest, rest_size);
  // The context loaded into: the pre-load learner state, armed, 60 ticks
  // into homing / a trial (so that the load has a trial to discard).
  const iwpgpe_config c = bases::abi_config(task, base, 99U);
  iwpgpe_context* ctx = nullptr;
  IWPGPE_FUZZ_CHECK(iwpgpe_init(&g_target, sizeof g_target, &c, &ctx) == IWPGPE_OK);
  IWPGPE_FUZZ_CHECK(iwpgpe_load(ctx, a.before[task][base].data(), a.before[task][base].size()) == IWPGPE_OK);
  std::uint32_t sequence = 0;
  double time_s = 0;
  bases::abi_run(ctx, c, 60, sequence, time_s);
  if (extras) {
    // The extras read from the front of the input; the blob is built from all of it.
    abi_extras(ctx, task, extra_reader);
  }
  const Blob blob = make_blob(mode, rest, rest_size, valid);
  const AbiView before = view_of(ctx, task);

  const Status framing = expected_framing(blob.data(), blob.size, valid);
  const int s = iwpgpe_load(ctx, blob.data(), blob.size);
  IWPGPE_FUZZ_CHECK(documented_load_status(static_cast<Status>(s)));
  IWPGPE_FUZZ_CHECK(framing == Status::kOk
                        ? (s == IWPGPE_OK || s == IWPGPE_CORRUPT_DATA || s == IWPGPE_VERSION_MISMATCH)
                        : s == static_cast<int>(framing));
  iwpgpe_output out;
  iwpgpe_input in;
  std::memset(&in, 0, sizeof in);
  if (s != IWPGPE_OK) {
    // Unchanged and still running, but for the refusal's count (iwpgpe.h).
    AbiView expected = before;
    if (s >= 0 && s < IWPGPE_STATUS_COUNT && expected.counts[s] != UINT32_MAX) { ++expected.counts[s]; }
    IWPGPE_FUZZ_CHECK(view_of(ctx, task) == expected);
    return;
  }
  const Bytes loaded(blob.data(), blob.data() + valid.size());
  IWPGPE_FUZZ_CHECK(bases::abi_save_of(ctx, task) == loaded);
  // Disarmed: the next tick, whatever its input, runs in FAULT; then it re-arms,
  // homes and runs trials inside the limits.
  in.sequence = ++sequence;
  time_s += static_cast<double>(c.period_s);
  in.timestamp_s = time_s;
  for (int j = 0; j < IWPGPE_JOINTS; ++j) { in.position_rad[j] = c.start_posture_rad[j]; }
  in.enable = 1;
  iwpgpe_tick(ctx, &in, &out);
  IWPGPE_FUZZ_CHECK(out.phase == IWPGPE_PHASE_FAULT && out.fault_reason == IWPGPE_DISABLED && within(c, out));
  bases::abi_run(ctx, c, 200, sequence, time_s);
  for (int k = 0; k < 3; ++k) {
    in.sequence = ++sequence;
    time_s += static_cast<double>(c.period_s);
    in.timestamp_s = time_s;
    iwpgpe_tick(ctx, &in, &out);
    IWPGPE_FUZZ_CHECK(within(c, out));
  }
  const Bytes after = bases::abi_save_of(ctx, task);
  IWPGPE_FUZZ_CHECK(after.size() == valid.size());
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) { return 0; }
  const std::uint8_t setup = data[0];
  const unsigned mode = (setup >> 3U) & 3U;
  const int base = ((setup >> 5U) & 3U) % fmt::kBaseCount;
  const bool extras = (setup & 0x80U) != 0;
  const std::uint8_t* rest = data + 1;
  const std::size_t rest_size = size - 1U;
  switch (setup & 7U) {
    case 0: Case<bases::PgpeFloat>::run(mode, base, rest, rest_size); break;
    case 1: Case<bases::PgpeDouble>::run(mode, base, rest, rest_size); break;
    case 2: Case<bases::PgpeNoGenerations>::run(mode, base, rest, rest_size); break;
    case 3: Case<bases::PgpeSmall>::run(mode, base, rest, rest_size); break;
    case 4: Case<bases::ReinforceFloat>::run(mode, base, rest, rest_size); break;
    case 5: Case<bases::ReinforceSmall>::run(mode, base, rest, rest_size); break;
    case 6: run_abi(IWPGPE_TASK_REACHING, mode, base, extras, rest, rest_size); break;
    default: run_abi(IWPGPE_TASK_CART_POLE, mode, base, extras, rest, rest_size); break;
  }
  return 0;
}
