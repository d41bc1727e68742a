// host-sim's checkpoint file: where the run was plus the learner's own
// checkpoint (iwpgpe/checkpoint.hpp), as port's one run record
// (iwpgpe/port/run_record.hpp, magic "IWRR": the CAN controller writes the
// same), written through the port's atomic file store after every recorded
// learning trial (or every update) and read back by --resume. The run then
// goes on exactly as the uninterrupted one: a trial is a pure function of θ
// (the plant is put back at rest at the start posture between trials) and
// the learner restores its generator, so the trial a kill cut short is drawn
// and run again. The layout is port/README.md's "Run record". Records of
// host-sim's own format before it ("IWHS") are refused as an older format.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "iwpgpe/port/run_record.hpp"
#include "options.hpp"

namespace host_sim {

/// Where a learning run stands, besides the learner: the run record's
/// fields. host-sim keeps rows (CSV data rows written; row k is update k,
/// 0 = not even row 0), updates (rows - 1 at every checkpoint), trials,
/// batch_trials and batch_return_sum (the update being collected), attempts
/// (trials started, learning and evaluation: they key the fault schedule)
/// and faults (re-armed so far).
using Progress = iwpgpe::port::RunRecord;

/// The run record's task id of --task.
std::uint16_t task_id(const Options& o);

/// FNV-1a over every option that changes what a run computes (task,
/// learner, preset, seed, updates, every learner field, fault injection);
/// not the output options. A checkpoint is resumed only by the same run.
std::uint64_t fingerprint(const Options& o);

/// Why --resume refuses a record, for a person (the fingerprint's refusal
/// names the options to keep the same).
std::string refusal_message(iwpgpe::port::RunRecordStatus s);

/// Writes record[0 .. size - 1] to `path` durably and atomically (port
/// FileStore: temporary file, fsync, rename, fsync of the directory). False
/// and a message on failure; the previous file is then intact.
bool save_record(const std::string& path, const std::uint8_t* record, std::size_t size, std::string& error);
/// Reads `path`. 1: read; 0: no checkpoint there (a fresh start); -1: the
/// file exists but is unreadable or corrupt (message in `error`).
int load_record(const std::string& path, std::vector<std::uint8_t>& record, std::string& error);

// The CSV is cut back to Progress::rows on resume by
// iwpgpe_targets::truncate_csv (targets/common/csv_rows.hpp).

}  // namespace host_sim
