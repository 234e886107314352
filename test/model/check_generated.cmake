# cmake -DPYTHON=... -DGENERATOR=... -DCOMMITTED_DYNAMICS=... -DCOMMITTED_CONSTANTS=... -DOUTPUT_DIR=...
#       -P check_generated.cmake
# Runs a model generator into OUTPUT_DIR and fails unless both of its files
# equal the committed ones byte for byte.
file(REMOVE_RECURSE ${OUTPUT_DIR})
file(MAKE_DIRECTORY ${OUTPUT_DIR})
get_filename_component(dynamics_name ${COMMITTED_DYNAMICS} NAME)
get_filename_component(constants_name ${COMMITTED_CONSTANTS} NAME)
execute_process(
  COMMAND ${PYTHON} ${GENERATOR} --output ${OUTPUT_DIR}/${dynamics_name}
                                 --constants-output ${OUTPUT_DIR}/${constants_name}
  RESULT_VARIABLE status
  ERROR_VARIABLE stderr)
if(NOT status EQUAL 0)
  message(FATAL_ERROR "generator ${GENERATOR} failed (${status}):\n${stderr}")
endif()
foreach(pair "${dynamics_name};${COMMITTED_DYNAMICS}" "${constants_name};${COMMITTED_CONSTANTS}")
  list(GET pair 0 name)
  list(GET pair 1 committed)
  execute_process(COMMAND ${CMAKE_COMMAND} -E compare_files ${OUTPUT_DIR}/${name} ${committed}
                  RESULT_VARIABLE differs)
  if(NOT differs EQUAL 0)
    message(FATAL_ERROR "${committed} is out of date: regenerate with\n  ${PYTHON} ${GENERATOR}\n"
                        "(fresh output: ${OUTPUT_DIR}/${name})")
  endif()
endforeach()
message(STATUS "generated files match a fresh run of ${GENERATOR}")
