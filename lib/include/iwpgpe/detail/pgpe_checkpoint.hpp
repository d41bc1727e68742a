// iwpgpe/detail/pgpe_checkpoint.hpp — PgpeLearner's state in the checkpoint
// format of iwpgpe/checkpoint.hpp. Not a public interface: use
// PgpeLearner::save() / load() / check_checkpoint().
//
// Payload after the 24-byte header, in order (S = bytes per scalar, P, C =
// ring capacity, G = generation capacity):
//   config        the rows of iwpgpe/pgpe_schema.h by their slot column:
//                 2 u32 (N, N'), 4 S (ε, τ₀, τ_min, τ_max), 5 u8 (estimator,
//                 weighting, baseline, step rule, window), 2 S (ESS fraction,
//                 truncation), 2 bool (symmetric, learn τ), 4 S (ε_τ,
//                 max Δlog τ, max KL, min ESS), 2 u32 (K, max backtracks),
//                 1 bool (scale τ₀), 7 S (inner ESS fraction, ESS rate
//                 exponent, path rate, path gain, τ₀ scales of positions,
//                 velocities, bias)                              24 + 17 S
//   ρ             η[P], τ[P]                                    2 P S
//   step path     s[P], previous Δη/τ [P]                       2 P S
//   ClipUp, τ₀    velocity v[P], τ₀[P]                          2 P S
//   stall rule    best mean[P], best return S, has best bool,
//                 updates since best u32, restarts u32          P S + S + 9
//   generator     PCG32 state u64, increment u64, cached normal S, bool 17 + S
//   progress      generation u32, rollouts since update u32      8
//   pair          mirror pending bool, z[P]                     1 + P S
//   lost          rollouts pending at a save (and so lost) u32  4
//   counters      u8 count (kStatusCount), 32 u32 (kCounterSlots) 1 + 4·32
//   ring          u16 size, C slots oldest first: θ[P], R S,
//                 log p(θ|ρ') S, generation u32; unused zero   2 + C (P S + 2 S + 4)
//   generations   u16 size, G slots oldest first: η[P], τ[P],
//                 generation u32; unused zero                   2 + G (2 P S + 4)
// log-normalisers are not stored: they are recomputed from τ on load, by
// the same code that computed them, so a loaded learner continues bit for
// bit. The pending θ is not stored: a rollout pending at save time is lost,
// and counted in `lost`.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/detail/learner_checkpoint.hpp"
#include "iwpgpe/detail/stall_rule.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/pgpe_schema.h"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/schema.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::detail {

template <class Learner>
struct PgpeCheckpoint {
  using Scalar = typename Learner::ScalarType;
  using Vector = typename Learner::Vector;
  using Config = typename Learner::Config;
  using Record = typename Learner::Record;
  static constexpr int P = Learner::kParams;
  static constexpr std::size_t C = Learner::kCapacity;
  static constexpr std::size_t G = Learner::kGenerationCapacity;
  static constexpr std::size_t S = checkpoint::scalar_bytes<Scalar>();
  static constexpr std::size_t kP = static_cast<std::size_t>(P);

