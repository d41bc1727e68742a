// iwpgpe::core alone: a learner of an instantiated shape, drawn, fed, updated.
#include <iwpgpe/pgpe_learner.hpp>

int main() {
  static iwpgpe::PgpeLearner<float, 75, 64> learner;  // the instantiated cart-pole shape
  iwpgpe::PgpeLearner<float, 75, 64>::Vector theta;
  for (std::uint32_t n = 0; n < learner.config().samples_per_update; ++n) {
    if (learner.draw(theta) != iwpgpe::Status::kOk || !theta.allFinite()) { return 1; }
    if (learner.record_return(static_cast<float>(n)) != iwpgpe::Status::kOk) { return 2; }
  }
  if (learner.update() != iwpgpe::Status::kOk) { return 3; }
  return 0;
}
