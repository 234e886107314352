# Deployment: the systemd units deploy/amc install-units writes.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "deploy: install-units into a temporary root, systemd-analyze verify silent on every unit"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/units_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR})
  set_tests_properties("deploy: install-units into a temporary root, systemd-analyze verify silent on every unit"
                       PROPERTIES LABELS integration TIMEOUT 60)
endif()

# deploy/amc demo --plant-robot and --no-estimation: listed, and refused before any build for a missing file, another
# kind of robot, or a system without an estimator.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "deploy: demo --plant-robot and --no-estimation are listed, a missing plant file, another kind of robot or no estimator to leave out is refused"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/demo_plant_test.sh ${CMAKE_SOURCE_DIR})
  set_tests_properties("deploy: demo --plant-robot and --no-estimation are listed, a missing plant file, another kind of robot or no estimator to leave out is refused"
                       PROPERTIES LABELS integration TIMEOUT 60)
endif()

# deploy/amc certs: files, modes, subjects and signatures checked with openssl; keys kept, --rotate; refusals at start.
if(NOT AMC_UNIT_TESTS_ONLY)
  add_test(NAME "deploy: certs makes verifiable credentials, keeps keys unless rotated, and a bad key or foreign CA stops a process at start"
           COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/certs_test.sh ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/bin)
  set_tests_properties("deploy: certs makes verifiable credentials, keeps keys unless rotated, and a bad key or foreign CA stops a process at start"
                       PROPERTIES LABELS integration TIMEOUT 120)
endif()

amc_slow_python_first()  # test/CMakeLists.txt
