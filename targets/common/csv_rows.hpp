// csv_rows.hpp — the learning-curve CSV of a resumed run (iwpgpe-host-sim,
// iwpgpe-cbi-controller): a run killed between writing a row and writing the
// checkpoint that accounts for it leaves a row the resumed run writes again,
// so a resume first cuts the file back to the rows its checkpoint accounts
// for, then appends.
#pragma once

#include <cstdint>
#include <string>

namespace iwpgpe_targets {

/// Cuts the CSV at `path` to its header line and its first `rows` data rows
/// (complete lines; a last line without its newline does not count). The
/// cut is one truncate(2), so a kill during it leaves the file long or cut,
/// never without those rows. False and a message in `error` if the file
/// cannot be read or cut, or has fewer rows. Cost: reads the kept part once.
bool truncate_csv(const std::string& path, std::uint32_t rows, std::string& error);

}  // namespace iwpgpe_targets
