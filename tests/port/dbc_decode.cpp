// iwpgpe-dbc-decode — decodes a `candump -L` log with port/dbc/cbi.dbc and
// checks every frame on the CB-i IDs, independently of the codec (it uses
// the test-side DBC reader and its own bitwise CRC-8):
//
//   iwpgpe-dbc-decode --dbc port/dbc/cbi.dbc --log bus.log [--quiet] [--allow-bad]
//
// Log lines (can-utils 2020.11 `candump -L`, lib.c sprint_canframe):
//   (1700000000.123456) vcan0 180##1<hex data>   CAN FD: '##', flags nibble
//                                                (1 = BRS, 2 = ESI), data
//   (1700000000.123456) vcan0 123#11223344        classic CAN
//   ... 123#R                                     classic remote request
//   ... 12345678#...                              29-bit ID (8 hex digits)
//   ... 20000080#...                              error frame (CAN_ERR_FLAG)
// A frame on a CB-i ID is "decoded" when it is CAN FD, standard-ID, has the
// DBC's length, a correct E2E CRC, zero reserved signals and no signal set
// whose ValidWhen bit (DBC attribute: JointState's MeasuredTorqueN needs
// JointNTorqueValid) is 0 — both counted as reserved_set; otherwise it is
// "bad". A signal whose ValidWhen bit is 0 is printed as "-" (no value). Frames on other IDs (or extended / error frames) are "unknown".
// Counter gaps (advance != 1 on an ID) are reported, never an error.
// Unparseable non-empty lines are bad.
//
// Prints each decoded frame (unless --quiet), per-ID counts, then
// `decoded=N bad=M unknown=K`. Exit status: 0 iff bad == 0 (always 0 with
// --allow-bad, for flood logs); 2 on a usage error / unreadable file.
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <string>

#include "dbc_reader.hpp"

namespace dbc = iwpgpe_test::dbc;

namespace {

struct IdStats {
  long frames = 0;
  long decoded = 0;
  long not_fd = 0;
  long bad_length = 0;
  long bad_crc = 0;
  long reserved_set = 0;
  long counter_gaps = 0;
  long counter_repeats = 0;
  bool seen = false;
  int last_counter = 0;
};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') { return c - '0'; }
  if (c >= 'a' && c <= 'f') { return c - 'a' + 10; }
  if (c >= 'A' && c <= 'F') { return c - 'A' + 10; }
  return -1;
}

