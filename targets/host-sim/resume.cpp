// host-sim's run fingerprint and its checkpoint file (resume.hpp).
#include "resume.hpp"

#include <cstdio>
#include <cstring>
#include <sstream>
#include <type_traits>

#include "iwpgpe/port/file_store.hpp"
#include "learner_rows.hpp"

namespace host_sim {
namespace {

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
  // before the schema, so an older run's state (re-framed) still resumes.
  // A row after ABI 6 only when set, with its name: a new option left
  // unset keeps every fingerprint (an older run's record is then refused,
  // if at all, for its learner checkpoint's format version).
  for_each_learner_row([&](auto row) {
    using Row = decltype(row);
    if constexpr (Row::has_flag) {
      if constexpr (Row::later) {
        if (Row::of(o)) {
          mix(h, Row::name);
          mix_option(h, Row::of(o));
        }
      } else {
        mix_option(h, Row::of(o));
      }
    }
  });
  mix(h, o.fault_rate);
  mix(h, o.fault_seed);
  return h;
}

std::uint16_t task_id(const Options& o) {
  return o.task == "cart-pole" ? iwpgpe::port::kRunTaskCartPole : iwpgpe::port::kRunTaskReaching;
}

std::string refusal_message(iwpgpe::port::RunRecordStatus s) {
  using iwpgpe::port::RunRecordStatus;
  if (s == RunRecordStatus::kFingerprintMismatch) {
    return "the checkpoint was written by a run with other options (task, learner, seed, updates, learner or "
           "fault options): resume with the same ones";
  }
  if (s == RunRecordStatus::kWrongTask) { return "the checkpoint is of the other --task: resume with the same one"; }
  return std::string("the checkpoint is ") + iwpgpe::port::run_record_status_text(s) + " (" +
         iwpgpe::port::run_record_status_name(s) + ")";
}

bool save_record(const std::string& path, const std::uint8_t* record, std::size_t size, std::string& error) {
  iwpgpe::port::FileStore store;
  iwpgpe::Status s = store.init(path.c_str());
  if (s == iwpgpe::Status::kOk) { s = store.save(record, size); }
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
