# tests/port/codec.cmake — the CB-i codec, its DBC (port/dbc/cbi.dbc) and the
# bus-load figures of port/PROTOCOL.md. Included by tests/port/CMakeLists.txt.
set(IWPGPE_CBI_DBC ${PROJECT_SOURCE_DIR}/port/dbc/cbi.dbc)

iwpgpe_add_test(port_bus_load SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_bus_load.cpp LIBS iwpgpe::port)

# The codec's own rules, and the codec against the DBC read at test time.
iwpgpe_add_test(port_codec SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_codec.cpp LIBS iwpgpe::port)
# Every branch of cbi_codec.cpp (the coverage check, cmake/Coverage.cmake): saturating counters, null CRC data.
iwpgpe_add_test(port_codec_branches SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_codec_branches.cpp LIBS iwpgpe::port)
# The decoder over whole domains (issue 32): every 11-bit ID × length 0..64,
# the 29-bit IDs aliasing a CB-i ID, every flags and CRC byte, every payload
# bit, every counter pair and (jump, next) pair. A few seconds.
iwpgpe_add_test(port_cbi_decode_exhaustive SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_cbi_decode_exhaustive.cpp LIBS iwpgpe::port)
# The mutants of cbi_codec.cpp tests/mutation/mutate.py found surviving, killed (issue 32).
iwpgpe_add_test(port_codec_mutant_killers SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_codec_mutant_killers.cpp LIBS iwpgpe::port)
iwpgpe_add_test(port_dbc SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_dbc.cpp LIBS iwpgpe::port)
if(TARGET port_dbc)   # IWPGPE_TEST_SKIP may leave it out (the coverage preset)
  target_compile_definitions(port_dbc PRIVATE IWPGPE_CBI_DBC_PATH="${IWPGPE_CBI_DBC}")
endif()
iwpgpe_add_no_alloc_test(port_codec_no_alloc SOURCES ${CMAKE_CURRENT_LIST_DIR}/test_codec_no_alloc.cpp LIBS iwpgpe::port)

# iwpgpe-dbc-decode: a candump -L log decoded with the DBC (not the codec).
add_executable(iwpgpe-dbc-decode ${CMAKE_CURRENT_LIST_DIR}/dbc_decode.cpp)
iwpgpe_host_target(iwpgpe-dbc-decode)
add_executable(test_port_codec_log_gen ${CMAKE_CURRENT_LIST_DIR}/test_codec_log_gen.cpp)
iwpgpe_host_target(test_port_codec_log_gen)
target_link_libraries(test_port_codec_log_gen PRIVATE iwpgpe::port)

set(_cbi_logs ${CMAKE_CURRENT_BINARY_DIR}/cbi_logs)
iwpgpe_runner(test_port_codec_log_gen _log_gen)
add_test(NAME port:dbc_decode:generate_logs
  COMMAND ${CMAKE_COMMAND} -E env sh -c "mkdir -p '${_cbi_logs}' && '${_log_gen}' --good '${_cbi_logs}/good.log' --bad '${_cbi_logs}/bad.log' --flood '${_cbi_logs}/flood.log'")
set_tests_properties(port:dbc_decode:generate_logs PROPERTIES FIXTURES_SETUP cbi_logs)
add_test(NAME port:dbc_decode:codec_log_decodes_cleanly
  COMMAND iwpgpe-dbc-decode --dbc ${IWPGPE_CBI_DBC} --log ${_cbi_logs}/good.log --quiet)
set_tests_properties(port:dbc_decode:codec_log_decodes_cleanly PROPERTIES FIXTURES_REQUIRED cbi_logs
  PASS_REGULAR_EXPRESSION "decoded=839 bad=0 unknown=4")
add_test(NAME port:dbc_decode:corrupted_log_fails
  COMMAND iwpgpe-dbc-decode --dbc ${IWPGPE_CBI_DBC} --log ${_cbi_logs}/bad.log --quiet)
set_tests_properties(port:dbc_decode:corrupted_log_fails PROPERTIES FIXTURES_REQUIRED cbi_logs WILL_FAIL TRUE)
add_test(NAME port:dbc_decode:corrupted_log_counts
  COMMAND iwpgpe-dbc-decode --dbc ${IWPGPE_CBI_DBC} --log ${_cbi_logs}/bad.log --quiet --allow-bad)
set_tests_properties(port:dbc_decode:corrupted_log_counts PROPERTIES FIXTURES_REQUIRED cbi_logs
  PASS_REGULAR_EXPRESSION "decoded=838 bad=5 unknown=4")
add_test(NAME port:dbc_decode:flood_allowed
  COMMAND iwpgpe-dbc-decode --dbc ${IWPGPE_CBI_DBC} --log ${_cbi_logs}/flood.log --quiet --allow-bad)
set_tests_properties(port:dbc_decode:flood_allowed PROPERTIES FIXTURES_REQUIRED cbi_logs
  PASS_REGULAR_EXPRESSION "bad=[1-9][0-9]* unknown=[1-9]")

