// dbc_reader.hpp — a small, test-side reader of the DBC subset port/dbc/cbi.dbc
// uses: BO_ (message: id, name, length, transmitter), SG_ (signal: start
// bit, length, byte order, sign, factor, offset, min, max, unit), the
// VFrameFormat / CANFD_BRS message attributes and the ValidWhen signal
// attribute (the bit signal that must be 1 for the signal to carry a value;
// when it is 0 the signal must be 0, like a reserved one). Independent of the codec: the
// tests and iwpgpe-dbc-decode decode frames with it to check the codec
// against the DBC. Host-only (std::string, std::regex, exceptions allowed).
#pragma once

#include <cmath>
#include <cstdint>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace iwpgpe_test::dbc {

struct Signal {
  std::string name;
  int start_bit = 0;        // DBC start bit; for @1 (Intel) the LSB's bit number
  int length = 0;           // bits
  bool little_endian = true;
  bool is_signed = false;
  double factor = 1.0;
  double offset = 0.0;
  double minimum = 0.0;
  double maximum = 0.0;
  std::string unit;
  std::string receivers;
  std::string valid_when;   // ValidWhen attribute: the qualifying bit signal ("" = none)

  bool reserved() const { return name.find("Reserved") != std::string::npos; }
  std::int64_t raw_min() const { return is_signed ? -(std::int64_t{1} << (length - 1)) : 0; }
  std::int64_t raw_max() const {
    return is_signed ? (std::int64_t{1} << (length - 1)) - 1 : (std::int64_t{1} << length) - 1;
  }
  double physical(std::int64_t raw) const { return static_cast<double>(raw) * factor + offset; }

  /// Raw value of this (Intel, @1) signal in `data`.
  std::int64_t raw(const std::uint8_t* data) const {
    std::uint64_t u = 0;
    for (int i = 0; i < length; ++i) {
      const int bit = start_bit + i;
      const std::uint64_t b = (data[bit / 8] >> (bit % 8)) & 1U;
      u |= b << i;
    }
    if (is_signed && length < 64 && ((u >> (length - 1)) & 1U) != 0) {
      u |= ~std::uint64_t{0} << length;  // sign-extend
    }
    return static_cast<std::int64_t>(u);
  }
  double decode(const std::uint8_t* data) const { return physical(raw(data)); }

  /// Writes `raw` (truncated to the field) into `data`.
  void put_raw(std::uint8_t* data, std::int64_t raw_value) const {
    const auto u = static_cast<std::uint64_t>(raw_value);
    for (int i = 0; i < length; ++i) {
      const int bit = start_bit + i;
      const auto mask = static_cast<std::uint8_t>(1U << (bit % 8));
      if (((u >> i) & 1U) != 0) {
        data[bit / 8] = static_cast<std::uint8_t>(data[bit / 8] | mask);
      } else {
        data[bit / 8] = static_cast<std::uint8_t>(data[bit / 8] & ~mask);
      }
    }
  }
};

struct Message {
  std::uint32_t id = 0;
  std::string name;
  int length = 0;  // bytes (the DBC "DLC" field holds the byte count for FD)
  std::string transmitter;
  bool fd = false;   // VFrameFormat StandardCAN_FD / ExtendedCAN_FD
  bool brs = false;  // CANFD_BRS 1
  std::vector<Signal> signals;

  const Signal* find(const std::string& n) const {
    for (const Signal& s : signals) {
      if (s.name == n) { return &s; }
    }
    return nullptr;
  }
  int index(const std::string& n) const {
    for (std::size_t i = 0; i < signals.size(); ++i) {
      if (signals[i].name == n) { return static_cast<int>(i); }
    }
    return -1;
  }
  /// The first signal that carries a non-zero value while the bit signal
  /// its ValidWhen attribute names is 0 (or names no signal of this
  /// message), else nullptr.
  const Signal* set_without_valid(const std::uint8_t* data) const {
    for (const Signal& s : signals) {
      if (s.valid_when.empty()) { continue; }
      const Signal* v = find(s.valid_when);
      if (v == nullptr || (v->raw(data) == 0 && s.raw(data) != 0)) { return &s; }
    }
    return nullptr;
  }
  /// Zeroes every signal whose ValidWhen bit is 0 (what a sender does).
  void clear_without_valid(std::uint8_t* data) const {
    for (const Signal& s : signals) {
      const Signal* v = s.valid_when.empty() ? nullptr : find(s.valid_when);
      if (v != nullptr && v->raw(data) == 0) { s.put_raw(data, 0); }
    }
  }
  /// Physical value of every signal, in `signals` order.
  std::vector<double> decode(const std::uint8_t* data) const {
    std::vector<double> v;
    v.reserve(signals.size());
    for (const Signal& s : signals) { v.push_back(s.decode(data)); }
    return v;
  }
};

