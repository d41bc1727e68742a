# iwpgpe-host-sim's command line: every bad command line exits 2
# with a message; a few good ones are parsed exactly. Needs the host-sim
# target (IWPGPE_BUILD_TARGETS=ON); a few seconds.
if(NOT TARGET iwpgpe-host-sim)
  return()
endif()
iwpgpe_runner(iwpgpe-host-sim host_sim)
add_test(NAME host-sim:bad-command-lines
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/bad_command_lines.sh ${host_sim})
set_tests_properties(host-sim:bad-command-lines PROPERTIES TIMEOUT 120)

# --trials T below N (the learning trials per update) buys no update: exit 2
# with a message naming T and N; T = 0 runs none, as asked; a T that is no
# multiple of N says what it runs. A second.
add_test(NAME host-sim:trials-budget
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/trials_budget.sh ${host_sim})
set_tests_properties(host-sim:trials-budget PROPERTIES TIMEOUT 120)

# PgpeConfig{} and PgpeConfig::pgpe_clipup() are, row for row, the
# finalists the search chose (results/search/<method>-chosen.json): a
# default edited by hand, or a new search result not carried into the
# schema, fails here. 1 s.
add_test(NAME host-sim:presets-match-search
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/presets_match_search.sh ${host_sim}
          ${PROJECT_SOURCE_DIR}/targets/host-sim/results/search)
set_tests_properties(host-sim:presets-match-search PROPERTIES TIMEOUT 60)

# Host release builds only: under ASan the same is scripts/soak.sh's job
# (hours of it), under qemu-user the kill timing would measure the emulator.
if(IWPGPE_SANITIZE OR CMAKE_CROSSCOMPILING)
  return()
endif()
# SIGKILL at random points, 100 times, and --resume: the final
# learner state and the curve equal the uninterrupted run's byte for byte;
# at most the trial in progress is lost per kill. Both tasks, and the
# once-per-update checkpoint (fewer kills: a kill there loses the batch);
# the cart-pole run also meets random sensor and actuator faults
# (--fault-rate), whose schedule a resumed run meets again. UPDATES leaves
# work for every kill: 200 updates of the default pair = 400 trials.
add_test(NAME host-sim:kill-resume-reaching
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh ${host_sim} ${CMAKE_CURRENT_BINARY_DIR}/kill-reaching 100 reaching 200)
add_test(NAME host-sim:kill-resume-cart-pole
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh ${host_sim} ${CMAKE_CURRENT_BINARY_DIR}/kill-cart-pole 100 cart-pole 200
          --fault-rate 0.5)
add_test(NAME host-sim:kill-resume-every-update
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/kill_resume.sh ${host_sim} ${CMAKE_CURRENT_BINARY_DIR}/kill-update 30 reaching 80
          --checkpoint-every update)
set_tests_properties(host-sim:kill-resume-reaching host-sim:kill-resume-cart-pole host-sim:kill-resume-every-update
  PROPERTIES TIMEOUT 600)

# A record of host-sim's format before the one run record ("IWHS") is
# refused as an older format; the same run state (8047049, before the option
# schema) re-framed as a run record still resumes, to the same curve as that
# binary's uninterrupted run (fixtures/, recorded on x86-64; host release
# builds only, like the kill tests). 5 s.
add_test(NAME host-sim:resume-older-record
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/old_record_resume.sh ${host_sim})
set_tests_properties(host-sim:resume-older-record PROPERTIES TIMEOUT 120)
