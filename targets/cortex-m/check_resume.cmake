# cmake -DQEMU="qemu-system-arm;-M;board;-cpu;cpu" -DIMAGE=iwpgpe-fw-reaching-save.elf
#       -DFLASH_FILE=<path> [-DSTOP=3] [-DUPDATES=6] -P check_resume.cmake
#
# The resume test of the checkpoint save (FW_SAVE images): three QEMU runs
# of the same image under -icount shift=6.
#   reference: UPDATES updates without interruption (no flash file);
#   first:     STOP updates, flash=FLASH_FILE (deleted first): the image
#              saves a checkpoint after every update and writes its flash
#              model to the file at exit — the power goes off;
#   second:    a new QEMU process with flash=FLASH_FILE: the image reads the
#              flash back, loads the newest checkpoint (update STOP's) and
#              learns on to UPDATES.
# Passes when the first run's curve is the reference's rows 0..STOP (bit
# for bit: the same run until it stops), the second says it resumed from
# update STOP and its rows STOP..UPDATES are the reference's: the same update
# numbers, the same trial counts after STOP (at STOP itself the resumed count
# may be one lower: the learning trial under way at the checkpoint is not in
# it), and returns within REL_TOL_PPB x 1e-9 of the curve's scale (default
# 100000, 1e-4: the host-vs-target tolerance). Not bit for bit after STOP
# because the arm is not in the checkpoint: the uninterrupted run's next
# trial starts from where the update's hold ticks left the arm, the resumed
# one from rest (a few ulps per return, printed). Cost: ~12 s.
foreach(v QEMU IMAGE FLASH_FILE)
  if(NOT ${v})
    message(FATAL_ERROR "usage: cmake -DQEMU=... -DIMAGE=... -DFLASH_FILE=... -P check_resume.cmake")
  endif()
endforeach()
if(NOT STOP)
  set(STOP 3)
endif()
if(NOT UPDATES)
  set(UPDATES 6)
endif()
if(NOT REL_TOL_PPB)
  set(REL_TOL_PPB 100000)
endif()

# Runs the image with the semihosting arguments; `out` gets its curve rows
# as "update:trials:return:bits", `text_out` the whole output.
function(run_image args out text_out)
  set(semi "enable=on,target=native")
  foreach(a IN LISTS args)
    string(APPEND semi ",arg=${a}")
  endforeach()
  execute_process(COMMAND ${QEMU} -nographic -semihosting-config ${semi} -icount shift=6 -kernel ${IMAGE}
                  OUTPUT_VARIABLE text ERROR_VARIABLE text RESULT_VARIABLE rc TIMEOUT 120)
  if(NOT rc MATCHES "^[01]$" OR text MATCHES "error:")
    message(FATAL_ERROR "${IMAGE} ${args} failed (${rc}):\n${text}")
  endif()
  string(REGEX MATCHALL "curve,[0-9]+,[0-9]+,[-0-9.a-z]+,0x[0-9a-f]+" rows "${text}")
  set(pairs "")
  foreach(row IN LISTS rows)
    string(REPLACE "," ";" f "${row}")
    list(GET f 1 update)
    list(GET f 2 trials)
    list(GET f 3 value)
    list(GET f 4 bits)
    list(APPEND pairs "${update}:${trials}:${value}:${bits}")
  endforeach()
  set(${out} "${pairs}" PARENT_SCOPE)
  set(${text_out} "${text}" PARENT_SCOPE)
endfunction()

file(REMOVE "${FLASH_FILE}")
run_image("updates=${UPDATES}" reference reference_text)
run_image("updates=${STOP};flash=${FLASH_FILE}" first first_text)
if(NOT EXISTS "${FLASH_FILE}")
  message(FATAL_ERROR "the first run wrote no flash file ${FLASH_FILE}:\n${first_text}")
endif()
if(first_text MATCHES "resumed")
  message(FATAL_ERROR "the first run resumed from a flash it should not have had:\n${first_text}")
endif()
run_image("updates=${UPDATES};flash=${FLASH_FILE}" second second_text)
message("reference: ${reference}\nfirst:     ${first}\nsecond:    ${second}")
if(NOT second_text MATCHES "# resumed from the checkpoint of update ${STOP}\n")
  message(FATAL_ERROR "the second run did not resume from update ${STOP}:\n${second_text}")
endif()
string(REGEX MATCH "cost,save,[0-9]+,[0-9]+,[0-9]+" save_row "${second_text}")
list(LENGTH reference n)
math(EXPR want "${UPDATES} + 1")
if(NOT n EQUAL want)
  message(FATAL_ERROR "the reference run has ${n} curve rows, not ${want}:\n${reference_text}")
endif()
set(expected_first "")
foreach(row IN LISTS reference)
  string(REGEX REPLACE ":.*" "" update "${row}")
  if(update LESS_EQUAL STOP)
    list(APPEND expected_first "${row}")
  endif()
endforeach()
if(NOT first STREQUAL expected_first)
  message(FATAL_ERROR "the first run is not the reference's start: ${first} vs ${expected_first}")
endif()
list(LENGTH second n2)
math(EXPR want2 "${UPDATES} - ${STOP} + 1")
if(NOT n2 EQUAL want2)
  message(FATAL_ERROR "the resumed run has ${n2} curve rows, not ${want2}:\n${second_text}")
endif()
# Returns in micro-units (6 decimals); the scale: max(1, the largest |return|).
set(scale 1000000)
foreach(row IN LISTS reference second)
  string(REPLACE ":" ";" f "${row}")
  list(GET f 2 v)
  string(REPLACE "." "" u "${v}")
  string(REPLACE "-" "" u "${u}")
  if(u GREATER scale)
    set(scale ${u})
  endif()
endforeach()
set(worst 0)
set(identical 0)
foreach(row IN LISTS second)
  string(REPLACE ":" ";" b "${row}")
  list(GET b 0 k)
  list(GET b 1 tb)
  list(GET b 2 rb)
  list(GET b 3 bb)
  list(GET reference ${k} ref_row)
  string(REPLACE ":" ";" a "${ref_row}")
  list(GET a 1 ta)
  list(GET a 2 ra)
  list(GET a 3 ba)
  math(EXPR lost "${ta} - ${tb}")
  if(NOT (lost EQUAL 0 OR (k EQUAL STOP AND lost EQUAL 1)))
    message(FATAL_ERROR "update ${k}: ${tb} trials after the resume, ${ta} uninterrupted")
  endif()
  string(REPLACE "." "" ua "${ra}")
  string(REPLACE "." "" ub "${rb}")
  math(EXPR diff "${ua} - ${ub}")
  if(diff LESS 0)
    math(EXPR diff "-${diff}")
  endif()
  math(EXPR ppb "${diff} * 1000000000 / ${scale}")
  if(ppb GREATER worst)
    set(worst ${ppb})
  endif()
  if(bb STREQUAL ba)
    math(EXPR identical "${identical} + 1")
  endif()
  if(ppb GREATER REL_TOL_PPB)
    message(FATAL_ERROR "update ${k}: return ${rb} after the resume vs ${ra} uninterrupted, beyond the tolerance")
  endif()
endforeach()
message("resume: updates ${STOP}..${UPDATES} after a restart from the checkpoint of update ${STOP} continue the "
        "uninterrupted curve: ${identical} of ${n2} returns bit for bit, the largest difference ${worst} ppb of "
        "the curve's scale (tolerance ${REL_TOL_PPB}); ${save_row}")
