// host-sim's checkpoint file: where the run was (Progress) plus the
// learner's own checkpoint (iwpgpe/checkpoint.hpp), written through the
// port's atomic file store after every recorded learning trial (or every
// update) and read back by --resume. The run then goes on exactly as the
// uninterrupted one: a trial is a pure function of θ (the plant is put back
// at rest at the start posture between trials) and the learner restores its
// generator, so the trial a kill cut short is drawn and run again.
//
// Record layout (little-endian, after the store's own framing and CRC):
//   u32 magic "IWHS", u16 version 1, u16 reserved 0,
//   u64 options fingerprint, u32 rows, u32 trials, u32 batch_trials,
//   f64 batch_return_sum, u64 attempts, u64 faults, u32 learner bytes, learner checkpoint.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "options.hpp"

namespace host_sim {

/// Where a learning run stands, besides the learner.
struct Progress {
  std::uint32_t rows = 0;             ///< CSV data rows written (row k is update k; 0 = not even row 0)
  std::uint32_t trials = 0;           ///< learning trials recorded
  std::uint32_t batch_trials = 0;     ///< of them, in the update being collected
  double batch_return_sum = 0;        ///< their returns' sum
  std::uint64_t attempts = 0;         ///< trials started (learning and evaluation): keys the fault schedule
  std::uint64_t faults = 0;           ///< faults re-armed so far
};

/// FNV-1a over every option that changes what a run computes (task,
/// learner, preset, seed, updates, every learner field, fault injection);
/// not the output options. A checkpoint is resumed only by the same run.
std::uint64_t fingerprint(const Options& o);

/// The record of (fingerprint, progress, learner checkpoint), into `out`
/// (resized; no allocation once it has the capacity: the soak checks RSS).
void encode_record(std::uint64_t fingerprint, const Progress& p, const std::uint8_t* learner,
                   std::size_t learner_size, std::vector<std::uint8_t>& out);
/// Parses a record; false (and a message) on a wrong magic, version, size
/// or fingerprint. `learner` gets the learner checkpoint's bytes.
bool decode_record(const std::vector<std::uint8_t>& record, std::uint64_t fingerprint, Progress& p,
                   std::vector<std::uint8_t>& learner, std::string& error);

/// Writes `record` to `path` durably and atomically (port FileStore:
/// temporary file, fsync, rename, fsync of the directory). False and a
/// message on failure; the previous file is then intact.
bool save_record(const std::string& path, const std::vector<std::uint8_t>& record, std::string& error);
/// Reads `path`. 1: read; 0: no checkpoint there (a fresh start); -1: the
/// file exists but is unreadable or corrupt (message in `error`).
int load_record(const std::string& path, std::vector<std::uint8_t>& record, std::string& error);

// The CSV is cut back to Progress::rows on resume by
// iwpgpe_targets::truncate_csv (targets/common/csv_rows.hpp).

}  // namespace host_sim
