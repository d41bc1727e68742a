// iwpgpe/detail/reinforce_checkpoint.hpp — ReinforceLearner's state in the
// checkpoint format of iwpgpe/checkpoint.hpp. Not a public interface: use
// ReinforceLearner::save() / load() / check_checkpoint().
//
// Payload after the 24-byte header, in order (S = bytes per scalar, P = F·A,
// K = P + A scores, B = batch capacity):
//   config     u32 N, 4 S (ε, σ₀, σ_min, σ_max), u8 baseline, u8 step rule,
//              bool learn σ                                   7 + 4 S
//   policy     Θ[P], σ[A]                                     (P + A) S
//   generator  PCG32 state u64, increment u64, cached normal S, bool   17 + S
//   progress   generation u32, batch size u16                 6
//   lost       rollouts pending at a save (and so lost) u32  4
//   counters   u8 count (kStatusCount), 32 u32 (kCounterSlots) 1 + 4·32
//   batch      B slots: score[K], return S; unused zero       B (K + 1) S
// The trajectory score of a rollout in progress is not stored: that rollout
// is lost, and counted in `lost`.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/detail/learner_checkpoint.hpp"
#include "iwpgpe/learner_options.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::detail {

template <class Learner>
struct ReinforceCheckpoint {
  using Scalar = typename Learner::ScalarType;
  using Config = typename Learner::Config;
  static constexpr int P = Learner::kParams;
  static constexpr int A = Learner::kActions;
  static constexpr int K = Learner::kScores;
  static constexpr std::size_t B = Learner::kMaxBatch;
  static constexpr std::size_t S = checkpoint::scalar_bytes<Scalar>();

  static constexpr std::size_t kSlotBytes = (static_cast<std::size_t>(K) + 1U) * S;
  static constexpr std::size_t kPayloadBytes = (7U + 4U * S) + static_cast<std::size_t>(P + A) * S + (17U + S) +
                                               6U + 4U + checkpoint::kCountersBytes + B * kSlotBytes;
  static constexpr std::size_t kBytes = checkpoint::kHeaderBytes + kPayloadBytes + checkpoint::kTrailerBytes;
  static_assert(kBytes <= UINT32_MAX, "checkpoint too large for its size field");

  static constexpr checkpoint::Signature signature() noexcept {
    return learner_signature<Scalar>(checkpoint::LearnerKind::kReinforce, Learner::kFeatures, A, B, 0U);
  }

  static Status save(const Learner& l, std::uint8_t* out, std::size_t capacity, std::size_t* written) noexcept {
    return save_blob(signature(), kBytes, out, capacity, written, [&l](checkpoint::Writer& w) noexcept {
      const Config& c = l.config_;
      w.u32(c.samples_per_update);
      w.real(c.learning_rate);
      w.real(c.initial_action_stddev);
      w.real(c.min_action_stddev);
      w.real(c.max_action_stddev);
      w.u8(static_cast<std::uint8_t>(c.baseline));
      w.u8(static_cast<std::uint8_t>(c.step_rule));
      w.boolean(c.learn_stddev);
      w.reals(l.theta_, P);
      w.reals(l.action_stddev_, A);
      write_sampler(w, l.normal_);
      w.u32(l.generation_);
      w.u16(static_cast<std::uint16_t>(l.batch_size_));
      w.u32(lost_after_save(l.lost_rollouts_, l.in_rollout_));
      checkpoint::write_counters(w, l.counters_);
      for (std::size_t i = 0; i < B; ++i) {
        if (i >= l.batch_size_) {
          w.zeros(kSlotBytes);
          continue;
        }
        w.reals(l.scores_[i], K);
        w.real(l.returns_[i]);
      }
    });
  }

  /// Framing, then every field; with kApply the checked blob is stored into
  /// `*target` (null without). Only called with kApply after a kOk pass
  /// without it, so it cannot fail half-way.
  template <bool kApply>
  static Status parse(const std::uint8_t* data, std::size_t size, Learner* target) noexcept {
    const Status framed = checkpoint::check_frame(data, size, signature(), kBytes);
    if (framed != Status::kOk) { return framed; }
    checkpoint::Reader r(data + checkpoint::kHeaderBytes, kPayloadBytes);
    bool valid = true;
    Config c{};
    c.samples_per_update = r.u32();
    c.learning_rate = r.template real<Scalar>();
    c.initial_action_stddev = r.template real<Scalar>();
    c.min_action_stddev = r.template real<Scalar>();
    c.max_action_stddev = r.template real<Scalar>();
    const std::uint8_t baseline = r.u8();
    const std::uint8_t step_rule = r.u8();
    c.learn_stddev = r.boolean(valid);
    if (baseline > static_cast<std::uint8_t>(Baseline::kMean) ||
        step_rule > static_cast<std::uint8_t>(StepRule::kNatural)) {
      return Status::kCorruptData;
    }
    c.baseline = static_cast<Baseline>(baseline);
    c.step_rule = static_cast<StepRule>(step_rule);
    if (!valid || Learner::validate(c) != Status::kOk) { return Status::kCorruptData; }

    typename Learner::Vector theta;
    typename Learner::Action sigma;
    r.reals(theta, P);
    r.reals(sigma, A);
    if (!theta.allFinite() || !sigma.allFinite() || (sigma.array() < c.min_action_stddev).any() ||
        (sigma.array() > c.max_action_stddev).any()) {
      return Status::kCorruptData;
    }
    NormalSampler<Scalar> normal;
    if (!read_sampler(r, valid, normal)) { return Status::kCorruptData; }
    const std::uint32_t generation = r.u32();
    const std::size_t batch = r.u16();
    if (batch > c.samples_per_update) { return Status::kCorruptData; }
    const std::uint32_t lost = r.u32();
    std::uint32_t counts[kStatusCount] = {};
    const Status counters_status = checkpoint::read_counters(r, counts);
    if (counters_status != Status::kOk) { return counters_status; }
    for (std::size_t i = 0; i < B; ++i) {
      if (i >= batch) {
        if (!r.zeros(kSlotBytes)) { return Status::kCorruptData; }
        continue;
      }
      typename Learner::ScoreVector score;
      r.reals(score, K);
      const Scalar ret = r.template real<Scalar>();
      if (!score.allFinite() || !std::isfinite(ret)) { return Status::kCorruptData; }
      if constexpr (kApply) {
        target->scores_[i] = score;
        target->returns_[i] = ret;
      }
    }
    if (!valid || !r.ok() || r.position() != kPayloadBytes) { return Status::kCorruptData; }

    if constexpr (kApply) {
      for (std::size_t i = batch; i < B; ++i) {
        target->scores_[i].setZero();
        target->returns_[i] = 0;
      }
      target->config_ = c;
      target->theta_ = theta;
      target->action_stddev_ = sigma;
      target->normal_ = normal;
      target->generation_ = generation;
      target->batch_size_ = batch;
      target->in_rollout_ = false;
      target->spoiled_ = false;
      target->score_.setZero();
      target->lost_rollouts_ = lost;
      restore_counters(target->counters_, counts);
    }
    return Status::kOk;
  }
};

}  // namespace iwpgpe::detail
