// iwpgpe/detail/unroll.hpp — IWPGPE_UNROLL before a loop over a fixed,
// small count (the joints, a measurement vector): unrolled completely also
// where the compiler optimises for size (the Cortex-M firmware, -Os, which
// otherwise keeps the loop and pays its counter, compare and branch on
// every joint). Nothing else changes: the same statements in the same order.
#pragma once

#if defined(__clang__)
#define IWPGPE_UNROLL _Pragma("unroll")
#elif defined(__GNUC__)
#define IWPGPE_UNROLL _Pragma("GCC unroll 8")
#else
#define IWPGPE_UNROLL
#endif
