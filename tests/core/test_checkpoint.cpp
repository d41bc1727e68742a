// Checkpoints: a learner saved and loaded continues exactly as the one that
// saved it; anything else a loader is given is refused with a clear status
// and leaves the learner as it was.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <vector>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/crc32.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"
#include "quadratic_problem.hpp"

using namespace iwpgpe;
using Bytes = std::vector<std::uint8_t>;

namespace {

template <class L>
Bytes save_of(const L& l) {
  Bytes b(L::kCheckpointBytes + 7U, 0xAAU);  // room to spare: save writes exactly kCheckpointBytes
  std::size_t written = 0;
  REQUIRE(l.save(b.data(), b.size(), &written) == Status::kOk);
  REQUIRE(written == L::kCheckpointBytes);
  b.resize(written);
  return b;
}

/// Re-seals a blob after a deliberate edit, so the loader's field checks
/// (not its CRC) are what refuses it.
void reseal(Bytes& b) { checkpoint::seal(b.data(), b.size()); }

template <typename S, int P>
iwpgpe_test::QuadraticProblem<S, P> problem() {
  iwpgpe_test::QuadraticProblem<S, P> q;
  Pcg32 g(5U);
  for (int i = 0; i < P; ++i) { q.optimum(i) = static_cast<S>(2 * g.uniform_closed_open<double>() - 1); }
  return q;
}

/// `rollouts` draw/record pairs with an update whenever one is due.
template <class L, class Q>
void learn(L& l, const Q& q, int rollouts) {
  typename L::Vector theta;
  for (int i = 0; i < rollouts; ++i) {
    if (l.update_due()) { (void)l.update(); }
    REQUIRE(l.draw(theta) == Status::kOk);
    REQUIRE(l.record_return(q(theta)) == Status::kOk);
  }
}

template <class L>
void check_continues_bit_for_bit(const PgpeConfig<typename L::ScalarType>& config) {
  using S = typename L::ScalarType;
  const auto q = problem<S, L::kParams>();
  L original;
  REQUIRE(original.configure(config, L::Vector::Zero(), 17U) == Status::kOk);
  learn(original, q, 37);  // several updates, a ring that has wrapped or not, a half-collected batch
  const Bytes saved = save_of(original);

  L restored;
  REQUIRE(restored.load(saved.data(), saved.size()) == Status::kOk);
  CHECK(save_of(restored) == saved);
  learn(original, q, 41);
  learn(restored, q, 41);
  CHECK(save_of(restored) == save_of(original));
  CHECK(restored.generation() == original.generation());
  CHECK(restored.generation() > 5U);
}

}  // namespace

TEST_CASE("CRC-32 is the IEEE / zlib one", "[checkpoint]") {
  static constexpr std::uint8_t check[] = {'1', '2', '3', '4', '5', '6', '7', '8', '9'};
  STATIC_REQUIRE(crc32(check, 9) == 0xCBF43926U);
  STATIC_REQUIRE(crc32(nullptr, 0) == 0U);
  const std::uint32_t split = crc32_finish(crc32_update(crc32_update(kCrc32Initial, check, 4), check + 4, 5));
  CHECK(split == 0xCBF43926U);
}

