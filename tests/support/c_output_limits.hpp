// Whether a C ABI output stays inside the configuration's joint limits:
// |torque| <= torque_max, |desired velocity| <= velocity_max, desired
// position in [position_min, position_max], every joint. Written with !(…)
// so a NaN anywhere counts as outside. Shared by the property test
// (tests/control) and the checkpoint-load fuzzer (tests/fuzz); allocates
// nothing.
#pragma once

#include <cmath>

#include "iwpgpe_c/iwpgpe.h"

namespace iwpgpe_test {

inline bool c_output_within_limits(const iwpgpe_config& c, const iwpgpe_output& o) {
  for (int j = 0; j < IWPGPE_JOINTS; ++j) {
    if (!(std::fabs(o.torque_Nm[j]) <= c.torque_max_Nm[j]) ||
        !(std::fabs(o.desired_velocity_rad_s[j]) <= c.velocity_max_rad_s[j]) ||
        !(o.desired_position_rad[j] >= c.position_min_rad[j] && o.desired_position_rad[j] <= c.position_max_rad[j])) {
      return false;
    }
  }
  return true;
}

}  // namespace iwpgpe_test
