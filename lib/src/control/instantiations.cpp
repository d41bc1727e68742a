// Explicit instantiations of the tick controller's building blocks at the
// robot's shape (5 joints; 3 or 4 measurements), float and double. Each is
// declared `extern template` in its header, so users of these types link
// this object code; the link check (tests/core) scans it. The controller
// itself is instantiated over the paper's tasks in the iwpgpe::c archive
// (src/c/paper_controllers.cpp): control/ never sees the tasks.
#include "iwpgpe/control/clamp.hpp"
#include "iwpgpe/control/controller_config.hpp"
#include "iwpgpe/control/homing.hpp"
#include "iwpgpe/control/input_guard.hpp"
#include "iwpgpe/control/tracking_monitor.hpp"

namespace iwpgpe::control {

template class InputGuard<float, 5, 3>;
template class InputGuard<double, 5, 3>;
template class InputGuard<float, 5, 4>;
template class InputGuard<double, 5, 4>;
template class TrackingMonitor<float, 5>;
template class TrackingMonitor<double, 5>;
template class MinJerkPath<float, 5>;
template class MinJerkPath<double, 5>;
template struct ControllerConfig<float, 5>;
template struct ControllerConfig<double, 5>;
template ClampResult clamp_box<float, 5>(Eigen::Matrix<float, 5, 1>&, const Eigen::Matrix<float, 5, 1>&,
                                        const Eigen::Matrix<float, 5, 1>&, const Eigen::Matrix<float, 5, 1>&) noexcept;
template ClampResult clamp_box<double, 5>(Eigen::Matrix<double, 5, 1>&, const Eigen::Matrix<double, 5, 1>&,
                                         const Eigen::Matrix<double, 5, 1>&,
                                         const Eigen::Matrix<double, 5, 1>&) noexcept;
template ClampResult clamp_abs<float, 5>(Eigen::Matrix<float, 5, 1>&, const Eigen::Matrix<float, 5, 1>&) noexcept;
template ClampResult clamp_abs<double, 5>(Eigen::Matrix<double, 5, 1>&, const Eigen::Matrix<double, 5, 1>&) noexcept;

}  // namespace iwpgpe::control