TEST_CASE("checkpoint sizes of the robot's learners are fixed and pinned", "[checkpoint]") {
  // The ABI 6 sizes, pinned; a row of IWPGPE_PGPE_TABLE_LATER adds its
  // config bytes (the schema's, derived: a new option needs no edit here),
  // and the state added since (ClipUp's velocity, τ₀, the stall rule) its
  // kLaterStateBytes, pinned here: 3 P scalars + 1 scalar + 9 bytes.
  using F55 = detail::PgpeCheckpoint<PgpeLearner<float, 55, 64>>;
  using D55 = detail::PgpeCheckpoint<PgpeLearner<double, 55, 64>>;
  using F75 = detail::PgpeCheckpoint<PgpeLearner<float, 75, 64>>;
  using D75 = detail::PgpeCheckpoint<PgpeLearner<double, 75, 64>>;
  STATIC_REQUIRE(F55::kLaterStateBytes == 3U * 55U * 4U + 4U + 9U);
  STATIC_REQUIRE(D55::kLaterStateBytes == 3U * 55U * 8U + 8U + 9U);
  STATIC_REQUIRE(F75::kLaterStateBytes == 3U * 75U * 4U + 4U + 9U);
  STATIC_REQUIRE(D75::kLaterStateBytes == 3U * 75U * 8U + 8U + 9U);
  STATIC_REQUIRE(PgpeLearner<float, 55, 64>::kCheckpointBytes == 23339U + F55::kLaterConfigBytes + F55::kLaterStateBytes);
  STATIC_REQUIRE(PgpeLearner<double, 55, 64>::kCheckpointBytes == 46143U + D55::kLaterConfigBytes + D55::kLaterStateBytes);
  STATIC_REQUIRE(PgpeLearner<float, 75, 64>::kCheckpointBytes == 31419U + F55::kLaterConfigBytes + F75::kLaterStateBytes);
  STATIC_REQUIRE(PgpeLearner<double, 75, 64>::kCheckpointBytes == 62303U + D55::kLaterConfigBytes + D75::kLaterStateBytes);
  // The ABI 6 config section: 17 reals, 4 U32, 8 one-byte fields.
  STATIC_REQUIRE(F55::kConfigBytes - F55::kLaterConfigBytes == 17U * 4U + 4U * 4U + 8U);
  STATIC_REQUIRE(D55::kConfigBytes - D55::kLaterConfigBytes == 17U * 8U + 4U * 4U + 8U);
  // A double host checkpoint and a float Cortex-M one differ in the signature.
  STATIC_REQUIRE(!(PgpeLearner<float, 55, 64>::checkpoint_signature() ==
                   PgpeLearner<double, 55, 64>::checkpoint_signature()));
}

TEST_CASE("a loaded PGPE learner continues bit for bit, for every weighting, step rule and exploration option", "[checkpoint]") {
  using L = PgpeLearner<double, 12, 24, 8>;
  PgpeConfig<double> c = L::default_config();
  c.reuse_window = 20;
  SECTION("default (balance heuristic, natural step)") { check_continues_bit_for_bit<L>(c); }
  SECTION("the paper's preset") {
    PgpeConfig<double> p = PgpeConfig<double>::paper();
    check_continues_bit_for_bit<L>(p);
  }
  SECTION("self-normalised, adaptive window, normalised step") {
    c.weighting = Weighting::kSelfNormalized;
    c.window = ReuseWindow::kAdaptiveEss;
    c.step_rule = StepRule::kNormalized;
    check_continues_bit_for_bit<L>(c);
  }
  SECTION("truncated weights, mean baseline, on-policy") {
    c.weighting = Weighting::kTruncated;
    c.baseline = Baseline::kMean;
    check_continues_bit_for_bit<L>(c);
    c.estimator = Estimator::kOnPolicy;
    check_continues_bit_for_bit<L>(c);
  }
  SECTION("symmetric pairs, saved between the two halves of a pair") {
    c.symmetric_sampling = true;
    c.samples_per_update = 6;
    check_continues_bit_for_bit<L>(c);  // 37 rollouts: the save falls mid-pair
  }
  SECTION("every option after ABI 6 on (ClipUp, ranks, the fresh path, shape-only tau, restarts), both steps") {
    PgpeConfig<double> e = PgpeConfig<double>::exercising_later_rows();
    e.reuse_window = 20;
    check_continues_bit_for_bit<L>(e);
    e.step_rule = StepRule::kNatural;
    e.learning_rate = 0.3;
    check_continues_bit_for_bit<L>(e);
  }
  SECTION("float, and without generation storage") {
    check_continues_bit_for_bit<PgpeLearner<float, 12, 24, 8>>(PgpeLearner<float, 12, 24, 8>::default_config());
    check_continues_bit_for_bit<PgpeLearner<double, 12, 24, 0>>(PgpeLearner<double, 12, 24, 0>::default_config());
  }
}

TEST_CASE("a rollout pending at save time is lost and counted, nothing else", "[checkpoint]") {
  using L = PgpeLearner<double, 8, 16>;
  const auto q = problem<double, 8>();
  L l;
  learn(l, q, 3);
  L::Vector theta;
  REQUIRE(l.draw(theta) == Status::kOk);
  const Bytes saved = save_of(l);
  CHECK(l.has_pending());  // saving changes nothing
  L restored;
  REQUIRE(restored.load(saved.data(), saved.size()) == Status::kOk);
  CHECK_FALSE(restored.has_pending());
  CHECK(restored.lost_rollouts() == 1U);
  CHECK(restored.rollouts().size() == 3U);
  CHECK(restored.draw(theta) == Status::kOk);
  // Loading over a learner with a pending draw drops that draw.
  REQUIRE(l.load(saved.data(), saved.size()) == Status::kOk);
  CHECK_FALSE(l.has_pending());
}

