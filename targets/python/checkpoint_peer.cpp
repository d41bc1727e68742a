// iwpgpe-py-checkpoint-peer — the C++ side of the Python module's checkpoint
// interchange test (tests/python/test_checkpoint_interchange.py): the
// library's PgpeLearner<double, 55, 64, 16> with no module in between.
//
//   iwpgpe-py-checkpoint-peer IN OUT K
//
// Loads the learner checkpoint IN ("-": a fresh default learner, seed 7),
// runs K ask/tell rounds of the default batch on the sphere f(θ) = −Σ (θ_j − 1)²
// (summed in index order)
// (draw, record_return, update: the tick controller's sequence), saves the
// learner to OUT and prints its mean, one number per line (%.17g). Exit 0,
// or 2 with the library's status name on stderr.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <string>
#include <vector>

#include "iwpgpe/pgpe_learner.hpp"

namespace {
using Learner = iwpgpe::PgpeLearner<double, 55, 64, 16>;

int fail(const char* what, iwpgpe::Status s) {
  std::fprintf(stderr, "iwpgpe-py-checkpoint-peer: %s: %s\n", what, iwpgpe::status_name(s));
  return 2;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: iwpgpe-py-checkpoint-peer IN|- OUT K\n");
    return 2;
  }
  auto learner = std::make_unique<Learner>();
  const std::string in = argv[1];
  if (in == "-") {
    const iwpgpe::Status s = learner->configure(Learner::default_config(), Learner::Vector::Zero(), 7U);
    if (s != iwpgpe::Status::kOk) { return fail("configure", s); }
  } else {
    std::ifstream f(in, std::ios::binary);
    const std::vector<std::uint8_t> blob((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    const iwpgpe::Status s = learner->load(blob.data(), blob.size());
    if (s != iwpgpe::Status::kOk) { return fail("load", s); }
  }
  const long rounds = std::strtol(argv[3], nullptr, 10);
  for (long k = 0; k < rounds; ++k) {
    for (std::uint32_t i = 0; i < learner->config().samples_per_update; ++i) {
      Learner::Vector theta;
      iwpgpe::Status s = learner->draw(theta);
      if (s != iwpgpe::Status::kOk) { return fail("draw", s); }
      double f = 0;  // in index order, as the test's Python sums it
      for (int j = 0; j < 55; ++j) { f += (theta[j] - 1.0) * (theta[j] - 1.0); }
      s = learner->record_return(-f);
      if (s != iwpgpe::Status::kOk) { return fail("record_return", s); }
    }
    (void)learner->update();
  }
  std::vector<std::uint8_t> out(Learner::kCheckpointBytes);
  std::size_t written = 0;
  const iwpgpe::Status s = learner->save(out.data(), out.size(), &written);
  if (s != iwpgpe::Status::kOk) { return fail("save", s); }
  std::ofstream(argv[2], std::ios::binary).write(reinterpret_cast<const char*>(out.data()),
                                                  static_cast<std::streamsize>(written));
  for (int i = 0; i < 55; ++i) { std::printf("%.17g\n", learner->mean()[i]); }
  return 0;
}
