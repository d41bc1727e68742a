// iwpgpe-cbi-controller's checkpoint step (targets/cbi-controller/
// run_loop.hpp, offer_checkpoint): a learner serialisation that fails offers
// no record — the staging buffer's older learner bytes never go out under
// the new row and trial counts — and is counted, the count only going up and
// printed on the checkpoints' summary line (summary.hpp). Against the real
// CheckpointWriter and its file; the failure forced by a buffer capacity
// below the learner's checkpoint size (save()'s one refusal: kTruncated).
#include <fcntl.h>
#include <unistd.h>

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "checkpoint_writer.hpp"
#include "controller_loop.hpp"
#include "iwpgpe/port/file_store.hpp"
#include "iwpgpe/port/run_record.hpp"
#include "run_loop.hpp"
#include "summary.hpp"

namespace {

using Learner = cbi::ControllerLoop<cbi::ReachingMeasurement>::Learner;
namespace port = iwpgpe::port;

std::vector<std::uint8_t> read_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<std::uint8_t>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

/// The learner's serialisation now (what a good checkpoint carries).
std::vector<std::uint8_t> learner_bytes(const Learner& l) {
  std::vector<std::uint8_t> b(Learner::kCheckpointBytes);
  REQUIRE(l.save(b.data(), b.size()) == iwpgpe::Status::kOk);
  return b;
}

/// The run record in the checkpoint file, and its learner bytes.
struct Stored {
  port::RunRecord record;
  std::vector<std::uint8_t> learner;
};
Stored stored(const std::string& path) {
  port::FileStore in;
  REQUIRE(in.init(path.c_str()) == iwpgpe::Status::kOk);
  std::vector<std::uint8_t> blob(port::run_record_bytes(Learner::kCheckpointBytes));
  std::size_t size = 0;
  REQUIRE(in.load(blob.data(), blob.size(), &size) == iwpgpe::Status::kOk);
  Stored s;
  const std::uint8_t* learner = nullptr;
  std::size_t learner_size = 0;
  REQUIRE(port::decode_run_record(blob.data(), size, port::kRunTaskReaching, 0U, &s.record, &learner,
                                  &learner_size) == port::RunRecordStatus::kOk);
  s.learner.assign(learner, learner + learner_size);
  return s;
}

port::RunRecord progress(std::uint32_t rows, std::uint32_t trials) {
  port::RunRecord r;
  r.task = port::kRunTaskReaching;
  r.rows = rows;
  r.trials = trials;
  r.batch_trials = trials;
  r.batch_return_sum = 0.5 * trials;
  return r;
}

/// What `f` prints on stdout.
template <class F>
std::string stdout_of(F&& f) {
  const std::string path = std::string(IWPGPE_CHECKPOINT_OFFER_TEST_DIR) + "/stdout.txt";
  std::fflush(stdout);
  const int saved = dup(1);
  const int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
  REQUIRE((saved >= 0 && fd >= 0));
  dup2(fd, 1);
  f();
  std::fflush(stdout);
  dup2(saved, 1);
  close(fd);
  close(saved);
  const auto bytes = read_bytes(path);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace

TEST_CASE("a failed learner serialisation offers no checkpoint and is counted in the summary") {
  const std::string path = std::string(IWPGPE_CHECKPOINT_OFFER_TEST_DIR) + "/checkpoint.bin";
  std::remove(path.c_str());
  auto learner = std::make_unique<Learner>();
  REQUIRE(learner->configure(Learner::default_config(), Learner::Vector::Zero(), 3U) == iwpgpe::Status::kOk);
  cbi::CheckpointWriter writer;
  std::string err;
  REQUIRE(writer.start(path, Learner::kCheckpointBytes, err));
  std::uint64_t failures = 0;

  // A good checkpoint: row 1, one trial, the learner as it is.
  const auto first = learner_bytes(*learner);
  REQUIRE(cbi_controller::offer_checkpoint(*learner, writer, Learner::kCheckpointBytes, progress(1, 1), failures) ==
          iwpgpe::Status::kOk);
  REQUIRE(writer.flush());
  CHECK(failures == 0U);
  CHECK(writer.written() == 1U);
  const auto file_first = read_bytes(path);
  CHECK(stored(path).record.rows == 1U);
  CHECK(stored(path).learner == first);

  // The learner moves on; its next serialisation fails (a buffer one byte
  // short): nothing is offered, the file keeps the first record, byte for
  // byte — not row 2 with the first learner's bytes.
  REQUIRE(learner->configure(Learner::default_config(), Learner::Vector::Constant(0.25), 4U) == iwpgpe::Status::kOk);
  REQUIRE(learner_bytes(*learner) != first);
  CHECK(cbi_controller::offer_checkpoint(*learner, writer, Learner::kCheckpointBytes - 1U, progress(2, 2),
                                         failures) == iwpgpe::Status::kTruncated);
  CHECK(failures == 1U);
  REQUIRE(writer.flush());
  CHECK(writer.written() == 1U);
  CHECK(writer.superseded() == 0U);
  CHECK(read_bytes(path) == file_first);
  // Again: the count only goes up.
  CHECK(cbi_controller::offer_checkpoint(*learner, writer, 0U, progress(3, 3), failures) ==
        iwpgpe::Status::kTruncated);
  CHECK(failures == 2U);
  REQUIRE(writer.flush());
  CHECK(read_bytes(path) == file_first);

  // A good one again carries the learner as it is now, with its own counts.
  const auto now = learner_bytes(*learner);
  REQUIRE(cbi_controller::offer_checkpoint(*learner, writer, Learner::kCheckpointBytes, progress(4, 4), failures) ==
          iwpgpe::Status::kOk);
  CHECK(failures == 2U);
  REQUIRE(writer.flush());
  CHECK(writer.written() == 2U);
  const Stored last = stored(path);
  CHECK(last.record.rows == 4U);
  CHECK(last.record.trials == 4U);
  CHECK(last.learner == now);

  // The checkpoints' summary line reports the count.
  const std::string text = stdout_of([&] { cbi_controller::finish_checkpoints(writer, 0U, failures); });
  INFO(text);
  CHECK(text.find("summary: checkpoints_written=2 checkpoint_failures=0 superseded=0 checkpoint_save_failures=2 ") !=
        std::string::npos);
}

TEST_CASE("the failed-serialisation count saturates instead of wrapping") {
  const std::string path = std::string(IWPGPE_CHECKPOINT_OFFER_TEST_DIR) + "/saturate.bin";
  auto learner = std::make_unique<Learner>();
  cbi::CheckpointWriter writer;
  std::string err;
  REQUIRE(writer.start(path, Learner::kCheckpointBytes, err));
  std::uint64_t failures = UINT64_MAX - 1U;
  CHECK(cbi_controller::offer_checkpoint(*learner, writer, 0U, progress(1, 1), failures) ==
        iwpgpe::Status::kTruncated);
  CHECK(failures == UINT64_MAX);
  CHECK(cbi_controller::offer_checkpoint(*learner, writer, 0U, progress(1, 1), failures) ==
        iwpgpe::Status::kTruncated);
  CHECK(failures == UINT64_MAX);
  REQUIRE(writer.flush());
  CHECK(writer.written() == 0U);
}
