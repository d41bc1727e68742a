// cbi_fields.hpp — test-side map from the DBC's signal names (port/dbc/cbi.dbc)
// to the fields of the codec's message structs, so the tests can drive the
// codec signal by signal and compare with the DBC reader's decode. The E2E
// signals (CRC, Counter) and the *Reserved* signals have no struct field.
// One field depends on another: JointState's MeasuredTorqueN carries a
// value only with JointNTorqueValid set (DBC attribute ValidWhen);
// base_message() and make_consistent() below keep a message encodable.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "iwpgpe/port/cbi_protocol.hpp"

namespace iwpgpe_test::cbi_fields {

namespace cbi = iwpgpe::port::cbi;

template <typename T>
struct Field {
  std::string signal;
  std::function<double(const T&)> get;
  std::function<void(T&, double)> set;
};

inline std::string idx(const char* base, int j) { return std::string(base) + std::to_string(j); }

template <typename T>
Field<T> bit_field(std::string name, std::uint8_t T::*member, int bit) {
  return {std::move(name), [member, bit](const T& t) { return static_cast<double>((t.*member >> bit) & 1U); },
          [member, bit](T& t, double v) {
            const auto mask = static_cast<std::uint8_t>(1U << bit);
            t.*member = static_cast<std::uint8_t>(v != 0.0 ? (t.*member | mask) : (t.*member & ~mask));
          }};
}

inline std::vector<Field<cbi::Sync>> fields(const cbi::Sync*) {
  return {{"Cycle", [](const cbi::Sync& m) { return static_cast<double>(m.cycle); },
           [](cbi::Sync& m, double v) { m.cycle = static_cast<std::uint32_t>(v); }}};
}

inline std::vector<Field<cbi::JointCommand>> fields(const cbi::JointCommand*) {
  using M = cbi::JointCommand;
  std::vector<Field<M>> f;
  for (int j = 0; j < cbi::kJoints; ++j) {
    f.push_back({idx("DesiredPosition", j), [j](const M& m) { return m.desired_position_rad[j]; },
                 [j](M& m, double v) { m.desired_position_rad[j] = v; }});
    f.push_back({idx("DesiredVelocity", j), [j](const M& m) { return m.desired_velocity_rad_s[j]; },
                 [j](M& m, double v) { m.desired_velocity_rad_s[j] = v; }});
    f.push_back({idx("Torque", j), [j](const M& m) { return m.torque_Nm[j]; }, [j](M& m, double v) { m.torque_Nm[j] = v; }});
  }
  return f;
}

inline std::vector<Field<cbi::JointState>> fields(const cbi::JointState*) {
  using M = cbi::JointState;
  std::vector<Field<M>> f;
  f.push_back({"Cycle", [](const M& m) { return static_cast<double>(m.cycle); },
               [](M& m, double v) { m.cycle = static_cast<std::uint16_t>(v); }});
  static const char* const kBits[6] = {"Enabled",    "AtLimit",          "OverTemperature",
                                       "DriveFault", "ReadingSaturated", "TorqueValid"};
  for (int j = 0; j < cbi::kJoints; ++j) {
    f.push_back({idx("Position", j), [j](const M& m) { return m.position_rad[j]; },
                 [j](M& m, double v) { m.position_rad[j] = v; }});
    f.push_back({idx("Velocity", j), [j](const M& m) { return m.velocity_rad_s[j]; },
                 [j](M& m, double v) { m.velocity_rad_s[j] = v; }});
    for (int b = 0; b < 6; ++b) {
      f.push_back({idx("Joint", j) + kBits[b],
                   [j, b](const M& m) { return static_cast<double>((m.joint_status[j] >> b) & 1U); },
                   [j, b](M& m, double v) {
                     const auto mask = static_cast<std::uint8_t>(1U << b);
                     m.joint_status[j] =
                         static_cast<std::uint8_t>(v != 0.0 ? (m.joint_status[j] | mask) : (m.joint_status[j] & ~mask));
                   }});
    }
    f.push_back({idx("MeasuredTorque", j), [j](const M& m) { return m.torque_Nm[j]; },
                 [j](M& m, double v) { m.torque_Nm[j] = v; }});
  }
  return f;
}

// A message to set one field of at a time: zero, except that JointState
// has every torque marked valid (so each MeasuredTorque value is encodable).
template <typename T>
T base_message(const T*) {
  return T{};
}
inline cbi::JointState base_message(const cbi::JointState*) {
  cbi::JointState m;
  for (auto& st : m.joint_status) { st = cbi::kJointTorqueValid; }
  return m;
}

// After setting every field independently: zero the fields whose valid bit
// is clear (JointState's torque without kJointTorqueValid), as a robot does.
template <typename T>
void make_consistent(T&) {}
inline void make_consistent(cbi::JointState& m) {
  for (int j = 0; j < cbi::kJoints; ++j) {
    if ((m.joint_status[j] & cbi::kJointTorqueValid) == 0) { m.torque_Nm[j] = 0.0; }
  }
}

inline std::vector<Field<cbi::Gyro>> fields(const cbi::Gyro*) {
  using M = cbi::Gyro;
  std::vector<Field<M>> f;
  f.push_back({"Cycle", [](const M& m) { return static_cast<double>(m.cycle); },
               [](M& m, double v) { m.cycle = static_cast<std::uint16_t>(v); }});
  const char* const axes[3] = {"RateX", "RateY", "RateZ"};
  for (int i = 0; i < 3; ++i) {
    f.push_back({axes[i], [i](const M& m) { return m.rate_rad_s[i]; }, [i](M& m, double v) { m.rate_rad_s[i] = v; }});
  }
  return f;
}

inline std::vector<Field<cbi::ControllerHeartbeat>> fields(const cbi::ControllerHeartbeat*) {
  using M = cbi::ControllerHeartbeat;
  return {{"EnableRequest", [](const M& m) { return m.enable ? 1.0 : 0.0; }, [](M& m, double v) { m.enable = v != 0.0; }},
          {"Phase", [](const M& m) { return static_cast<double>(m.phase); },
           [](M& m, double v) { m.phase = static_cast<std::uint8_t>(v); }},
          {"FaultReason", [](const M& m) { return static_cast<double>(m.fault_reason); },
           [](M& m, double v) { m.fault_reason = static_cast<std::uint8_t>(v); }},
          {"Updates", [](const M& m) { return static_cast<double>(m.updates); },
           [](M& m, double v) { m.updates = static_cast<std::uint16_t>(v); }}};
}

inline std::vector<Field<cbi::RobotFault>> fields(const cbi::RobotFault*) {
  using M = cbi::RobotFault;
  std::vector<Field<M>> f = {bit_field<M>("EStop", &M::flags, 0), bit_field<M>("FaultActive", &M::flags, 1),
                             bit_field<M>("CommandTimeout", &M::flags, 2),
                             {"FaultCode", [](const M& m) { return static_cast<double>(m.fault_code); },
                              [](M& m, double v) { m.fault_code = static_cast<std::uint8_t>(v); }}};
  for (int j = 0; j < cbi::kJoints; ++j) { f.push_back(bit_field<M>(idx("JointMask", j), &M::joint_mask, j)); }
  return f;
}

// The struct of a message inside a decoded cbi::Message.
inline const cbi::Sync& part(const cbi::Message& m, const cbi::Sync*) { return m.sync; }
inline const cbi::JointCommand& part(const cbi::Message& m, const cbi::JointCommand*) { return m.joint_command; }
inline const cbi::JointState& part(const cbi::Message& m, const cbi::JointState*) { return m.joint_state; }
inline const cbi::Gyro& part(const cbi::Message& m, const cbi::Gyro*) { return m.gyro; }
inline const cbi::ControllerHeartbeat& part(const cbi::Message& m, const cbi::ControllerHeartbeat*) { return m.heartbeat; }
inline const cbi::RobotFault& part(const cbi::Message& m, const cbi::RobotFault*) { return m.robot_fault; }

inline cbi::MessageId id_of(const cbi::Sync*) { return cbi::MessageId::kSync; }
inline cbi::MessageId id_of(const cbi::JointCommand*) { return cbi::MessageId::kJointCommand; }
inline cbi::MessageId id_of(const cbi::JointState*) { return cbi::MessageId::kJointState; }
inline cbi::MessageId id_of(const cbi::Gyro*) { return cbi::MessageId::kGyro; }
inline cbi::MessageId id_of(const cbi::ControllerHeartbeat*) { return cbi::MessageId::kControllerHeartbeat; }
inline cbi::MessageId id_of(const cbi::RobotFault*) { return cbi::MessageId::kRobotFault; }

}  // namespace iwpgpe_test::cbi_fields
