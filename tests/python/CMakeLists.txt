# The pytest suite of the Python module (targets/python): one ctest per
# file, python:<file>, run by Debian's /usr/bin/python3 (python3-pytest,
# python3-numpy, python3-cmaes) against the module of this build, with the
# programs it compares against (iwpgpe-host-sim, iwpgpe-py-checkpoint-peer)
# of this build too. Registered only when the module is built
# (IWPGPE_BUILD_PYTHON, Python 3 and pybind11 found): no test skips.
if(NOT TARGET iwpgpe_python)
  return()
endif()
file(GLOB python_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.py)
foreach(file IN LISTS python_tests)
  get_filename_component(name ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${name})
  add_test(NAME python:${name}
    COMMAND ${IWPGPE_PYTHON_INTERPRETER} -m pytest -q -p no:cacheprovider -rfEs ${file}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(python:${name} PROPERTIES
    ENVIRONMENT "PYTHONPATH=$<TARGET_FILE_DIR:iwpgpe_python>;IWPGPE_HOST_SIM=$<TARGET_FILE:iwpgpe-host-sim>;IWPGPE_PY_PEER=$<TARGET_FILE:iwpgpe-py-checkpoint-peer>;PYTHONDONTWRITEBYTECODE=1;IWPGPE_PY_OUTDIR=${CMAKE_CURRENT_BINARY_DIR}"
    # pytest's "N skipped" in the summary line: a skip fails the ctest.
    FAIL_REGULAR_EXPRESSION "[0-9]+ skipped"
    TIMEOUT 600)
endforeach()

# cmake --install of the module alone (its component) into a scratch
# prefix, then imported from there by a fresh interpreter outside the tree.
set(prefix ${CMAKE_CURRENT_BINARY_DIR}/install-prefix)
add_test(NAME python:install
  COMMAND bash -c "rm -rf '${prefix}' && '${CMAKE_COMMAND}' --install '${PROJECT_BINARY_DIR}' --component python --prefix '${prefix}' && cd / && PYTHONPATH='${prefix}/${IWPGPE_PYTHON_INSTALL_DIR}' '${IWPGPE_PYTHON_INTERPRETER}' -c 'import iwpgpe, iwpgpe.tasks; assert iwpgpe.__file__.startswith(\"${prefix}/\"), iwpgpe.__file__; assert iwpgpe.Pgpe(55).ask().shape == (2, 55); print(iwpgpe.__file__)'")
set_tests_properties(python:install PROPERTIES TIMEOUT 120)