  // The config section: one value per row of iwpgpe/pgpe_schema.h, at its slot.
#define IWPGPE_PGPE_BYTES_REAL S
#define IWPGPE_PGPE_BYTES_U32 4U
#define IWPGPE_PGPE_BYTES_BOOL 1U
#define IWPGPE_PGPE_BYTES_ESTIMATOR 1U
#define IWPGPE_PGPE_BYTES_WEIGHTING 1U
#define IWPGPE_PGPE_BYTES_BASELINE 1U
#define IWPGPE_PGPE_BYTES_STEP_RULE 1U
#define IWPGPE_PGPE_BYTES_WINDOW 1U
// NOLINTNEXTLINE(bugprone-macro-parentheses): a term of the sum `0U TABLE(IWPGPE_PGPE_FIELD_BYTES_)`
#define IWPGPE_PGPE_FIELD_BYTES_(name, kind, ...) +IWPGPE_PGPE_BYTES_##kind
#define IWPGPE_PGPE_SLOT_(name, kind, def, range, lo, hi, slot, ...) slot,
  static constexpr std::size_t kConfigBytes = 0U IWPGPE_PGPE_TABLE(IWPGPE_PGPE_FIELD_BYTES_);
  /// The part of kConfigBytes the rows after ABI 6 (IWPGPE_PGPE_TABLE_LATER) add.
  static constexpr std::size_t kLaterConfigBytes = 0U IWPGPE_PGPE_TABLE_LATER(IWPGPE_PGPE_FIELD_BYTES_);
  static constexpr std::size_t kConfigSlots[] = {IWPGPE_PGPE_TABLE(IWPGPE_PGPE_SLOT_)};
  static constexpr std::size_t kConfigFields = sizeof kConfigSlots / sizeof kConfigSlots[0];
  static_assert(schema::is_permutation(kConfigSlots), "the schema's checkpoint slots are 0 .. n-1, each once");
#undef IWPGPE_PGPE_SLOT_
#undef IWPGPE_PGPE_FIELD_BYTES_
#undef IWPGPE_PGPE_BYTES_WINDOW
#undef IWPGPE_PGPE_BYTES_STEP_RULE
#undef IWPGPE_PGPE_BYTES_BASELINE
#undef IWPGPE_PGPE_BYTES_WEIGHTING
#undef IWPGPE_PGPE_BYTES_ESTIMATOR
#undef IWPGPE_PGPE_BYTES_BOOL
#undef IWPGPE_PGPE_BYTES_U32
#undef IWPGPE_PGPE_BYTES_REAL
  static constexpr std::size_t kRecordBytes = kP * S + 2U * S + 4U;
  static constexpr std::size_t kGenerationBytes = 2U * kP * S + 4U;
  /// The learner state added after ABI 6 (format 5 on): ClipUp's velocity,
  /// τ₀ and the stall rule's state (IWPGPE_CHECKPOINT_STATE_LATER_BYTES in C).
  static constexpr std::size_t kLaterStateBytes = 3U * kP * S + S + 9U;
  static constexpr std::size_t kPayloadBytes = kConfigBytes + 2U * kP * S + 2U * kP * S + kLaterStateBytes + (17U + S) + 8U + (1U + kP * S) + 4U +
                                               checkpoint::kCountersBytes + 2U + C * kRecordBytes + 2U +
                                               G * kGenerationBytes;
  static constexpr std::size_t kBytes = checkpoint::kHeaderBytes + kPayloadBytes + checkpoint::kTrailerBytes;
  static_assert(kBytes <= UINT32_MAX, "checkpoint too large for its size field");

  static constexpr checkpoint::Signature signature() noexcept {
    return learner_signature<Scalar>(checkpoint::LearnerKind::kPgpe, P, 0, C, G);
  }

  /// seal false: the trailer left zero (save_blob).
  static Status save(const Learner& l, std::uint8_t* out, std::size_t capacity, std::size_t* written,
                     bool seal = true) noexcept {
    return save_blob(signature(), kBytes, out, capacity, written, [&l](checkpoint::Writer& w) noexcept {
      write_config(w, l.config_);
      w.reals(l.distribution_.mean, P);
      w.reals(l.distribution_.stddev, P);
      w.reals(l.stddev_path_, P);
      w.reals(l.previous_step_, P);
      w.reals(l.velocity_, P);
      w.reals(l.initial_stddev_, P);
      w.reals(l.best_mean_, P);
      w.real(l.stall_.best_return);
      w.boolean(l.stall_.has_best);
      w.u32(l.stall_.since_best);
      w.u32(l.stall_.restarts);
      write_sampler(w, l.normal_);
      w.u32(l.generation_);
      w.u32(l.new_rollouts_);
      // A pending draw is lost: the pair it belonged to is broken, as by
      // discard_pending().
      const bool mirror = l.has_mirror_ && !l.has_pending_;
      w.boolean(mirror);
      if (mirror) {
        w.reals(l.mirror_z_, P);
      } else {
        w.zeros(kP * S);
      }
      w.u32(lost_after_save(l.lost_rollouts_, l.has_pending_));
      checkpoint::write_counters(w, l.counters_);
      w.u16(static_cast<std::uint16_t>(l.ring_.size()));
      for (std::size_t i = 0; i < C; ++i) {
        const Record* rec = l.ring_.oldest(i);
        if (rec == nullptr) {
          w.zeros(kRecordBytes);
          continue;
        }
        w.reals(rec->theta, P);
        w.real(rec->return_value);
        w.real(rec->behaviour_log_density);
        w.u32(rec->generation);
      }
      w.u16(static_cast<std::uint16_t>(G > 0U ? l.generations_.size() : 0U));
      for (std::size_t i = 0; i < G; ++i) {
        const auto* g = l.generations_.oldest(i);
        if (g == nullptr) {
          w.zeros(kGenerationBytes);
          continue;
        }
        w.reals(g->distribution.mean, P);
        w.reals(g->distribution.stddev, P);
        w.u32(g->generation);
      }
    }, seal);
  }

