// The IEEE 754 single-precision classes every safety-relevant input field is
// tried with (issue 32): ±0, ± smallest subnormal, ± smallest normal, ±
// largest finite, ±∞, quiet NaN of either sign and a signalling NaN, plus
// each configured limit and one ulp either side. Shared by the controller's
// (tests/control/test_float_classes.cpp) and the C ABI's
// (tests/c_abi/test_c_abi_float_classes.cpp) exhaustive tests; host-only
// (std::string, std::vector).
#pragma once

#include <catch2/catch.hpp>

#include <cfloat>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace iwpgpe_test {

inline bool is_signalling(float x) {
  std::uint32_t u;
  std::memcpy(&u, &x, sizeof u);
  return (u & 0x7F800000U) == 0x7F800000U && (u & 0x007FFFFFU) != 0U && (u & 0x00400000U) == 0U;
}
inline bool is_signalling(double x) {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return (u & 0x7FF0000000000000ULL) == 0x7FF0000000000000ULL && (u & 0x000FFFFFFFFFFFFFULL) != 0U &&
         (u & 0x0008000000000000ULL) == 0U;
}
inline bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

struct FloatClass {
  float value;
  std::string name;
};

inline std::string hexfloat(float v) {
  std::ostringstream s;
  s << std::hexfloat << static_cast<double>(v);
  return s.str();
}

/// The classes every field gets, whatever its limits.
inline std::vector<FloatClass> special_classes() {
  const float snan = std::numeric_limits<float>::signaling_NaN();
  REQUIRE(is_signalling(snan));  // the platform has one to give
  const float inf = std::numeric_limits<float>::infinity();
  const float qnan = std::numeric_limits<float>::quiet_NaN();
  return {
      {0.0f, "+0"},
      {-0.0f, "-0"},
      {std::numeric_limits<float>::denorm_min(), "+min subnormal"},
      {-std::numeric_limits<float>::denorm_min(), "-min subnormal"},
      {FLT_MIN, "+min normal"},
      {-FLT_MIN, "-min normal"},
      {FLT_MAX, "+max finite"},
      {-FLT_MAX, "-max finite"},
      {inf, "+inf"},
      {-inf, "-inf"},
      {qnan, "quiet NaN"},
      {-qnan, "-quiet NaN"},
      {snan, "signalling NaN"},
  };
}

/// Each limit, and one ulp either side of it.
inline void add_limit(std::vector<FloatClass>& v, float limit, const std::string& name) {
  const float inf = std::numeric_limits<float>::infinity();
  v.push_back({limit, name + " (" + hexfloat(limit) + ")"});
  v.push_back({std::nextafter(limit, -inf), name + " - 1 ulp"});
  v.push_back({std::nextafter(limit, inf), name + " + 1 ulp"});
}
inline void add_symmetric_limit(std::vector<FloatClass>& v, float limit, const std::string& name) {
  add_limit(v, limit, "+" + name);
  add_limit(v, -limit, "-" + name);
}

struct DoubleClass {
  double value;
  std::string name;
};

/// The timestamps a sample is tried with: the double classes as absolute
/// times, and steps around the previous sample's `t0` (period `p`): stale,
/// ± 1 ulp, one period back and forward (nominal), 2 and 3 periods (past
/// the watchdog) and 1e6 s later.
inline std::vector<DoubleClass> timestamp_classes(double t0, double p) {
  const double snan = std::numeric_limits<double>::signaling_NaN();
  REQUIRE(is_signalling(snan));
  return {{0.0, "+0"},
          {-0.0, "-0"},
          {std::numeric_limits<double>::denorm_min(), "+min subnormal"},
          {-std::numeric_limits<double>::denorm_min(), "-min subnormal"},
          {DBL_MIN, "+min normal"},
          {-DBL_MIN, "-min normal"},
          {DBL_MAX, "+max finite"},
          {-DBL_MAX, "-max finite"},
          {std::numeric_limits<double>::infinity(), "+inf"},
          {-std::numeric_limits<double>::infinity(), "-inf"},
          {std::numeric_limits<double>::quiet_NaN(), "quiet NaN"},
          {snan, "signalling NaN"},
          {t0, "previous (stale)"},
          {std::nextafter(t0, -DBL_MAX), "previous - 1 ulp"},
          {std::nextafter(t0, DBL_MAX), "previous + 1 ulp"},
          {t0 - p, "previous - period"},
          {t0 + p, "previous + period (nominal)"},
          {t0 + 2 * p, "previous + 2 periods"},
          {t0 + 3 * p, "previous + 3 periods (past the watchdog)"},
          {t0 + 1e6, "previous + 1e6 s"}};
}

/// The sequence numbers after `q0`: itself (a repeat), +1 (nominal), +2 (a
/// lost sample), −1, the half-range boundaries either side of 2^31, 0 and
/// the largest.
inline std::vector<std::uint32_t> sequence_cases(std::uint32_t q0) {
  return {q0, q0 + 1U, q0 + 2U, q0 - 1U, q0 + 0x80000000U, q0 + 0x7FFFFFFFU, q0 + 0x80000001U, 0U, UINT32_MAX};
}

/// torque_valid values: every pattern of the 5 joints' bits, and high bits
/// (which are ignored).
inline std::vector<std::uint32_t> torque_valid_cases() {
  std::vector<std::uint32_t> v;
  for (std::uint32_t b = 0; b < 32U; ++b) { v.push_back(b); }
  for (std::uint32_t b : {0x20U, 0x40U, 0xFFFFFFE0U, 0x80000000U, 0xFFFFFFFFU}) { v.push_back(b); }
  return v;
}

}  // namespace iwpgpe_test