TEST_CASE("a loaded REINFORCE learner continues bit for bit", "[checkpoint]") {
  using L = ReinforceLearner<double, 3, 2, 8>;
  L a;
  REQUIRE(a.configure(ReinforceConfig<double>{}, L::Vector::Constant(0.1), 9U) == Status::kOk);
  const auto run = [](L& l, int rollouts) {
    L::Vector theta;
    L::Features phi;
    L::Action u;
    for (int n = 0; n < rollouts; ++n) {
      if (l.update_due()) { (void)l.update(); }
      REQUIRE(l.draw(theta) == Status::kOk);
      double ret = 0;
      for (int t = 0; t < 20; ++t) {
        phi << std::sin(0.1 * t), std::cos(0.1 * t), 1.0;
        REQUIRE(l.act(phi, u) == Status::kOk);
        ret -= (u - L::Action(0.5, -0.25)).squaredNorm();
      }
      REQUIRE(l.record_return(ret) == Status::kOk);
    }
  };
  run(a, 13);
  const Bytes saved = save_of(a);
  L b;
  REQUIRE(b.load(saved.data(), saved.size()) == Status::kOk);
  CHECK(save_of(b) == saved);
  run(a, 11);
  run(b, 11);
  CHECK(save_of(b) == save_of(a));
  CHECK(b.generation() >= 4U);

  // An open rollout is lost and counted.
  L::Vector theta;
  REQUIRE(a.draw(theta) == Status::kOk);
  const Bytes mid = save_of(a);
  REQUIRE(b.load(mid.data(), mid.size()) == Status::kOk);
  CHECK_FALSE(b.in_rollout());
  CHECK(b.lost_rollouts() == 1U);
}