struct Database {
  std::vector<Message> messages;
  std::vector<std::string> nodes;
  std::string error;  // empty when loaded

  const Message* find(std::uint32_t id) const {
    for (const Message& m : messages) {
      if (m.id == id) { return &m; }
    }
    return nullptr;
  }
  bool ok() const { return error.empty(); }
};

/// Parses the DBC text. Unknown sections are skipped; malformed BO_/SG_
/// lines and Motorola (@0) signals set `error`.
inline Database parse(const std::string& text) {
  Database db;
  const std::regex bo(R"(^BO_\s+(\d+)\s+(\w+)\s*:\s*(\d+)\s+(\w+)\s*$)");
  const std::regex sg(
      R"(^\s+SG_\s+(\w+)\s*:\s*(\d+)\|(\d+)@([01])([+-])\s*\(([^,]+),([^)]+)\)\s*\[([^|]+)\|([^\]]+)\]\s*\"([^\"]*)\"\s*(.*)$)");
  const std::regex sg_start(R"(^\s+SG_\s)");
  const std::regex bu(R"(^BU_\s*:(.*)$)");
  const std::regex ba_msg(R"(^BA_\s+\"(\w+)\"\s+BO_\s+(\d+)\s+(\S+)\s*;)");
  const std::regex ba_sig(R"(^BA_\s+\"ValidWhen\"\s+SG_\s+(\d+)\s+(\w+)\s+\"(\w*)\"\s*;)");
  const std::regex ba_def_def(R"(^BA_DEF_DEF_\s+\"(\w+)\"\s+(\S+)\s*;)");
  const std::regex vff_def(R"(^BA_DEF_\s+BO_\s+\"VFrameFormat\"\s+ENUM\s+(.*);)");
  std::vector<std::string> vff_values;
  std::string vff_default;
  std::string brs_default;
  std::map<std::uint32_t, std::string> vff_of;
  std::map<std::uint32_t, std::string> brs_of;
  std::vector<std::pair<std::pair<std::uint32_t, std::string>, std::string>> valid_when_of;  // (id, signal) → bit

  std::istringstream in(text);
  std::string line;
  Message* current = nullptr;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') { line.pop_back(); }
    std::smatch m;
    if (std::regex_match(line, m, bo)) {
      Message msg;
      msg.id = static_cast<std::uint32_t>(std::stoul(m[1]));
      msg.name = m[2];
      msg.length = std::stoi(m[3]);
      msg.transmitter = m[4];
      db.messages.push_back(msg);
      current = &db.messages.back();
      continue;
    }
    if (std::regex_search(line, sg_start)) {
      if (current == nullptr || !std::regex_match(line, m, sg)) {
        db.error = "line " + std::to_string(line_no) + ": malformed SG_";
        return db;
      }
      Signal s;
      s.name = m[1];
      s.start_bit = std::stoi(m[2]);
      s.length = std::stoi(m[3]);
      s.little_endian = m[4] == "1";
      s.is_signed = m[5] == "-";
      s.factor = std::stod(m[6]);
      s.offset = std::stod(m[7]);
      s.minimum = std::stod(m[8]);
      s.maximum = std::stod(m[9]);
      s.unit = m[10];
      s.receivers = m[11];
      if (!s.little_endian) {
        db.error = "line " + std::to_string(line_no) + ": big-endian signal not supported";
        return db;
      }
      if (s.length < 1 || s.length > 64 || s.start_bit + s.length > 8 * current->length) {
        db.error = "line " + std::to_string(line_no) + ": signal outside its message";
        return db;
      }
      current->signals.push_back(s);
      continue;
    }
    current = line.empty() ? nullptr : current;
    if (std::regex_match(line, m, bu)) {
      std::istringstream names(m[1].str());
      std::string n;
      while (names >> n) { db.nodes.push_back(n); }
    } else if (std::regex_search(line, m, vff_def)) {
      const std::regex item(R"(\"([^\"]*)\")");
      const std::string list = m[1];
      for (auto it = std::sregex_iterator(list.begin(), list.end(), item); it != std::sregex_iterator(); ++it) {
        vff_values.push_back((*it)[1]);
      }
    } else if (std::regex_search(line, m, ba_def_def)) {
      std::string v = m[2];
      if (v.size() >= 2 && v.front() == '"') { v = v.substr(1, v.size() - 2); }
      if (m[1] == "VFrameFormat") { vff_default = v; }
      if (m[1] == "CANFD_BRS") { brs_default = v; }
    } else if (std::regex_search(line, m, ba_sig)) {
      valid_when_of.push_back({{static_cast<std::uint32_t>(std::stoul(m[1])), m[2]}, m[3]});
    } else if (std::regex_search(line, m, ba_msg)) {
      const auto id = static_cast<std::uint32_t>(std::stoul(m[2]));
      if (m[1] == "VFrameFormat") { vff_of[id] = m[3]; }
      if (m[1] == "CANFD_BRS") { brs_of[id] = m[3]; }
    }
  }
  for (Message& msg : db.messages) {
    std::string vff = vff_default;
    if (auto it = vff_of.find(msg.id); it != vff_of.end()) {
      const int i = std::stoi(it->second);
      vff = (i >= 0 && i < static_cast<int>(vff_values.size())) ? vff_values[static_cast<std::size_t>(i)] : "";
    }
    msg.fd = vff == "StandardCAN_FD" || vff == "ExtendedCAN_FD";
    std::string brs = brs_default;
    if (auto it = brs_of.find(msg.id); it != brs_of.end()) { brs = it->second; }
    msg.brs = brs == "1";
  }
  for (const auto& [where, bit] : valid_when_of) {
    Message* msg = nullptr;
    for (Message& mm : db.messages) { msg = mm.id == where.first ? &mm : msg; }
    Signal* sig = nullptr;
    if (msg != nullptr) {
      for (Signal& s : msg->signals) { sig = s.name == where.second ? &s : sig; }
    }
    const Signal* qualifier = msg != nullptr ? msg->find(bit) : nullptr;
    if (sig == nullptr || qualifier == nullptr || qualifier->length != 1) {
      db.error = "ValidWhen of " + std::to_string(where.first) + " " + where.second + ": no such signal or not a bit";
      return db;
    }
    sig->valid_when = bit;
  }
  return db;
}

