find_package(GTest REQUIRED)
include(GoogleTest)

set(RHEODEM_TEST_SOURCES
  test_resistances.cpp
  test_lubrication.cpp
  test_contact.cpp
  test_interactions.cpp
  test_box.cpp
  test_neighbours.cpp
  test_packing.cpp
  test_simulation.cpp
  test_config.cpp
  test_runner.cpp
  test_extension.cpp
  test_kraynik_reinelt.cpp
  test_protocol.cpp
  test_resistance_matrix.cpp
  test_block_solver.cpp
  test_overdamped.cpp
  test_stress_control.cpp
  test_statistics.cpp
  test_sweep.cpp
  test_thread_affinity.cpp
  test_integrator.cpp
  test_natural_log.cpp
  test_parallel.cpp
  test_implicit_step.cpp
  test_output_files.cpp
  test_hostile_input.cpp
)
foreach(src ${RHEODEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rheodem_core rheodem_warnings GTest::gtest_main
                        Eigen3::Eigen nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

add_test(NAME cli_interrupt_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_interrupt_resume.sh $<TARGET_FILE:rheodem>)
set_tests_properties(cli_interrupt_resume PROPERTIES TIMEOUT 300)

add_test(NAME cli_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_sweep.sh $<TARGET_FILE:rheodem>)
set_tests_properties(cli_sweep PROPERTIES TIMEOUT 300)

add_test(NAME cli_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_faults.sh $<TARGET_FILE:rheodem>)
set_tests_properties(cli_faults PROPERTIES TIMEOUT 300)

add_test(NAME layers_check
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers_check.sh ${CMAKE_SOURCE_DIR})
