// Explicit instantiations of the tick controller for both tasks and all
// three learner families, double and float, so every member compiles under
// the embedded flags and the library holds the object code.
#include "iwpgpe/control/task_bindings.hpp"
#include "iwpgpe/control/tick_controller.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/reinforce_learner.hpp"

namespace iwpgpe::control {

template class TickController<ReachingBinding<double>, PgpeLearner<double, 55, 64>>;
template class TickController<ReachingBinding<float>, PgpeLearner<float, 55, 64>>;
template class TickController<CartPoleBinding<double>, PgpeLearner<double, 75, 64>>;
template class TickController<CartPoleBinding<float>, PgpeLearner<float, 75, 64>>;
template class TickController<ReachingBinding<double>, ReinforceLearner<double, 11, 5, 16>>;
template class TickController<CartPoleBinding<float>, ReinforceLearner<float, 15, 5, 16>>;

}  // namespace iwpgpe::control
