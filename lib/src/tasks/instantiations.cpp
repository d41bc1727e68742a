// Explicit instantiations of the paper's two tasks, their controller
// bindings, the arm model's kinematics and the virtual cart-pole, float and
// double. Each is declared `extern template` in its
// header, so users of these types link this object code; the link check
// (tests/core) scans it.
#include "iwpgpe/tasks/arm_model.hpp"
#include "iwpgpe/tasks/cart_pole_plant.hpp"
#include "iwpgpe/tasks/cart_pole_task.hpp"
#include "iwpgpe/tasks/reaching_task.hpp"
#include "iwpgpe/tasks/task_bindings.hpp"

namespace iwpgpe::tasks {

template struct ReachingTask<float>;
template struct ReachingTask<double>;
template struct CartPoleTask<float>;
template struct CartPoleTask<double>;
template struct ArmKinematics<float>;
template struct ArmKinematics<double>;
template ArmModel<float> default_arm_model<float>() noexcept;
template ArmModel<double> default_arm_model<double>() noexcept;
template class CartPolePlant<float>;
template class CartPolePlant<double>;

}  // namespace iwpgpe::tasks

namespace iwpgpe::control {

template struct ReachingBinding<float>;
template struct ReachingBinding<double>;
template struct CartPoleBinding<float>;
template struct CartPoleBinding<double>;

}  // namespace iwpgpe::control
