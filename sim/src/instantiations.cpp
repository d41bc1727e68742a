// Explicit instantiations of every sim/ template for float and double, so
// that the library has objects (nm / link checks) and every member compiles
// under the embedded flags for both scalars.
#include "iwpgpe_sim/arm_dynamics.hpp"
#include "iwpgpe_sim/arm_plant.hpp"
#include "iwpgpe_sim/fault_injector.hpp"
#include "iwpgpe_sim/torque_sensor.hpp"
#include "iwpgpe_sim/wii_cart_pole_rig.hpp"

namespace iwpgpe::sim {
template class ArmDynamics<float>;
template class ArmDynamics<double>;
template class ArmPlant<float>;
template class ArmPlant<double>;
template class WiiCartPoleRig<float>;
template class WiiCartPoleRig<double>;
template class FaultInjector<float, 5, 3>;
template class FaultInjector<double, 5, 3>;
template class FaultInjector<float, 5, 4>;
template class FaultInjector<double, 5, 4>;
template class TorqueSensor<float, 5>;
template class TorqueSensor<double, 5>;
template ArmParams<float> default_arm_params<float>() noexcept;
template ArmParams<double> default_arm_params<double>() noexcept;
}  // namespace iwpgpe::sim
