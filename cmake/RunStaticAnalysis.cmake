# cmake -DTOOL=clang-tidy|cppcheck -DEXE=<the tool> -DDB=<compile_commands.json>
#       -DFILES=<sources> -DWORK_DIR=<scratch dir>
#       [-DEXPECT=<check ids> [-DFORBID=<check ids>]] -P RunStaticAnalysis.cmake
#
# Runs one static analyser over the translation units FILES as
# compile_commands.json DB compiles them (every entry of a file: a source
# built twice with different macros is analysed twice) and fails on any
# finding, in a source or in a header the tool reports (clang-tidy: the
# repository's .clang-tidy, its HeaderFilterRegex; cppcheck: every header but
# the system's). Fails as well when the tool is missing (EXE empty or
# *-NOTFOUND: scripts/setup.sh installs clang-tidy and cppcheck), exits with an
# error, or a file of FILES is not in DB.
#
# With EXPECT (the canary, tests/static_analysis/): passes only if the run
# reports a finding of each id of EXPECT and of none of FORBID (findings
# that an inline suppression must hide) — the proof that the check can fail.
#
# Cost: the tool's own (README.md, "Static analysis"); the script adds a JSON
# parse of DB.
cmake_minimum_required(VERSION 3.25)
foreach(v TOOL DB FILES WORK_DIR)
  if(NOT DEFINED ${v} OR "${${v}}" STREQUAL "")
    message(FATAL_ERROR "RunStaticAnalysis: -D${v}=... missing")
  endif()
endforeach()
if(NOT EXE OR NOT EXISTS "${EXE}")
  message(FATAL_ERROR "${TOOL} not found (EXE='${EXE}'): scripts/setup.sh installs it; the check cannot be skipped")
endif()
if(NOT EXISTS "${DB}")
  message(FATAL_ERROR "${DB} missing: configure with CMAKE_EXPORT_COMPILE_COMMANDS (cmake/StaticAnalysis.cmake sets it)")
endif()

# ---- the entries of DB for FILES ---------------------------------------------
file(READ "${DB}" db_text)
string(JSON n_entries LENGTH "${db_text}")
math(EXPR last "${n_entries} - 1")
set(entries "")   # JSON objects, one per compile of a file of FILES
set(found "")
foreach(i RANGE ${last})
  string(JSON f GET "${db_text}" ${i} file)
  file(REAL_PATH "${f}" f)
  foreach(want IN LISTS FILES)
    file(REAL_PATH "${want}" want_real)
    if(f STREQUAL want_real)
      string(JSON entry GET "${db_text}" ${i})
      list(APPEND entries "${entry}")
      list(APPEND found "${want}")
    endif()
  endforeach()
endforeach()
foreach(want IN LISTS FILES)
  if(NOT want IN_LIST found)
    message(FATAL_ERROR "${want} is not in ${DB}")
  endif()
endforeach()
list(LENGTH entries n_compiles)

# ---- run the tool ------------------------------------------------------------
file(MAKE_DIRECTORY "${WORK_DIR}")
if(TOOL STREQUAL "clang-tidy")
  # A compile database of exactly these entries: clang-tidy -p runs each.
  string(JOIN ",\n" joined ${entries})
  file(WRITE "${WORK_DIR}/compile_commands.json" "[\n${joined}\n]\n")
  list(REMOVE_DUPLICATES found)
  execute_process(
    COMMAND "${EXE}" --quiet -p "${WORK_DIR}" ${found}
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(finding_regex "[^\n]+:[0-9]+:[0-9]+: (warning|error): [^\n]*\\[([A-Za-z0-9_.,-]+)\\]")
elseif(TOOL STREQUAL "cppcheck")
  string(JOIN ",\n" joined ${entries})
  file(WRITE "${WORK_DIR}/compile_commands.json" "[\n${joined}\n]\n")
  execute_process(
    COMMAND "${EXE}" --project=${WORK_DIR}/compile_commands.json
            --enable=warning,performance,portability,style --inline-suppr
            --suppress=missingIncludeSystem "--suppress=*:/usr/include/*"
            --error-exitcode=3 --quiet
            "--template={file}:{line}:{column}: {severity}: {message} [{id}]"
    RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  set(finding_regex "[^\n]+:[0-9]+:[0-9]+: [a-z]+: [^\n]*\\[([A-Za-z0-9_]+)\\]")
else()
  message(FATAL_ERROR "TOOL must be clang-tidy or cppcheck, not '${TOOL}'")
endif()

# ---- findings ------------------------------------------------------------------
string(REGEX MATCHALL "${finding_regex}" findings "${out}\n${err}")
list(REMOVE_DUPLICATES findings)   # a header's finding repeats per compile
list(LENGTH findings n_findings)
set(ids "")
foreach(line IN LISTS findings)
  if(line MATCHES "\\[([A-Za-z0-9_.,-]+)\\]$")
    list(APPEND ids "${CMAKE_MATCH_1}")
  endif()
endforeach()

if(DEFINED EXPECT)
  set(ok TRUE)
  if(n_findings EQUAL 0)
    message(SEND_ERROR "canary: ${TOOL} reported no finding in a file with known findings")
    set(ok FALSE)
  endif()
  foreach(id IN LISTS EXPECT)
    if(NOT id IN_LIST ids)
      message(SEND_ERROR "canary: expected a [${id}] finding")
      set(ok FALSE)
    endif()
  endforeach()
  foreach(id IN LISTS FORBID)
    if(id IN_LIST ids)
      message(SEND_ERROR "canary: [${id}] is suppressed inline and must not be reported")
      set(ok FALSE)
    endif()
  endforeach()
  if(NOT ok)
    message(FATAL_ERROR "canary failed; ${TOOL} said (exit ${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "canary: ${TOOL} reported ${n_findings} findings as it must (exit ${rc}): ${ids}")
  return()
endif()

if(n_findings GREATER 0 OR NOT rc EQUAL 0)
  string(JOIN "\n" listed ${findings})
  message(FATAL_ERROR "${TOOL}: ${n_findings} findings (exit ${rc}) in ${n_compiles} compiles of ${FILES}:\n${listed}\n"
    "Fix each, or suppress it on its line with the reason "
    "(// NOLINT(check-name): why — or // cppcheck-suppress id ; why). Full output:\n${out}\n${err}")
endif()
message(STATUS "${TOOL}: 0 findings in ${n_compiles} compiles of ${FILES}")
