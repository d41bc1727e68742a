// The `summary:` lines iwpgpe-cbi-controller prints on stdout at the end of
// a run (tests/port's process seam reads them): the checkpoints' line first
// (with --checkpoint), then the mode, the learning, the timing, the safety
// events, the fault causes, the frames and the transport, in that order.
#pragma once

#include <cstdint>
#include <cstdio>

#include "checkpoint_writer.hpp"
#include "options.hpp"
#include "run_loop.hpp"
#include "session.hpp"

namespace cbi_controller {

/// Hands over the last offered record and waits for it, stops the thread,
/// and prints the checkpoints' summary line: the records written, the
/// writes that failed, the records a newer one replaced before their write,
/// the serialisations that failed (`save_failures`, LoopTally: no record
/// offered for them) and the trials the run resumed from.
inline void finish_checkpoints(cbi::CheckpointWriter& writer, std::uint32_t resumed_trials,
                               std::uint64_t save_failures) {
  const bool flushed = writer.flush();
  std::printf("summary: checkpoints_written=%llu checkpoint_failures=%llu superseded=%llu "
              "checkpoint_save_failures=%llu resumed_trials=%u%s\n",
              static_cast<unsigned long long>(writer.written()), static_cast<unsigned long long>(writer.failures()),
              static_cast<unsigned long long>(writer.superseded()), static_cast<unsigned long long>(save_failures),
              resumed_trials, flushed ? "" : " (the last write failed)");
  writer.stop();
}

/// The mode, the learning, the deadlines and states, the safety events.
template <class Task>
void print_run_summary(const Session<Task>& s, const Options& o, const LoopTally& t) {
  const auto& st = s.loop->stats();
  const auto& ctl = static_cast<const typename Session<Task>::Loop&>(*s.loop).controller();
  std::printf("summary: mode=%s\n", o.lockstep ? "lockstep" : "real-time");
  std::printf("summary: task=%s rate_hz=%g cycles=%llu updates=%u trials=%u rollouts=%u discarded_rollouts=%u\n",
              Task::kName, o.rate_hz, static_cast<unsigned long long>(st.cycles), s.resumed.updates + ctl.updates(),
              t.trials, ctl.rollouts_completed(), ctl.discarded_rollouts());
  std::printf("summary: deadline_misses=%llu skipped_cycles=%llu states=%llu missed_states=%llu late_states=%llu\n",
              static_cast<unsigned long long>(t.deadline_misses), static_cast<unsigned long long>(t.skipped_cycles),
              static_cast<unsigned long long>(st.states), static_cast<unsigned long long>(st.missed_states),
              static_cast<unsigned long long>(st.late_states));
  std::printf("summary: safe_stops=%llu resumptions=%llu rollouts_since_resumption=%llu faults=%llu rearms=%llu "
              "estop_cycles=%llu\n",
              static_cast<unsigned long long>(st.safe_stops), static_cast<unsigned long long>(st.resumptions),
              static_cast<unsigned long long>(st.rollouts_since_resumption),
              static_cast<unsigned long long>(st.faults), static_cast<unsigned long long>(st.rearms),
              static_cast<unsigned long long>(st.estop_cycles));
}

/// The status of each tick that entered the fault phase, with its count.
template <class Task>
void print_fault_causes(const Session<Task>& s) {
  std::printf("summary: fault_causes");
  for (std::size_t i = 1; i < iwpgpe::kStatusCount; ++i) {
    const auto code = static_cast<iwpgpe::Status>(i);
    const std::uint32_t n = s.loop->fault_causes().count(code);
    if (n != 0) { std::printf(" %s=%u", iwpgpe::status_name(code), n); }
  }
  std::printf("\n");
}

/// The decoder's frame counts, the commands sent and the transport's counters.
template <class Task>
void print_frame_summary(const Session<Task>& s) {
  const auto& st = s.loop->stats();
  const auto& d = s.loop->decoder_counters();
  const auto& t = s.bus.counters();
  using CS = cbi::proto::CodecStatus;
  const auto rej = [&](CS code) { return d.rejected[static_cast<int>(code)]; };
  std::printf(
      "summary: malformed_frames=%u accepted_frames=%u bad_crc=%u counter_jump=%u repeated=%u wrong_length=%u "
      "unknown_id=%u out_of_range=%u frames_lost=%u\n",
      d.malformed(), d.accepted, rej(CS::kBadCrc), rej(CS::kCounterJump), rej(CS::kRepeated), rej(CS::kWrongLength),
      rej(CS::kUnknownId), rej(CS::kOutOfRange), d.frames_lost);
  std::printf("summary: commands_sent=%llu send_failures=%llu bus_errors=%llu rx_frames=%u rx_overflows=%u "
              "error_frames=%u bus_off=%u\n",
              static_cast<unsigned long long>(st.commands_sent), static_cast<unsigned long long>(st.send_failures),
              static_cast<unsigned long long>(st.bus_errors), t.frames_received, t.rx_overflows, t.error_frames,
              t.bus_off);
}

}  // namespace cbi_controller
