# cmake -DQEMU="qemu-system-arm;-M;board;-cpu;cpu" -DIMAGE=image.elf
#       -DBASELINE=cost_baseline.txt -DKEY=<board>/<build type>/<image> [-DMARGIN_PCT=10]
#       [-DTICK_BUDGET_INSTR=100000] -P check_cost.cmake
#
# The cost regression check: runs the image under QEMU with -icount shift=6
# (deterministic: the SysTick counts are a function of the instructions
# executed, 1.6 counts per instruction), reads its
# "cost,phase,calls,mean_counts,max_counts" rows and fails when, for any
# phase the baseline names, the mean or the max exceeds the committed
# baseline by more than MARGIN_PCT percent (default 10), or when the
# baseline has no row for KEY or a phase it names is missing. Baseline rows:
# "KEY phase mean_counts max_counts" ('#' starts a comment). A figure more
# than MARGIN_PCT below its baseline passes with a note to lower the
# baseline. Besides, every phase's worst tick must fit TICK_BUDGET_INSTR
# instructions (default 100,000: 1 ms at 100 MHz), baseline or not; the
# update_whole row (a whole update at a full window, the sum of its slices)
# is held to its baseline like a phase, but it is not a tick. The save row
# (cost,save,<saves>,<mean>,<max>: the ticks of the checkpoint saves, each
# the controller's tick plus the save's piece) is a tick: held to its
# baseline and to the budget (100,000 instructions = 160,000 counts).
# Cost: one firmware run (~5 s under QEMU).
foreach(v QEMU IMAGE BASELINE KEY)
  if(NOT ${v})
    message(FATAL_ERROR "usage: cmake -DQEMU=... -DIMAGE=... -DBASELINE=... -DKEY=... -P check_cost.cmake")
  endif()
endforeach()
if(NOT MARGIN_PCT)
  set(MARGIN_PCT 10)
endif()
if(NOT TICK_BUDGET_INSTR)
  set(TICK_BUDGET_INSTR 100000)
endif()
execute_process(COMMAND ${QEMU} -nographic -semihosting-config enable=on,target=native -icount shift=6
                        -kernel ${IMAGE}
                OUTPUT_VARIABLE text ERROR_VARIABLE text RESULT_VARIABLE rc TIMEOUT 120)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${IMAGE} failed under QEMU (${rc}):\n${text}")
endif()
file(STRINGS ${BASELINE} lines)
set(checked 0)
set(failed "")
foreach(line IN LISTS lines)
  string(STRIP "${line}" line)
  if(line STREQUAL "" OR line MATCHES "^#")
    continue()
  endif()
  separate_arguments(f UNIX_COMMAND "${line}")
  list(GET f 0 key)
  if(NOT key STREQUAL KEY)
    continue()
  endif()
  list(GET f 1 phase)
  list(GET f 2 base_mean)
  list(GET f 3 base_max)
  if(NOT text MATCHES "cost,${phase},([0-9]+),([0-9]+),([0-9]+)")
    list(APPEND failed "${phase}: no cost row in the image's output")
    continue()
  endif()
  set(mean ${CMAKE_MATCH_2})
  set(max ${CMAKE_MATCH_3})
  math(EXPR mean_limit "${base_mean} * (100 + ${MARGIN_PCT}) / 100")
  math(EXPR max_limit "${base_max} * (100 + ${MARGIN_PCT}) / 100")
  math(EXPR mean_floor "${base_mean} * (100 - ${MARGIN_PCT}) / 100")
  math(EXPR mean_instr "${mean} * 10 / 16")
  math(EXPR max_instr "${max} * 10 / 16")
  message("${phase}: mean ${mean} counts (${mean_instr} instructions), max ${max} (${max_instr}); "
          "baseline ${base_mean} / ${base_max}, limit +${MARGIN_PCT} %: ${mean_limit} / ${max_limit}")
  if(mean GREATER mean_limit)
    list(APPEND failed "${phase}: mean ${mean} > ${mean_limit} (baseline ${base_mean} + ${MARGIN_PCT} %)")
  endif()
  if(max GREATER max_limit)
    list(APPEND failed "${phase}: max ${max} > ${max_limit} (baseline ${base_max} + ${MARGIN_PCT} %)")
  endif()
  if(mean LESS mean_floor)
    message("note: ${phase} is more than ${MARGIN_PCT} % below its baseline: lower it in ${BASELINE}")
  endif()
  math(EXPR checked "${checked} + 1")
endforeach()
if(checked EQUAL 0)
  message(FATAL_ERROR "${BASELINE} has no row for ${KEY}")
endif()
math(EXPR budget_counts "${TICK_BUDGET_INSTR} * 16 / 10")
string(REGEX MATCHALL "cost,[a-z_]+,[0-9]+,[0-9]+,[0-9]+" rows "${text}")
set(worst 0)
foreach(row IN LISTS rows)
  string(REPLACE "," ";" f "${row}")
  list(GET f 1 phase)
  list(GET f 4 max)
  if(phase MATCHES "^calibration" OR phase STREQUAL "update_whole")  # not ticks: the NOP loop, an update's slices summed
    continue()
  endif()
  if(max GREATER worst)
    set(worst ${max})
  endif()
  if(max GREATER budget_counts)
    math(EXPR max_instr "${max} * 10 / 16")
    list(APPEND failed "${phase}: worst tick ${max_instr} instructions > the tick budget ${TICK_BUDGET_INSTR}")
  endif()
endforeach()
math(EXPR worst_instr "${worst} * 10 / 16")
message("worst tick of any phase: ${worst_instr} instructions (budget ${TICK_BUDGET_INSTR})")
if(failed)
  string(REPLACE ";" "\n  " failed "${failed}")
  message(FATAL_ERROR "cost regression (${KEY}):\n  ${failed}")
endif()
message("cost: ${checked} phases of ${KEY} within ${MARGIN_PCT} % of the baseline")
