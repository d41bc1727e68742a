// iwpgpe_sim/torque_sensor.hpp — the drives' joint-torque sensors of the
// simulated robot: what the controller reads as τ^meas (ControlInput::
// torque_Nm) for the torque the plant applied over the last period
// (ArmPlant::applied_torque_Nm, after any actuation fault).
//
//   τ^meas_j = round((τ_j + offset_j + n_j) / resolution) · resolution,
//   n_j ~ N(0, noise_stddev²), independent per joint and tick.
//
// Defaults, stated so the drive-torque check is tuned against them (the
// CB-i drives' strain gauges are of this order; the bus carries τ at 0.01 N·m,
// port/PROTOCOL.md): offsets +0.08, −0.05, +0.10, −0.07, +0.04 N·m (joint
// order of the arm), noise σ = 0.03 N·m, resolution 0.01 N·m.
//
// Deterministic per seed. Heap-free, exception-free; measure() O(J), no memory.
#pragma once

#include <cmath>
#include <cstdint>

#include <Eigen/Core>

#include "iwpgpe/rng.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe::sim {

template <typename Scalar, int J>
class TorqueSensor {
 public:
  static_assert(J > 0, "no joints");
  using JointVector = Eigen::Matrix<Scalar, J, 1>;

  struct Params {
    JointVector offset_Nm = default_offsets();
    Scalar noise_stddev_Nm = static_cast<Scalar>(0.03);
    Scalar resolution_Nm = static_cast<Scalar>(0.01);  ///< 0: no quantisation
  };

  TorqueSensor() noexcept = default;

  /// Replaces the parameters and restarts the noise from `seed`.
  /// kInvalidConfig (nothing changes): a non-finite or |offset| > 10 N·m
  /// offset, a negative or non-finite σ or resolution. O(J).
  Status configure(const Params& p, std::uint64_t seed) noexcept {
    bool ok = std::isfinite(p.noise_stddev_Nm) && p.noise_stddev_Nm >= 0 && std::isfinite(p.resolution_Nm) &&
              p.resolution_Nm >= 0;
    for (int j = 0; j < J; ++j) { ok = ok && std::abs(p.offset_Nm[j]) <= Scalar(10); }  // NaN fails too
    if (!ok) { return Status::kInvalidConfig; }
    params_ = p;
    normal_ = NormalSampler<Scalar>(Pcg32(seed));
    return Status::kOk;
  }

  /// The reading of the applied torque `applied_Nm`. Cannot fail (a
  /// non-finite applied torque reads as NaN). O(J): J normal deviates.
  void measure(const JointVector& applied_Nm, JointVector& measured_Nm) noexcept {
    for (int j = 0; j < J; ++j) {
      Scalar v = applied_Nm[j] + params_.offset_Nm[j];
      if (params_.noise_stddev_Nm > 0) { v += params_.noise_stddev_Nm * normal_.next(); }
      if (params_.resolution_Nm > 0) { v = std::round(v / params_.resolution_Nm) * params_.resolution_Nm; }
      measured_Nm[j] = v;
    }
  }

  const Params& params() const noexcept { return params_; }

  static JointVector default_offsets() noexcept {
    JointVector o;
    const Scalar k[5] = {static_cast<Scalar>(0.08), static_cast<Scalar>(-0.05), static_cast<Scalar>(0.10),
                         static_cast<Scalar>(-0.07), static_cast<Scalar>(0.04)};
    for (int j = 0; j < J; ++j) { o[j] = k[j % 5]; }
    return o;
  }

 private:
  Params params_{};
  NormalSampler<Scalar> normal_{Pcg32(0U)};
};

// Instantiated once, in sim/src/instantiations.cpp: users of these
// scalars do not compile them again.
extern template class TorqueSensor<float, 5>;
extern template class TorqueSensor<double, 5>;

}  // namespace iwpgpe::sim
