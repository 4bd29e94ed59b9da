find_package(GTest REQUIRED)
include(GoogleTest)

# One folder per directory of src/, each test file named after its subject.
set(RHEODEM_TEST_SOURCES
  box/test_box.cpp
  box/test_kraynik_reinelt.cpp
  config/test_config.cpp
  config/test_hostile_input.cpp
  core/test_natural_log.cpp
  core/test_parallel.cpp
  forces/test_contact.cpp
  forces/test_interactions.cpp
  forces/test_lubrication.cpp
  forces/test_repulsion.cpp
  forces/test_resistances.cpp
  forces/test_rolling_resistance.cpp
  init/test_packing.cpp
  integrate/test_integrator.cpp
  io/test_output_files.cpp
  neighbours/test_neighbours.cpp
  observables/test_statistics.cpp
  overdamped/test_block_solver.cpp
  overdamped/test_contact_jacobian.cpp
  overdamped/test_implicit_step.cpp
  overdamped/test_network_preconditioner.cpp
  overdamped/test_overdamped.cpp
  overdamped/test_resistance_matrix.cpp
  overdamped/test_spring_growth.cpp
  overdamped/test_stress_control.cpp
  state/test_pair_state.cpp
  sim/test_extension.cpp
  sim/test_protocol.cpp
  sim/test_runner.cpp
  sim/test_simulation.cpp
  sim/test_thread_affinity.cpp
  sweep/test_sweep.cpp
)
foreach(src ${RHEODEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})  # test_support.hpp
  target_compile_definitions(${name} PRIVATE RHEODEM_SOURCE_DIR="${CMAKE_SOURCE_DIR}")  # README.md
  target_link_libraries(${name} PRIVATE rheodem_core rheodem_warnings GTest::gtest_main
                        Eigen3::Eigen nlohmann_json::nlohmann_json tomlplusplus::tomlplusplus)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()

add_test(NAME cli_interrupt_resume
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_interrupt_resume.sh $<TARGET_FILE:rheodem>)
set_tests_properties(cli_interrupt_resume PROPERTIES TIMEOUT 300)

add_test(NAME cli_sweep
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sweep/cli_sweep.sh $<TARGET_FILE:rheodem>)
set_tests_properties(cli_sweep PROPERTIES TIMEOUT 300)

add_test(NAME cli_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/app/cli_faults.sh $<TARGET_FILE:rheodem>)
set_tests_properties(cli_faults PROPERTIES TIMEOUT 300)

add_test(NAME layers_check
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/layers_check.sh ${CMAKE_SOURCE_DIR})
