# Static analysis of lib/ and port/ as ctests of the host Release build
# (README.md, "Static analysis"), included by the top-level CMakeLists.txt
# before lib/ so that compile_commands.json lists every target:
#   static_analysis:clang_tidy:<source>  clang-tidy (.clang-tidy) over one
#                                        translation unit of lib/ or port/ and
#                                        the headers it includes (one test per
#                                        source, so ctest -j spreads them);
#   static_analysis:cppcheck             cppcheck over all of them;
#   static_analysis:canary:*             the same script over
#                                        tests/static_analysis/canary.cpp, whose
#                                        known findings must fail it.
# Each fails on any finding, and when its tool is missing (scripts/setup.sh
# installs clang-tidy and cppcheck). Off (IWPGPE_STATIC_ANALYSIS) in the
# cross, sanitizer and fuzz builds, which analyse the same sources again.
set(_iwpgpe_sa_default OFF)
if(IWPGPE_HOST AND NOT CMAKE_CROSSCOMPILING AND IWPGPE_BUILD_TESTS AND NOT IWPGPE_SANITIZE AND NOT IWPGPE_FUZZ)
  set(_iwpgpe_sa_default ON)
endif()
option(IWPGPE_STATIC_ANALYSIS "ctests running clang-tidy and cppcheck over lib/ and port/" ${_iwpgpe_sa_default})
if(NOT IWPGPE_STATIC_ANALYSIS)
  return()
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
find_program(IWPGPE_CLANG_TIDY NAMES clang-tidy-14 clang-tidy DOC "clang-tidy for static_analysis:clang_tidy:*")
find_program(IWPGPE_CPPCHECK NAMES cppcheck DOC "cppcheck for static_analysis:cppcheck")

# Registered at the end of the top-level directory, once lib/ and port/ have
# their targets (and after enable_testing()).
function(_iwpgpe_static_analysis_tests)
  set(sources "")
  foreach(dir lib port)
    get_property(targets DIRECTORY ${CMAKE_SOURCE_DIR}/${dir} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(t IN LISTS targets)
      get_target_property(type ${t} TYPE)
      if(type STREQUAL "INTERFACE_LIBRARY")
        continue()
      endif()
      get_target_property(srcs ${t} SOURCES)
      foreach(s IN LISTS srcs)
        if(s MATCHES "\\.(c|cc|cpp)$")
          cmake_path(ABSOLUTE_PATH s BASE_DIRECTORY ${CMAKE_SOURCE_DIR}/${dir} NORMALIZE OUTPUT_VARIABLE abs)
          list(APPEND sources ${abs})
        endif()
      endforeach()
    endforeach()
  endforeach()
  list(REMOVE_DUPLICATES sources)
  list(SORT sources)
  if(NOT sources)
    message(FATAL_ERROR "StaticAnalysis: no sources found in lib/ and port/")
  endif()
  set(script ${CMAKE_SOURCE_DIR}/cmake/RunStaticAnalysis.cmake)
  set(db ${CMAKE_BINARY_DIR}/compile_commands.json)
  set(work ${CMAKE_BINARY_DIR}/static_analysis)
  foreach(s IN LISTS sources)
    file(RELATIVE_PATH rel ${CMAKE_SOURCE_DIR} ${s})
    string(MAKE_C_IDENTIFIER "${rel}" slug)
    add_test(NAME static_analysis:clang_tidy:${rel}
      COMMAND ${CMAKE_COMMAND} -DTOOL=clang-tidy -DEXE=${IWPGPE_CLANG_TIDY} -DDB=${db} -DFILES=${s}
              -DWORK_DIR=${work}/clang_tidy_${slug} -P ${script})
    # The template-heavy sources of lib/ take minutes (README.md): started
    # first, they do not trail the suite.
    if(rel MATCHES "^lib/")
      set_tests_properties(static_analysis:clang_tidy:${rel} PROPERTIES COST 100)
    endif()
  endforeach()
  add_test(NAME static_analysis:cppcheck
    COMMAND ${CMAKE_COMMAND} -DTOOL=cppcheck -DEXE=${IWPGPE_CPPCHECK} -DDB=${db} "-DFILES=${sources}"
            -DWORK_DIR=${work}/cppcheck -P ${script})

  # The canary: one source with known findings, a header of it under a
  # lib/include/ path (the HeaderFilterRegex of .clang-tidy), and findings
  # suppressed inline that must stay hidden. Its own compile database, with
  # the language standard of the library.
  set(canary_dir ${CMAKE_SOURCE_DIR}/tests/static_analysis)
  set(canary_db ${work}/canary_db/compile_commands.json)
  set(canary_cmd "${CMAKE_CXX_COMPILER} -std=c++17 -Wall -Wextra -I${canary_dir}/canary/lib/include -c ${canary_dir}/canary.cpp -o canary.o")
  file(WRITE ${canary_db} "[{\"directory\": \"${work}\", \"file\": \"${canary_dir}/canary.cpp\", \"command\": \"${canary_cmd}\"}]\n")
  add_test(NAME static_analysis:canary:clang_tidy
    COMMAND ${CMAKE_COMMAND} -DTOOL=clang-tidy -DEXE=${IWPGPE_CLANG_TIDY} -DDB=${canary_db} -DFILES=${canary_dir}/canary.cpp
            -DWORK_DIR=${work}/canary_clang_tidy
            "-DEXPECT=bugprone-macro-parentheses;bugprone-implicit-widening-of-multiplication-result;clang-diagnostic-global-constructors"
            "-DFORBID=cert-flp30-c;clang-analyzer-security.FloatLoopCounter" -P ${script})
  add_test(NAME static_analysis:canary:cppcheck
    COMMAND ${CMAKE_COMMAND} -DTOOL=cppcheck -DEXE=${IWPGPE_CPPCHECK} -DDB=${canary_db} -DFILES=${canary_dir}/canary.cpp
            -DWORK_DIR=${work}/canary_cppcheck "-DEXPECT=uninitvar;shadowVariable" "-DFORBID=unreadVariable" -P ${script})
endfunction()
cmake_language(DEFER DIRECTORY ${CMAKE_SOURCE_DIR} CALL _iwpgpe_static_analysis_tests)