  /// Framing, then every field (kApply = false: nothing is written). With
  /// kApply = true the checked blob is stored into `l`; only called after a
  /// kOk pass without it, so it cannot fail half-way.
  template <bool kApply>
  static Status parse(const std::uint8_t* data, std::size_t size, Learner* target) noexcept {
    const Status framed = checkpoint::check_frame(data, size, signature(), kBytes);
    if (framed != Status::kOk) { return framed; }
    checkpoint::Reader r(data + checkpoint::kHeaderBytes, kPayloadBytes);
    bool valid = true;
    Config c{};
    if (!read_config(r, c, valid) || Learner::validate(c) != Status::kOk) { return Status::kCorruptData; }

    const std::uint8_t* rho_bytes = r.peek(2U * kP * S);
    Vector mean, stddev;
    r.reals(mean, P);
    r.reals(stddev, P);
    if (!mean.allFinite() || !stddev.allFinite() || (stddev.array() < c.min_stddev).any() ||
        (stddev.array() > c.max_stddev).any()) {
      return Status::kCorruptData;
    }
    Vector path, previous_step;
    r.reals(path, P);
    r.reals(previous_step, P);
    if (!path.allFinite() || !previous_step.allFinite()) { return Status::kCorruptData; }
    Vector velocity, initial_stddev, best_mean;
    r.reals(velocity, P);
    r.reals(initial_stddev, P);
    r.reals(best_mean, P);
    detail::StallState<Scalar> stall;
    stall.best_return = r.template real<Scalar>();
    stall.has_best = r.boolean(valid);
    stall.since_best = r.u32();
    stall.restarts = r.u32();
    if (!velocity.allFinite() || !best_mean.allFinite() || !std::isfinite(stall.best_return) ||
        !initial_stddev.allFinite() || (initial_stddev.array() < Learner::kStddevFloor).any() ||
        (initial_stddev.array() > Learner::kStddevCeiling).any() || (!stall.has_best && stall.best_return != 0)) {
      return Status::kCorruptData;
    }
    NormalSampler<Scalar> normal;
    if (!read_sampler(r, valid, normal)) { return Status::kCorruptData; }
    const std::uint32_t generation = r.u32();
    const std::uint32_t new_rollouts = r.u32();
    if (new_rollouts > c.samples_per_update) { return Status::kCorruptData; }
    const bool mirror = r.boolean(valid);
    Vector mirror_z;
    if (mirror) {
      r.reals(mirror_z, P);
      // A deviate of the sampler: finite and bounded (a huge z would give the
      // mirrored draw an overflowing log-density).
      if (!c.symmetric_sampling || !(mirror_z.array().abs() <= NormalSampler<Scalar>::kMaxAbsDeviate).all()) {
        return Status::kCorruptData;
      }
    } else {
      mirror_z.setZero();
      if (!r.zeros(kP * S)) { return Status::kCorruptData; }
    }
    const std::uint32_t lost = r.u32();
    std::uint32_t counts[kStatusCount] = {};
    const Status counters_status = checkpoint::read_counters(r, counts);
    if (counters_status != Status::kOk) { return counters_status; }

    const Status ring = parse_ring<kApply>(r, generation, new_rollouts, target);
    if (ring != Status::kOk) { return ring; }
    const Status history = parse_generations<kApply>(r, generation, rho_bytes, target);
    if (history != Status::kOk) { return history; }
    if (!valid || !r.ok() || r.position() != kPayloadBytes) { return Status::kCorruptData; }

    if constexpr (kApply) {
      target->config_ = c;
      target->distribution_.mean = mean;
      target->distribution_.stddev = stddev;
      target->log_normaliser_ = target->distribution_.log_normaliser();
      target->stddev_path_ = path;
      target->previous_step_ = previous_step;
      target->velocity_ = velocity;
      target->initial_stddev_ = initial_stddev;
      target->best_mean_ = best_mean;
      target->stall_ = stall;
      target->estimator_.forget_table();
      target->normal_ = normal;
      target->generation_ = generation;
      target->new_rollouts_ = new_rollouts;
      target->has_pending_ = false;
      target->pending_theta_.setZero();
      target->pending_log_density_ = 0;
      target->has_mirror_ = mirror;
      target->mirror_z_ = mirror_z;
      target->lost_rollouts_ = lost;
      restore_counters(target->counters_, counts);
    }
    return Status::kOk;
  }

 private:
  /// The ring of past rollouts (C slots, the unused ones zero): at least as
  /// many records as the current generation's new rollouts, each finite and
  /// of a generation not after the current one. parse()'s next-to-last section.
  template <bool kApply>
  static Status parse_ring(checkpoint::Reader& r, std::uint32_t generation, std::uint32_t new_rollouts,
                           Learner* target) noexcept {
    const std::size_t ring_size = r.u16();
    if (ring_size > C || new_rollouts > ring_size) { return Status::kCorruptData; }
    if constexpr (kApply) { target->ring_.clear(); }
    for (std::size_t i = 0; i < C; ++i) {
      if (i >= ring_size) {
        if (!r.zeros(kRecordBytes)) { return Status::kCorruptData; }
        continue;
      }
      Record rec;
      r.reals(rec.theta, P);
      rec.return_value = r.template real<Scalar>();
      rec.behaviour_log_density = r.template real<Scalar>();
      rec.generation = r.u32();
      if (!rec.theta.allFinite() || !std::isfinite(rec.return_value) || !std::isfinite(rec.behaviour_log_density) ||
          rec.generation > generation) {
        return Status::kCorruptData;
      }
      if constexpr (kApply) { (void)target->ring_.push(rec); }
    }
    return Status::kOk;
  }

