// iwpgpe-py-checkpoint-peer — the C++ side of the Python module's checkpoint
// interchange test (tests/python/test_checkpoint_interchange.py): the
// library's PgpeLearner<double, 55, 64, 16> with no module in between.
//
//   iwpgpe-py-checkpoint-peer IN OUT K
//   iwpgpe-py-checkpoint-peer --bench K
//
// Loads the learner checkpoint IN ("-": a fresh default learner, seed 7),
// runs K ask/tell rounds of the default batch on the sphere f(θ) = −Σ (θ_j − 1)²
// (summed in index order)
// (draw, record_return, update: the tick controller's sequence), saves the
// learner to OUT and prints its mean, one number per line (%.17g). Exit 0,
// or 2 with the library's status name on stderr.
// --bench K: K rounds of the default batch (N = 2, P = 55: draw,
// record_return, update) with the returns bench_return(k, i), the reference
// of targets/python/bench.py's overhead figure; prints "ns_per_round X".
#include <chrono>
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
/// The k-th round's i-th return of the benchmark (bench.py uses the same).
double bench_return(long k, std::uint32_t i) { return static_cast<double>((k * 7 + static_cast<long>(i) * 3) % 11) * 0.1; }

int bench(long rounds) {
  auto learner = std::make_unique<Learner>();
  (void)learner->configure(Learner::default_config(), Learner::Vector::Zero(), 1U);
  Learner::Vector theta;
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < rounds; ++k) {
    for (std::uint32_t i = 0; i < learner->config().samples_per_update; ++i) {
      (void)learner->draw(theta);
      (void)learner->record_return(bench_return(k, i));
    }
    (void)learner->update();
  }
  const double ns = std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count();
  std::printf("ns_per_round %.1f\nmean0 %.17g\n", ns / static_cast<double>(rounds), learner->mean()[0]);
  return 0;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc == 3 && std::string(argv[1]) == "--bench") { return bench(std::strtol(argv[2], nullptr, 10)); }
  if (argc != 4) {
    std::fprintf(stderr, "usage: iwpgpe-py-checkpoint-peer IN|- OUT K | --bench K\n");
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