# The codec checked by an independent tool: test_port_dbc_frames_gen encodes
# every frame kind over the full range of each signal (3,600 frames, fixed
# seed) and dbc_canmatrix_check.py decodes them with Debian's
# python3-canmatrix from the DBC alone (values to 1/2 LSB, CRC-8 and counters
# recomputed). No skip: without canmatrix the check fails. The four canaries
# show it can fail, each for its own reason (PASS_REGULAR_EXPRESSION on the
# reported mismatch, so a crash does not count): a DBC with one factor and
# one start bit altered, a payload bit flipped after encoding, a JointState
# torque whose valid bit was cleared after encoding (CRC made valid again:
# only the DBC's ValidWhen rule catches it), canmatrix hidden by a stub that
# cannot be imported.
set(IWPGPE_PYTHON3 /usr/bin/python3 CACHE FILEPATH "Debian's python3 (python3-canmatrix lives in its dist-packages)")
add_executable(test_port_dbc_frames_gen ${CMAKE_CURRENT_LIST_DIR}/test_dbc_frames_gen.cpp)
iwpgpe_host_target(test_port_dbc_frames_gen)
target_link_libraries(test_port_dbc_frames_gen PRIVATE iwpgpe::port)
set(_cbi_frames ${CMAKE_CURRENT_BINARY_DIR}/cbi_frames)
set(_canmatrix_check ${IWPGPE_PYTHON3} ${CMAKE_CURRENT_LIST_DIR}/dbc_canmatrix_check.py)
iwpgpe_runner(test_port_dbc_frames_gen _frames_gen)
add_test(NAME port:dbc_canmatrix:generate_frames
  COMMAND ${CMAKE_COMMAND} -E env sh -c "mkdir -p '${_cbi_frames}' && '${_frames_gen}' --out '${_cbi_frames}/frames.txt' && '${_frames_gen}' --out '${_cbi_frames}/flipped.txt' --flip 1000 && '${_frames_gen}' --out '${_cbi_frames}/unqualified.txt' --clear-valid 10")
set_tests_properties(port:dbc_canmatrix:generate_frames PROPERTIES FIXTURES_SETUP cbi_frames)
add_test(NAME port:dbc_canmatrix:codec_frames_decode
  COMMAND ${_canmatrix_check} ${IWPGPE_CBI_DBC} ${_cbi_frames}/frames.txt)
set_tests_properties(port:dbc_canmatrix:codec_frames_decode PROPERTIES FIXTURES_REQUIRED cbi_frames)

file(READ ${IWPGPE_CBI_DBC} _dbc)
string(REPLACE "SG_ Torque2 : 208|16@1- (0.01,0)" "SG_ Torque2 : 208|16@1- (0.02,0)" _altered "${_dbc}")
string(REPLACE "SG_ Joint3DriveFault : 219|1@1+" "SG_ Joint3DriveFault : 220|1@1+" _altered "${_altered}")
if(_altered STREQUAL _dbc)
  message(FATAL_ERROR "tests/port/codec.cmake: the canary's DBC edits no longer apply to ${IWPGPE_CBI_DBC}")
endif()
file(WRITE ${_cbi_frames}/altered.dbc "${_altered}")
file(WRITE ${_cbi_frames}/no_canmatrix/canmatrix/__init__.py "raise ImportError('hidden by the canary test')\n")
add_test(NAME port:dbc_canmatrix:altered_dbc_fails
  COMMAND ${_canmatrix_check} ${_cbi_frames}/altered.dbc ${_cbi_frames}/frames.txt)
set_tests_properties(port:dbc_canmatrix:altered_dbc_fails PROPERTIES FIXTURES_REQUIRED cbi_frames
  PASS_REGULAR_EXPRESSION "mismatched: .*JointCommand.Torque2 .*JointState.Joint3DriveFault .*dbc_canmatrix: FAIL")
add_test(NAME port:dbc_canmatrix:flipped_bit_fails
  COMMAND ${_canmatrix_check} ${IWPGPE_CBI_DBC} ${_cbi_frames}/flipped.txt)
set_tests_properties(port:dbc_canmatrix:flipped_bit_fails PROPERTIES FIXTURES_REQUIRED cbi_frames
  PASS_REGULAR_EXPRESSION "MISMATCH line 1001 [A-Za-z]+: CRC decoded.*dbc_canmatrix: FAIL")
# Frame 10 is JointState 1, every field at its maximum (torque 327.67 N·m, valid).
add_test(NAME port:dbc_canmatrix:torque_without_valid_bit_fails
  COMMAND ${_canmatrix_check} ${IWPGPE_CBI_DBC} ${_cbi_frames}/unqualified.txt)
set_tests_properties(port:dbc_canmatrix:torque_without_valid_bit_fails PROPERTIES FIXTURES_REQUIRED cbi_frames
  PASS_REGULAR_EXPRESSION "MISMATCH line 11 JointState: MeasuredTorque0 raw 32767 while Joint0TorqueValid is 0.*dbc_canmatrix: FAIL")
add_test(NAME port:dbc_canmatrix:missing_canmatrix_fails
  COMMAND ${CMAKE_COMMAND} -E env PYTHONPATH=${_cbi_frames}/no_canmatrix ${_canmatrix_check} ${IWPGPE_CBI_DBC} ${_cbi_frames}/frames.txt)
set_tests_properties(port:dbc_canmatrix:missing_canmatrix_fails PROPERTIES FIXTURES_REQUIRED cbi_frames
  PASS_REGULAR_EXPRESSION "dbc_canmatrix: FAIL: canmatrix is not importable")
