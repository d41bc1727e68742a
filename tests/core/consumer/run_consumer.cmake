# Installs iwpgpe (lib only) into a scratch prefix, then configures, builds
# and runs tests/core/consumer against it with find_package(iwpgpe).
# (No build type: -O0 without -g keeps this test to seconds.)
file(REMOVE_RECURSE ${WORK_DIR})
function(run)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "failed: ${ARGN}\n${out}\n${err}")
  endif()
endfunction()
run(${CMAKE_COMMAND} -S ${SOURCE_DIR} -B ${WORK_DIR}/lib-build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_BUILD_TYPE= -DCMAKE_INSTALL_PREFIX=${WORK_DIR}/prefix
    -DIWPGPE_BUILD_TESTS=OFF -DIWPGPE_BUILD_TARGETS=OFF -DIWPGPE_BUILD_SIM=OFF)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/lib-build --target install)
run(${CMAKE_COMMAND} -S ${SOURCE_DIR}/tests/core/consumer -B ${WORK_DIR}/consumer-build -G ${GENERATOR}
    -DCMAKE_CXX_COMPILER=${CXX} -DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix)
run(${CMAKE_COMMAND} --build ${WORK_DIR}/consumer-build)
run(${WORK_DIR}/consumer-build/consumer)
message(STATUS "consumer built against ${WORK_DIR}/prefix and ran")
