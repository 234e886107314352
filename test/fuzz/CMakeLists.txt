# Fuzz targets (libFuzzer, clang) for everything AMC reads from outside: each
# kind of configuration file, the recordings, the shared-memory segments and
# the messages each component reads. Built in the sanitizer pass
# (AMC_FUZZ=ON: clang with AddressSanitizer and UndefinedBehaviorSanitizer).
#
# Each target's seeds are the shipped files of its kind and the inputs under
# corpus/<target>/ (recorded samples, and every input a fuzzer found a bug
# with, kept as its regression test). ctest runs each target on its seeds
# ("fuzz corpus: ...", label unit) and fuzzes it for AMC_FUZZ_SECONDS
# ("fuzz: ...", label fuzz); deploy/amc fuzz runs them for as long as asked
# (deploy/fuzz.sh), from the list this file writes to fuzz_targets.txt.
if(NOT AMC_FUZZ)
  return()
endif()

# Coverage feedback from the libraries that read what the targets feed in,
# the generated CDR code among them (a target's own file, with the node
# templates it instantiates, has it anyway).
# Not from the numerics (model, optcon) or the unit tests: at the tests' -O0
# it made the sanitizer pass's tests 2.5 times slower.
foreach(lib amc_idl amc_common amc_config amc_robots amc_dds amc_shm amc_monitor amc_monitor_dds amc_schedule_link
            amc_sim amc_sim_node amc_rt_loop amc_supervisor)
  target_compile_options(${lib} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()
# Of the estimator and the experiment runner, their files' loaders only.
set_source_files_properties(${CMAKE_SOURCE_DIR}/components/estimator/src/estimator_settings.cpp
                            DIRECTORY ${CMAKE_SOURCE_DIR}/components/estimator PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)
set_source_files_properties(${CMAKE_SOURCE_DIR}/components/experiment/src/experiment_file.cpp
                            DIRECTORY ${CMAKE_SOURCE_DIR}/components/experiment PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link)

set(AMC_FUZZ_SECONDS 10 CACHE STRING "How long ctest fuzzes each target (the label fuzz)")
set(fuzz_list ${CMAKE_BINARY_DIR}/fuzz_targets.txt)
file(WRITE ${fuzz_list} "")

# amc_add_fuzz_target(NAME SOURCE LIBS ... SEEDS glob ...)
function(amc_add_fuzz_target name)
  cmake_parse_arguments(F "" "" "LIBS;SEEDS" ${ARGN})
  set(target fuzz_${name})
  add_executable(${target} ${name}_fuzz.cpp)
  target_link_libraries(${target} PRIVATE ${F_LIBS})
  target_compile_definitions(${target} PRIVATE AMC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  set(globs ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name}/*)
  foreach(g IN LISTS F_SEEDS)
    list(APPEND globs ${CMAKE_SOURCE_DIR}/${g})
  endforeach()
  file(GLOB seeds CONFIGURE_DEPENDS ${globs})
  if(NOT seeds)
    message(FATAL_ERROR "fuzz target ${name}: no seeds (${globs})")
  endif()
  # libFuzzer runs each file it is given once and exits: the seeds as a regression test.
  # From the source folder: a task command in a seed names its file as config/tasks/....
  add_test(NAME "fuzz corpus: ${name}" COMMAND ${target} ${seeds} WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
  set_tests_properties("fuzz corpus: ${name}" PROPERTIES LABELS unit)
  add_test(NAME "fuzz: ${name} for ${AMC_FUZZ_SECONDS} s"
           COMMAND ${CMAKE_SOURCE_DIR}/deploy/fuzz.sh run $<TARGET_FILE:${target}> ${AMC_FUZZ_SECONDS}
                   ${CMAKE_BINARY_DIR}/fuzz/ctest ${seeds})
  set_tests_properties("fuzz: ${name} for ${AMC_FUZZ_SECONDS} s" PROPERTIES LABELS fuzz)
  string(REPLACE ";" " " seed_line "${seeds}")
  file(APPEND ${fuzz_list} "${name} ${CMAKE_RUNTIME_OUTPUT_DIRECTORY}/${target} ${seed_line}\n")
endfunction()

# Configuration files, each through its own loader.
amc_add_fuzz_target(config_system LIBS amc_config SEEDS config/system.toml config/*/system.toml config/two_hosts/*.toml)
amc_add_fuzz_target(config_robot LIBS amc_robots SEEDS config/robots/*.toml)
amc_add_fuzz_target(config_sim LIBS amc_sim SEEDS config/sim.toml config/*/sim.toml)
amc_add_fuzz_target(config_rt_loop LIBS amc_rt_loop SEEDS config/rt_loop.toml)
amc_add_fuzz_target(config_mpc LIBS amc_optcon SEEDS config/mpc.toml config/*/mpc.toml)
amc_add_fuzz_target(config_supervisor LIBS amc_supervisor SEEDS config/supervisor.toml)
amc_add_fuzz_target(config_task LIBS amc_supervisor SEEDS config/tasks/*.toml config/*/tasks/*.toml)
amc_add_fuzz_target(config_scenario LIBS amc_sim SEEDS config/scenarios/*.toml config/*/scenarios/*.toml)
amc_add_fuzz_target(config_experiment LIBS amc_experiment SEEDS config/scenarios/*.toml config/*/scenarios/*.toml)
amc_add_fuzz_target(config_estimator LIBS amc_estimator SEEDS config/estimator.toml)
# Recordings.
amc_add_fuzz_target(recording_amcrec LIBS amc_monitor_dds)
amc_add_fuzz_target(recording_mcap LIBS amc_monitor_dds)
# Shared-memory segments.
amc_add_fuzz_target(shm_gain_schedule LIBS amc_shm)
amc_add_fuzz_target(shm_hardware_port LIBS amc_shm)
# The messages each component reads (recordings: corpus/recording_amcrec/ seeds them too).
amc_add_fuzz_target(messages_rt_loop LIBS amc_rt_loop_node amc_schedule_link amc_monitor SEEDS test/fuzz/corpus/recording_amcrec/*)
amc_add_fuzz_target(messages_mpc LIBS amc_mpc_node amc_monitor SEEDS test/fuzz/corpus/recording_amcrec/*)
amc_add_fuzz_target(messages_supervisor LIBS amc_supervisor amc_monitor SEEDS test/fuzz/corpus/recording_amcrec/*)
amc_add_fuzz_target(messages_sim LIBS amc_sim_node amc_monitor SEEDS test/fuzz/corpus/recording_amcrec/*)
amc_add_fuzz_target(messages_estimator LIBS amc_estimator_node amc_monitor SEEDS test/fuzz/corpus/recording_amcrec/*)