TEST_CASE("a checkpoint that is not this learner's is refused with its reason, the learner untouched",
          "[checkpoint]") {
  using L = PgpeLearner<double, 8, 16, 4>;
  const auto q = problem<double, 8>();
  L donor;
  learn(donor, q, 23);
  const Bytes good = save_of(donor);
  L victim;
  learn(victim, problem<double, 8>(), 7);
  const Bytes before = save_of(victim);
  const auto refused = [&](const Bytes& b, Status expected) {
    CHECK(L::check_checkpoint(b.data(), b.size()) == expected);
    CHECK(victim.load(b.data(), b.size()) == expected);
    CHECK(save_of(victim) == before);
  };

  SECTION("too short, at every length") {
    for (std::size_t n = 0; n < good.size(); n += (n < 64U ? 1U : 97U)) {
      const Bytes cut(good.begin(), good.begin() + static_cast<std::ptrdiff_t>(n));
      CHECK(victim.load(cut.data(), cut.size()) == Status::kTruncated);
    }
    CHECK(victim.load(nullptr, good.size()) == Status::kTruncated);
    CHECK(save_of(victim) == before);
  }
  SECTION("every single-bit flip") {
    for (std::size_t i = 0; i < good.size(); i += 3U) {
      Bytes b = good;
      b[i] = static_cast<std::uint8_t>(b[i] ^ (1U << (i % 8U)));
      CHECK(victim.load(b.data(), b.size()) != Status::kOk);
    }
    CHECK(save_of(victim) == before);
  }
  SECTION("wrong magic, version, shape") {
    Bytes b = good;
    b[0] = 'X';
    refused(b, Status::kCorruptData);
    b = good;
    b[4] = static_cast<std::uint8_t>(checkpoint::kFormatVersion + 1U);  // a later format
    b[5] = static_cast<std::uint8_t>((checkpoint::kFormatVersion + 1U) >> 8U);
    refused(b, Status::kVersionMismatch);
    b = good;
    b[4] = 2;  // the format whose counter block was sized by the Status enum: a version, not corrupt
    refused(b, Status::kVersionMismatch);
    b = good;
    b[4] = 1;  // the format before the recursive step: refused as a version, not as corrupt
    refused(b, Status::kVersionMismatch);
    const Bytes f = save_of(PgpeLearner<float, 8, 16, 4>{});
    refused(f, Status::kShapeMismatch);  // float into double
    refused(save_of(PgpeLearner<double, 9, 16, 4>{}), Status::kShapeMismatch);
    refused(save_of(PgpeLearner<double, 8, 32, 4>{}), Status::kShapeMismatch);
    refused(save_of(ReinforceLearner<double, 4, 2, 16>{}), Status::kShapeMismatch);
  }
  SECTION("resealed content out of range or inconsistent") {
    constexpr std::size_t kConfig = checkpoint::kHeaderBytes;
    // The config section first (the later rows at its end), then eta and tau.
    constexpr std::size_t kRho = kConfig + detail::PgpeCheckpoint<L>::kConfigBytes;
    STATIC_REQUIRE(detail::PgpeCheckpoint<L>::kConfigBytes - detail::PgpeCheckpoint<L>::kLaterConfigBytes ==
                   24U + 17U * 8U);
    constexpr std::size_t kPath = kRho + 2U * 8U * 8U;
    // ClipUp's velocity, τ₀, the stall rule's best mean, best return, flag, counters.
    constexpr std::size_t kLater = kPath + 2U * 8U * 8U;
    constexpr std::size_t kRng = kLater + detail::PgpeCheckpoint<L>::kLaterStateBytes;
    const auto edited = [&](std::size_t at, const void* value, std::size_t n) {
      Bytes b = good;
      std::memcpy(b.data() + at, value, n);
      reseal(b);
      return b;
    };
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double huge = 1e300;
    const std::uint8_t two = 2;
    const std::uint8_t bad_enum = 9;
    const std::uint32_t zero = 0;
    const std::uint64_t even = 2;
    refused(edited(kRho, &nan, 8), Status::kCorruptData);                   // η₀ NaN
    refused(edited(kRho + 8U * 8U, &huge, 8), Status::kCorruptData);        // τ₀ above max_stddev
    refused(edited(kConfig, &zero, 4), Status::kCorruptData);               // N = 0
    refused(edited(kConfig + 8U + 32U, &bad_enum, 1), Status::kCorruptData);// estimator 9
    refused(edited(kConfig + 8U + 32U + 5U + 16U, &two, 1), Status::kCorruptData);  // bool 2
    refused(edited(kRng + 8U, &even, 8), Status::kCorruptData);             // PCG increment even
    refused(edited(kPath, &nan, 8), Status::kCorruptData);                  // step path NaN
    refused(edited(kPath + 8U * 8U, &nan, 8), Status::kCorruptData);        // previous step NaN
    refused(edited(kLater, &nan, 8), Status::kCorruptData);                 // ClipUp velocity NaN
    const double tiny = 1e-300;
    refused(edited(kLater + 8U * 8U, &tiny, 8), Status::kCorruptData);      // τ₀ below the floor
    refused(edited(kLater + 2U * 8U * 8U, &nan, 8), Status::kCorruptData);  // best mean NaN
    refused(edited(kLater + 3U * 8U * 8U, &nan, 8), Status::kCorruptData);  // best return NaN
    refused(edited(kLater + 3U * 8U * 8U + 8U, &two, 1), Status::kCorruptData);  // has-best bool 2
    const std::uint32_t many = 17;
    refused(edited(kConfig + 8U + 32U + 5U + 16U + 2U + 32U, &many, 4), Status::kCorruptData);  // K = 17
    const std::size_t ring = kRng + 25U + 8U + (1U + 64U) + 4U + checkpoint::kCountersBytes;
    const std::uint16_t too_many = 17;
    refused(edited(ring, &too_many, 2), Status::kCorruptData);              // ring size > capacity
    refused(edited(ring + 2U, &nan, 8), Status::kCorruptData);              // θ of the oldest record
    // The offsets above are the ones the loader reads: a benign edit at the
    // same place loads, and shows up.
    const double edited_return = 123.0;
    Bytes benign = edited(ring + 2U + 8U * 8U, &edited_return, 8);
    REQUIRE(victim.load(benign.data(), benign.size()) == Status::kOk);
    CHECK(victim.rollouts().oldest(0)->return_value == 123.0);
    REQUIRE(victim.load(before.data(), before.size()) == Status::kOk);
    Bytes wrong_total = good;
    wrong_total[16] = static_cast<std::uint8_t>(wrong_total[16] + 1U);
    reseal(wrong_total);
    refused(wrong_total, Status::kCorruptData);
  }
  SECTION("the intact checkpoint loads, extra bytes after it are ignored") {
    Bytes longer = good;
    longer.push_back(0x55U);
    CHECK(victim.load(longer.data(), longer.size()) == Status::kOk);
    CHECK(save_of(victim) == good);
  }
}