int usage() {
  std::fprintf(stderr, "usage: iwpgpe-dbc-decode --dbc FILE.dbc --log candump-L.log [--quiet] [--allow-bad]\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  std::string dbc_path;
  std::string log_path;
  bool quiet = false;
  bool allow_bad = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--dbc" && i + 1 < argc) {
      dbc_path = argv[++i];
    } else if (a == "--log" && i + 1 < argc) {
      log_path = argv[++i];
    } else if (a == "--quiet") {
      quiet = true;
    } else if (a == "--allow-bad") {
      allow_bad = true;
    } else {
      return usage();
    }
  }
  if (dbc_path.empty() || log_path.empty()) { return usage(); }
  const dbc::Database db = dbc::load(dbc_path);
  if (!db.ok()) {
    std::fprintf(stderr, "iwpgpe-dbc-decode: %s: %s\n", dbc_path.c_str(), db.error.c_str());
    return 2;
  }
  std::ifstream log(log_path);
  if (!log) {
    std::fprintf(stderr, "iwpgpe-dbc-decode: cannot open %s\n", log_path.c_str());
    return 2;
  }

  // (timestamp) interface id#data | id##<flags><data>, optional _<len8_dlc> (newer can-utils).
  const std::regex line_re(R"(^\s*\(([0-9.]+)\)\s+(\S+)\s+([0-9A-Fa-f]{1,8})(##?)([0-9A-Fa-fR]*)(_[0-9A-Fa-f])?\s*$)");
  std::map<std::uint32_t, IdStats> stats;
  long decoded = 0;
  long bad = 0;
  long unknown = 0;
  long unparsed = 0;
  std::string line;
  long line_no = 0;
  while (std::getline(log, line)) {
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string::npos) { continue; }
    std::smatch m;
    if (!std::regex_match(line, m, line_re)) {
      ++unparsed;
      ++bad;
      std::printf("line %ld: not a candump -L frame: %s\n", line_no, line.c_str());
      continue;
    }
    const std::string id_text = m[3];
    const bool fd = m[4] == "##";
    std::string payload = m[5];
    const auto raw_id = static_cast<std::uint32_t>(std::stoul(id_text, nullptr, 16));
    const bool extended_or_error = id_text.size() > 3;  // lib.c prints 8 digits for EFF and error frames
    bool remote = false;
    if (!fd && !payload.empty() && payload[0] == 'R') {
      remote = true;
      payload.clear();
    }
    if (fd) {
      if (payload.empty() || hex_digit(payload[0]) < 0) {
        ++unparsed;
        ++bad;
        std::printf("line %ld: FD frame without flags nibble\n", line_no);
        continue;
      }
      payload.erase(0, 1);  // flags nibble (BRS / ESI): not part of the data
    }
    if (payload.size() % 2 != 0 || payload.size() > 128 || payload.find('R') != std::string::npos) {
      ++unparsed;
      ++bad;
      std::printf("line %ld: bad data field\n", line_no);
      continue;
    }
    std::uint8_t data[64] = {};
    const int length = static_cast<int>(payload.size() / 2);
    for (int i = 0; i < length; ++i) {
      data[i] = static_cast<std::uint8_t>(hex_digit(payload[2 * static_cast<std::size_t>(i)]) * 16 +
                                          hex_digit(payload[2 * static_cast<std::size_t>(i) + 1]));
    }
    const dbc::Message* dm = extended_or_error ? nullptr : db.find(raw_id);
    if (dm == nullptr) {
      ++unknown;
      continue;
    }
    IdStats& s = stats[dm->id];
    ++s.frames;
    const char* problem = nullptr;
    if (!fd || remote) {
      ++s.not_fd;
      problem = "not a CAN FD data frame";
    } else if (length != dm->length) {
      ++s.bad_length;
      problem = "wrong length";
    } else if (data[0] != dbc::e2e_crc(dm->id, data, length)) {
      ++s.bad_crc;
      problem = "bad CRC";
    } else {
      for (const dbc::Signal& sig : dm->signals) {
        if (sig.reserved() && sig.raw(data) != 0) {
          ++s.reserved_set;
          problem = "reserved bits set";
          break;
        }
      }
      if (problem == nullptr && dm->set_without_valid(data) != nullptr) {
        ++s.reserved_set;
        problem = "a field set while its ValidWhen bit is 0";
      }
    }
    if (problem != nullptr) {
      ++bad;
      std::printf("line %ld: %s 0x%03X: %s\n", line_no, dm->name.c_str(), static_cast<unsigned>(dm->id), problem);
      continue;
    }
    ++decoded;
    ++s.decoded;
    const int counter = data[1];
    if (s.seen) {
      const int advance = (counter - s.last_counter + 256) % 256;
      if (advance == 0) {
        ++s.counter_repeats;
      } else if (advance != 1) {
        ++s.counter_gaps;
      }
    }
    s.seen = true;
    s.last_counter = counter;
    if (!quiet) {
      std::printf("%s %s 0x%03X:", m[1].str().c_str(), dm->name.c_str(), static_cast<unsigned>(dm->id));
      for (const dbc::Signal& sig : dm->signals) {
        if (sig.reserved()) { continue; }
        const dbc::Signal* valid = sig.valid_when.empty() ? nullptr : dm->find(sig.valid_when);
        if (valid != nullptr && valid->raw(data) == 0) {
          std::printf(" %s=-", sig.name.c_str());
          continue;
        }
        std::printf(" %s=%.10g%s%s", sig.name.c_str(), sig.decode(data), sig.unit.empty() ? "" : " ", sig.unit.c_str());
      }
      std::printf("\n");
    }
  }
  for (const dbc::Message& dm : db.messages) {
    const IdStats& s = stats[dm.id];
    std::printf(
        "0x%03X %-20s frames=%ld decoded=%ld not_fd=%ld bad_length=%ld bad_crc=%ld reserved_set=%ld "
        "counter_gaps=%ld counter_repeats=%ld\n",
        static_cast<unsigned>(dm.id), dm.name.c_str(), s.frames, s.decoded, s.not_fd, s.bad_length, s.bad_crc,
        s.reserved_set, s.counter_gaps, s.counter_repeats);
  }
  if (unparsed > 0) { std::printf("unparsed_lines=%ld\n", unparsed); }
  std::printf("decoded=%ld bad=%ld unknown=%ld\n", decoded, bad, unknown);
  return (bad == 0 || allow_bad) ? 0 : 1;
}
