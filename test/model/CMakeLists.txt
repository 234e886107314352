# Every *_test.cpp here: a new robot's model test joins by being there (README "Adding a robot").
file(GLOB model_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
list(REMOVE_ITEM model_tests ${CMAKE_CURRENT_SOURCE_DIR}/amc_model_cli_test.cpp)  # a process test, below
# The frozen on-axis ballbot that a zero CoM offset must reproduce bit for
# bit: compiled as amc_model is (not at the tests' optimization level, which
# rounds differently), with the model's private headers.
add_library(amc_test_ballbot_on_axis STATIC reference/ballbot_on_axis.cpp)
target_include_directories(amc_test_ballbot_on_axis PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
                           PRIVATE ${CMAKE_SOURCE_DIR}/components/model/src)
target_link_libraries(amc_test_ballbot_on_axis PUBLIC amc_model)

amc_add_test(NAME test_model
  SOURCES ${model_tests}
  LIBS amc_model amc_test_allocation_counter amc_test_ballbot_on_axis
  NO_UNITY)

# The amc-model tool run as a process; it checks the tool's numbers against
# the library, so it needs the executable's path and the executable built first.
amc_add_test(NAME test_model_cli
  SOURCES amc_model_cli_test.cpp
  LIBS amc_model
  LABEL integration)
if(TARGET test_model_cli)  # not created in the unit-tests-only (sanitizer) pass
  target_compile_definitions(test_model_cli PRIVATE AMC_MODEL_EXECUTABLE="$<TARGET_FILE:amc-model>")
  add_dependencies(test_model_cli amc-model)
endif()

# The generated model code must be exactly what the generators produce now:
# regenerate into the build tree and compare byte for byte. SymPy comes from the
# system interpreter (Debian's python3-sympy), not from whatever python3 is on PATH.
set(AMC_SYMPY_PYTHON /usr/bin/python3 CACHE FILEPATH "Python interpreter with SymPy for tools/model_gen")
# Every generator tools/model_gen/<model>_gen.py (codegen.py is their shared part).
file(GLOB generators CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/model_gen/*_gen.py)
foreach(generator IN LISTS generators)
  get_filename_component(model ${generator} NAME_WE)
  string(REGEX REPLACE "_gen$" "" model ${model})
  set(test_name "test_model: generated ${model} code is up to date")
  add_test(NAME ${test_name}
    COMMAND ${CMAKE_COMMAND}
      -DPYTHON=${AMC_SYMPY_PYTHON}
      -DGENERATOR=${CMAKE_SOURCE_DIR}/tools/model_gen/${model}_gen.py
      -DCOMMITTED_DYNAMICS=${CMAKE_SOURCE_DIR}/components/model/src/generated/${model}_dynamics.hpp
      -DCOMMITTED_CONSTANTS=${CMAKE_SOURCE_DIR}/components/model/include/amc/model/generated/${model}_constants.hpp
      -DOUTPUT_DIR=${CMAKE_CURRENT_BINARY_DIR}/regenerated_${model}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/check_generated.cmake)
  # Not a sanitizer matter: runs in the main pass only (label "codegen", not "unit").
  set_tests_properties(${test_name} PROPERTIES LABELS codegen TIMEOUT 300)
endforeach()