TEST_CASE("the checkpoint's counter block has a fixed size: another number of statuses is a version mismatch",
          "[checkpoint]") {
  STATIC_REQUIRE(checkpoint::kCountersBytes == 1U + 4U * 32U);
  std::uint8_t buf[checkpoint::kCountersBytes] = {};
  StatusCounters c;
  (void)c.note(Status::kOk);
  (void)c.note(Status::kDriveMismatch);
  checkpoint::Writer w(buf, sizeof buf);
  checkpoint::write_counters(w, c);
  CHECK(buf[0] == kStatusCount);
  const auto read = [&](std::uint32_t (&counts)[kStatusCount]) {
    checkpoint::Reader r(buf, sizeof buf);
    return checkpoint::read_counters(r, counts);
  };
  std::uint32_t counts[kStatusCount] = {};
  REQUIRE(read(counts) == Status::kOk);
  CHECK(counts[static_cast<std::size_t>(Status::kDriveMismatch)] == 1U);
  CHECK(counts[0] == 1U);
  // A library with fewer or more codes wrote it: a version, not corrupt
  // (a loaded file saves back to the same bytes, so it cannot be taken in).
  buf[0] = static_cast<std::uint8_t>(kStatusCount - 1U);
  buf[1 + 4 * (kStatusCount - 1U)] = 0;  // its unused slot is zero
  CHECK(read(counts) == Status::kVersionMismatch);
  buf[0] = static_cast<std::uint8_t>(kStatusCount + 1U);
  CHECK(read(counts) == Status::kVersionMismatch);
  // A non-zero unused slot, or a count beyond the block: corrupt.
  buf[0] = static_cast<std::uint8_t>(kStatusCount);
  buf[1 + 4 * 31] = 1;
  CHECK(read(counts) == Status::kCorruptData);
  buf[1 + 4 * 31] = 0;
  buf[0] = 33;
  CHECK(read(counts) == Status::kCorruptData);
}

TEST_CASE("checkpoint writer: integers and reals as little-endian bytes, the bulk form as element by element") {
  // The byte table by hand: 1.0f = 0x3F800000, -2.5 = 0xC004000000000000.
  std::uint8_t out[64];
  std::memset(out, 0xEE, sizeof out);
  checkpoint::Writer w(out, sizeof out);
  w.u8(0x12U);
  w.u16(0x3456U);
  w.u32(0x789ABCDEU);
  w.u64(0x0102030405060708ULL);
  w.real(1.0F);
  const float f3[3] = {1.0F, -0.0F, 3.0F};
  const auto fv = [&f3](int i) { return f3[i]; };  // anything with operator()(int)
  w.reals(fv, 3);
  const auto dv = [](int) { return -2.5; };
  w.reals(dv, 1);
  w.boolean(true);
  REQUIRE(w.ok());
  const std::uint8_t expected[] = {0x12, 0x56, 0x34, 0xDE, 0xBC, 0x9A, 0x78, 0x08, 0x07, 0x06, 0x05, 0x04, 0x03,
                                   0x02, 0x01, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x80, 0x3F, 0x00, 0x00, 0x00,
                                   0x80, 0x00, 0x00, 0x40, 0x40, 0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x04, 0xC0,
                                   0x01};
  CHECK(w.position() == sizeof expected);
  CHECK(std::memcmp(out, expected, sizeof expected) == 0);
  CHECK(out[sizeof expected] == 0xEE);
  // A bulk write past the end writes nothing and fails the writer.
  checkpoint::Writer small(out, 6);
  small.reals(fv, 2);
  CHECK_FALSE(small.ok());
  CHECK(out[0] == 0x12);
}
