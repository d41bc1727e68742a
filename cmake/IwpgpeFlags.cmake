# Build rules shared by every iwpgpe target.
#
# iwpgpe_embedded_target(<target>)  — the rules for code that must run on a
#   microcontroller (lib/, sim/, the portable parts of port/): no exceptions,
#   no RTTI, warnings as errors, strict conversions.
# iwpgpe_host_target(<target>)      — the same warnings for host-only code
#   (tests, targets/host-sim), exceptions left as the toolchain has them.

set(IWPGPE_WARNINGS
  -Wall -Wextra -Wpedantic -Wconversion -Wsign-conversion -Wshadow
  -Wdouble-promotion -Wcast-align -Wnull-dereference -Wformat=2
  -Wmissing-declarations -Wundef)

function(iwpgpe_common_flags target)
  target_compile_features(${target} PUBLIC cxx_std_17)
  set_target_properties(${target} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:${IWPGPE_WARNINGS}>
    $<$<BOOL:${IWPGPE_WERROR}>:-Werror>)
endfunction()

function(iwpgpe_embedded_target target)
  iwpgpe_common_flags(${target})
  target_compile_options(${target} PRIVATE
    $<$<COMPILE_LANGUAGE:CXX>:-fno-exceptions -fno-rtti -fno-threadsafe-statics>)
endfunction()

function(iwpgpe_host_target target)
  iwpgpe_common_flags(${target})
endfunction()