inline Database load(const std::string& path) {
  std::ifstream f(path);
  if (!f) {
    Database db;
    db.error = "cannot open " + path;
    return db;
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return parse(ss.str());
}

/// CRC-8 SAE J1850 (poly 0x1D, init 0xFF, xorout 0xFF), bit by bit — an
/// implementation independent of the codec's table.
inline std::uint8_t crc8_j1850_bitwise(const std::uint8_t* data, std::size_t n, std::uint8_t crc = 0xFF) {
  for (std::size_t i = 0; i < n; ++i) {
    crc = static_cast<std::uint8_t>(crc ^ data[i]);
    for (int b = 0; b < 8; ++b) {
      const unsigned shifted = static_cast<unsigned>(crc) << 1U;
      crc = static_cast<std::uint8_t>(((crc & 0x80U) != 0U ? shifted ^ 0x1DU : shifted) & 0xFFU);
    }
  }
  return crc;
}

/// The CB-i E2E CRC (PROTOCOL.md) of a frame: over the ID (low, high byte)
/// and bytes 1..length-1.
inline std::uint8_t e2e_crc(std::uint32_t id, const std::uint8_t* data, int length) {
  const std::uint8_t id_bytes[2] = {static_cast<std::uint8_t>(id & 0xFFU), static_cast<std::uint8_t>((id >> 8) & 0xFFU)};
  std::uint8_t crc = crc8_j1850_bitwise(id_bytes, 2);
  if (length > 1) { crc = crc8_j1850_bitwise(data + 1, static_cast<std::size_t>(length - 1), crc); }
  return static_cast<std::uint8_t>(crc ^ 0xFFU);
}

}  // namespace iwpgpe_test::dbc
