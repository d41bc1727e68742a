#include <iwpgpe/iwpgpe.hpp>

int main() {
  static iwpgpe::PgpeLearner<float, 55, 64> learner;  // the instantiated reaching shape
  iwpgpe::PgpeLearner<float, 55, 64>::Vector theta;
  if (learner.draw(theta) != iwpgpe::Status::kOk) { return 1; }
  if (learner.record_return(1.0f) != iwpgpe::Status::kOk) { return 2; }
  return theta.allFinite() ? 0 : 3;
}
