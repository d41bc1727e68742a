// A user of an explicitly instantiated arm plant (extern template in
// arm_plant.hpp): sim:extern_plant_not_recompiled checks with nm that this
// object calls, and defines none of, the plant's step/reset/configure and
// the dynamics' forward (they come from the iwpgpe::sim archive). Compiled again with
// IWPGPE_PLANT_SCALAR=long double (not instantiated by sim/) as the check's
// canary, which compiles them itself and must fail the check.
#include "iwpgpe_sim/arm_plant.hpp"

#ifndef IWPGPE_PLANT_SCALAR
#define IWPGPE_PLANT_SCALAR double
#endif

using PlantUser = iwpgpe::sim::ArmPlant<IWPGPE_PLANT_SCALAR>;
iwpgpe::Status use_extern_plant(PlantUser& plant);
iwpgpe::Status use_extern_plant(PlantUser& plant) {
  (void)plant.configure(plant.params());
  (void)plant.reset(PlantUser::JointVector::Zero(), PlantUser::JointVector::Zero());
  PlantUser::JointVector qdd_rad_s2;
  const PlantUser::JointVector zero = PlantUser::JointVector::Zero();
  (void)plant.dynamics().forward(zero, zero, zero, qdd_rad_s2);
  return plant.step(PlantUser::JointVector::Zero());
}
