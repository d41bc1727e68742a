// host-sim's checkpoint record and CSV bookkeeping (resume.hpp).
#include "resume.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>
#include <type_traits>

#include "iwpgpe/checkpoint.hpp"
#include "iwpgpe/port/file_store.hpp"
#include "learner_rows.hpp"

namespace host_sim {
namespace {

constexpr std::uint32_t kRecordMagic = 0x53485749U;  // "IWHS"
constexpr std::uint16_t kRecordVersion = 1U;
constexpr std::size_t kRecordHeaderBytes = 4U + 2U + 2U + 8U + 4U * 3U + 8U + 8U + 8U + 4U;

template <class T>
void mix(std::uint64_t& h, const T& value) {
  std::ostringstream s;
  s.precision(17);
  s << value << '|';
  for (const char c : s.str()) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001B3ULL;
  }
}
template <class T>
void mix(std::uint64_t& h, const std::optional<T>& value) {
  if (value) {
    mix(h, *value);
  } else {
    mix(h, "-");
  }
}
template <class E>
void mix_enum(std::uint64_t& h, const std::optional<E>& value) {
  if (value) {
    mix(h, static_cast<int>(*value));
  } else {
    mix(h, "-");
  }
}

template <class T>
void mix_option(std::uint64_t& h, const std::optional<T>& value) {
  if constexpr (std::is_enum_v<T>) {
    mix_enum(h, value);
  } else {
    mix(h, value);
  }
}

}  // namespace

std::uint64_t fingerprint(const Options& o) {
  std::uint64_t h = 0xCBF29CE484222325ULL;
  mix(h, o.task);
  mix(h, o.learner);
  mix(h, o.paper_preset);
  mix(h, o.seed);
  mix(h, o.updates);
  mix(h, o.trials);
  // The learner options, one per row of iwpgpe/pgpe_schema.h with a flag (the
  // estimator has none: --learner), in learner_rows.hpp's order: the order
  // before the schema, so older run records still resume.
  for_each_learner_row([&](auto row) {
    using Row = decltype(row);
    if constexpr (Row::has_flag) { mix_option(h, Row::of(o)); }
  });
  mix(h, o.fault_rate);
  mix(h, o.fault_seed);
  return h;
}

void encode_record(std::uint64_t fp, const Progress& p, const std::uint8_t* learner, std::size_t learner_size,
                   std::vector<std::uint8_t>& out) {
  out.resize(kRecordHeaderBytes + learner_size);
  iwpgpe::checkpoint::Writer w(out.data(), out.size());
  w.u32(kRecordMagic);
  w.u16(kRecordVersion);
  w.u16(0U);
  w.u64(fp);
  w.u32(p.rows);
  w.u32(p.trials);
  w.u32(p.batch_trials);
  w.real(p.batch_return_sum);
  w.u64(p.attempts);
  w.u64(p.faults);
  w.u32(static_cast<std::uint32_t>(learner_size));
  std::memcpy(out.data() + kRecordHeaderBytes, learner, learner_size);
}

bool decode_record(const std::vector<std::uint8_t>& record, std::uint64_t fp, Progress& p,
                   std::vector<std::uint8_t>& learner, std::string& error) {
  if (record.size() < kRecordHeaderBytes) {
    error = "the checkpoint is too short to be host-sim's";
    return false;
  }
  iwpgpe::checkpoint::Reader r(record.data(), record.size());
  if (r.u32() != kRecordMagic) {
    error = "the checkpoint is not host-sim's (magic)";
    return false;
  }
  if (r.u16() != kRecordVersion || r.u16() != 0U) {
    error = "the checkpoint is of another host-sim version";
    return false;
  }
  if (r.u64() != fp) {
    error = "the checkpoint was written by a run with other options (task, learner, seed, updates, learner or "
            "fault options): resume with the same ones";
    return false;
  }
  Progress q;
  q.rows = r.u32();
  q.trials = r.u32();
  q.batch_trials = r.u32();
  q.batch_return_sum = r.real<double>();
  q.attempts = r.u64();
  q.faults = r.u64();
  const std::uint32_t size = r.u32();
  if (size != record.size() - kRecordHeaderBytes) {
    error = "the checkpoint's learner part has the wrong size";
    return false;
  }
  learner.assign(record.begin() + static_cast<std::ptrdiff_t>(kRecordHeaderBytes), record.end());
  p = q;
  return true;
}

bool save_record(const std::string& path, const std::vector<std::uint8_t>& record, std::string& error) {
  iwpgpe::port::FileStore store;
  iwpgpe::Status s = store.init(path.c_str());
  if (s == iwpgpe::Status::kOk) { s = store.save(record.data(), record.size()); }
  if (s != iwpgpe::Status::kOk) {
    error = std::string("cannot write the checkpoint ") + path + ": " + iwpgpe::status_name(s) + " (" +
            std::strerror(store.last_errno()) + ")";
    return false;
  }
  return true;
}

int load_record(const std::string& path, std::vector<std::uint8_t>& record, std::string& error) {
  iwpgpe::port::FileStore store;
  iwpgpe::Status s = store.init(path.c_str());
  if (s != iwpgpe::Status::kOk) {
    error = std::string("bad checkpoint path ") + path + ": " + iwpgpe::status_name(s);
    return -1;
  }
  record.assign(1U << 20U, 0U);
  std::size_t size = 0;
  s = store.load(record.data(), record.size(), &size);
  if (s == iwpgpe::Status::kNoData) { return 0; }
  if (s != iwpgpe::Status::kOk) {
    error = std::string("cannot read the checkpoint ") + path + ": " + iwpgpe::status_name(s);
    return -1;
  }
  record.resize(size);
  return 1;
}

}  // namespace host_sim
