/* EXPECT(cond) for the C99 tests of the C ABI: on failure prints the
 * condition with file and line and counts it in `failures`, which the test's
 * main turns into its exit code. One per test program (static). */
#ifndef IWPGPE_TESTS_C_EXPECT_H
#define IWPGPE_TESTS_C_EXPECT_H

#include <stdio.h>

static int failures = 0;
#define EXPECT(cond)                                                            \
  do {                                                                          \
    if (!(cond)) {                                                              \
      fprintf(stderr, "%s:%d: EXPECT(%s) failed\n", __FILE__, __LINE__, #cond); \
      ++failures;                                                               \
    }                                                                           \
  } while (0)

#endif