  /// The sampling distributions of the stored generations (G slots, the
  /// unused ones zero): in increasing generation order, inside the stddev
  /// floor and ceiling, the newest one the current ρ itself (`rho_bytes`:
  /// ρ's bytes in the blob). parse()'s last section.
  template <bool kApply>
  static Status parse_generations(checkpoint::Reader& r, std::uint32_t generation, const std::uint8_t* rho_bytes,
                                  Learner* target) noexcept {
    const std::size_t generations = r.u16();
    if ((G == 0U && generations != 0U) || (G > 0U && (generations < 1U || generations > G))) {
      return Status::kCorruptData;
    }
    if constexpr (kApply) { target->generations_.clear(); }
    std::uint32_t previous = 0;
    for (std::size_t i = 0; i < G; ++i) {
      if (i >= generations) {
        if (!r.zeros(kGenerationBytes)) { return Status::kCorruptData; }
        continue;
      }
      const std::uint8_t* g_bytes = r.peek(2U * kP * S);
      typename Learner::GenerationRecord g;
      r.reals(g.distribution.mean, P);
      r.reals(g.distribution.stddev, P);
      g.generation = r.u32();
      if (!g.distribution.mean.allFinite() || !g.distribution.stddev.allFinite() ||
          (g.distribution.stddev.array() < Learner::kStddevFloor).any() ||
          (g.distribution.stddev.array() > Learner::kStddevCeiling).any() ||
          (i > 0U && g.generation <= previous) || g.generation > generation) {
        return Status::kCorruptData;
      }
      // The newest stored generation is the current ρ itself.
      if (i + 1U == generations &&
          (g.generation != generation || g_bytes == nullptr || rho_bytes == nullptr ||
           std::memcmp(g_bytes, rho_bytes, 2U * kP * S) != 0)) {
        return Status::kCorruptData;
      }
      previous = g.generation;
      if constexpr (kApply) {
        g.log_normaliser = g.distribution.log_normaliser();
        (void)target->generations_.push(g);
      }
    }
    return Status::kOk;
  }

  // The config section: the rows of iwpgpe/pgpe_schema.h in their slot order.
  static void put(checkpoint::Writer& w, std::uint32_t v) noexcept { w.u32(v); }
  static void put(checkpoint::Writer& w, bool v) noexcept { w.boolean(v); }
  static void put(checkpoint::Writer& w, Scalar v) noexcept { w.real(v); }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static void put(checkpoint::Writer& w, E v) noexcept { w.u8(static_cast<std::uint8_t>(v)); }
  static bool get(checkpoint::Reader& r, std::uint32_t& v, bool&) noexcept { v = r.u32(); return true; }
  static bool get(checkpoint::Reader& r, bool& v, bool& valid) noexcept { v = r.boolean(valid); return true; }
  static bool get(checkpoint::Reader& r, Scalar& v, bool&) noexcept { v = r.template real<Scalar>(); return true; }
  template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
  static bool get(checkpoint::Reader& r, E& v, bool&) noexcept {
    v = static_cast<E>(r.u8());
    return declared(v);
  }

  static void write_config(checkpoint::Writer& w, const Config& c) noexcept {
#define IWPGPE_PGPE_PUT_(name, kind, def, range, lo, hi, slot, ...) \
  case slot: put(w, c.name); break;
    for (std::size_t i = 0; i < kConfigFields; ++i) {
      switch (i) {
        IWPGPE_PGPE_TABLE(IWPGPE_PGPE_PUT_)
        default: break;
      }
    }
#undef IWPGPE_PGPE_PUT_
  }

  /// Reads the config; false if an enumerator is out of range.
  static bool read_config(checkpoint::Reader& r, Config& c, bool& valid) noexcept {
    bool declared_enums = true;
#define IWPGPE_PGPE_GET_(name, kind, def, range, lo, hi, slot, ...) \
  case slot: declared_enums = get(r, c.name, valid) && declared_enums; break;
    for (std::size_t i = 0; i < kConfigFields; ++i) {
      switch (i) {
        IWPGPE_PGPE_TABLE(IWPGPE_PGPE_GET_)
        default: break;
      }
    }
#undef IWPGPE_PGPE_GET_
    return declared_enums && valid;
  }
};

}  // namespace iwpgpe::detail
