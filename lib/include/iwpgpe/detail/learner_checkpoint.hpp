// iwpgpe/detail/learner_checkpoint.hpp — the pieces of the checkpoint
// format (iwpgpe/checkpoint.hpp) that both learners' codecs
// (detail/pgpe_checkpoint.hpp, detail/reinforce_checkpoint.hpp) write and
// read the same way: the save frame, the generator section, the count of
// rollouts lost by a save, the restore of the counters, and load's
// check-then-apply. One definition each, so the two formats cannot drift
// apart where they are meant to agree. Not a public interface.
//
// Cost: O(blob) for save_blob / load_checked (the body's and the parse's
// own), O(1) for the rest; no memory beyond the caller's buffer; noexcept.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::detail {

/// The signature of a learner type's blobs: its kind, scalar size, two
/// dimensions and two capacities, each narrowed to its 16-bit field (the
/// learners' compile-time sizes are far below 65536). Cannot fail. O(1).
template <typename Scalar>
constexpr checkpoint::Signature learner_signature(checkpoint::LearnerKind kind, int dimension0, int dimension1,
                                                  std::size_t capacity, std::size_t generation_capacity) noexcept {
  checkpoint::Signature s;
  s.kind = kind;
  s.scalar_bytes = static_cast<std::uint8_t>(checkpoint::scalar_bytes<Scalar>());
  s.dimension0 = static_cast<std::uint16_t>(dimension0);
  s.dimension1 = static_cast<std::uint16_t>(dimension1);
  s.capacity = static_cast<std::uint16_t>(capacity);
  s.generation_capacity = static_cast<std::uint16_t>(generation_capacity);
  return s;
}

/// Writes one blob of `total_size` bytes into `out`: the header of
/// `signature`, then `body(writer)` (the payload), then the CRC trailer —
/// or, with `seal` false, four zero bytes in its place (the sliced save:
/// the caller CRCs bytes [0, total_size - 4) in pieces and writes them).
/// Fails with kTruncated (out null or capacity < total_size; nothing
/// written). `written` (may be null) gets the size, 0 on failure.
template <class Body>
Status save_blob(const checkpoint::Signature& signature, std::size_t total_size, std::uint8_t* out,
                 std::size_t capacity, std::size_t* written, Body&& body, bool seal = true) noexcept {
  if (written != nullptr) { *written = 0U; }
  if (out == nullptr || capacity < total_size) { return Status::kTruncated; }
  checkpoint::Writer w(out, total_size);
  checkpoint::write_header(w, signature, total_size);
  body(w);
  w.zeros(checkpoint::kTrailerBytes);
  if (!w.ok() || w.position() != total_size) { return Status::kTruncated; }  // unreachable: sized by the codec
  if (seal) { checkpoint::seal(out, total_size); }
  if (written != nullptr) { *written = total_size; }
  return Status::kOk;
}

/// load(): `Codec::parse<false>` first, and only on kOk `parse<true>`, so a
/// refused blob changes nothing in `*target`.
template <class Codec, class Learner>
Status load_checked(const std::uint8_t* data, std::size_t size, Learner* target) noexcept {
  const Status checked = Codec::template parse<false>(data, size, nullptr);
  if (checked != Status::kOk) { return checked; }
  return Codec::template parse<true>(data, size, target);
}

/// The generator section: PCG32 state u64, increment u64, cached normal S,
/// has-cached bool (17 + S bytes).
template <typename Scalar>
void write_sampler(checkpoint::Writer& w, const NormalSampler<Scalar>& normal) noexcept {
  w.u64(normal.generator().state());
  w.u64(normal.generator().increment());
  w.real(normal.cached());
  w.boolean(normal.has_cached());
}

/// Reads the generator section into `out`; false if it cannot be the
/// sampler's (an even PCG32 increment, or a cached deviate beyond
/// kMaxAbsDeviate or not finite). A malformed bool clears `valid`.
template <typename Scalar>
bool read_sampler(checkpoint::Reader& r, bool& valid, NormalSampler<Scalar>& out) noexcept {
  const std::uint64_t state = r.u64();
  const std::uint64_t increment = r.u64();
  const Scalar cached = r.template real<Scalar>();
  const bool has_cached = r.boolean(valid);
  if ((increment & 1U) == 0U || !(std::fabs(cached) <= NormalSampler<Scalar>::kMaxAbsDeviate)) { return false; }
  out = NormalSampler<Scalar>::from_raw(Pcg32::from_raw(state, increment), cached, has_cached);
  return true;
}

/// The lost-rollouts count a save writes: `lost`, plus the rollout pending
/// now (a learner loaded from the blob cannot finish it); saturating.
constexpr std::uint32_t lost_after_save(std::uint32_t lost, bool pending) noexcept {
  return pending && lost != UINT32_MAX ? lost + 1U : lost;
}

/// Puts the counts a checkpoint held back into `counters`.
inline void restore_counters(StatusCounters& counters, const std::uint32_t (&counts)[kStatusCount]) noexcept {
  for (std::size_t i = 0; i < kStatusCount; ++i) { counters.restore(i, counts[i]); }
}

}  // namespace iwpgpe::detail
