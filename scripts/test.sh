#!/usr/bin/env bash
# The whole test suite, from a fresh Debian 12 machine:
#   1. installs what is missing (scripts/setup.sh, apt-get),
#   2. host Release build with warnings as errors, every ctest,
#   3. the same suite again under AddressSanitizer + UndefinedBehaviorSanitizer,
#   4. lib/ and sim/ cross-compiled for a Cortex-M4F and their objects
#      checked for heap, exception and RTTI symbols.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh
start=$SECONDS
echo "== host release build + tests"
cmake --workflow --preset release
echo "== ASan + UBSan build + tests"
cmake --workflow --preset sanitize
echo "== Cortex-M4F cross build (arm-none-eabi) + link check"
cmake --workflow --preset cortex-m4f
archives=$(find build/cortex-m4f -name '*.a' -not -path '*/CMakeFiles/*' | sort | tr '\n' ';')
cmake -DNM=arm-none-eabi-nm -DARCHIVES="${archives%;}" -P cmake/CheckNoHeapSymbols.cmake
echo "== all test stages passed in $((SECONDS - start)) s"
