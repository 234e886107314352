# The MCAP files and the Foxglove server, read by the ecosystem's own Node
# libraries (package.json; deploy/amc test runs npm ci here first).
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "foxglove: MCAP and the live server read by @mcap/core, omgidl-serialization and ws-protocol"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/foxglove_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("foxglove: MCAP and the live server read by @mcap/core, omgidl-serialization and ws-protocol"
                       PROPERTIES LABELS integration RUN_SERIAL TRUE TIMEOUT 180)
endif()
