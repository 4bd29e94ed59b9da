find_package(GTest REQUIRED)
include(GoogleTest)

set(RHEODEM_TEST_SOURCES
  test_resistances.cpp
)
foreach(src ${RHEODEM_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE rheodem_core rheodem_warnings GTest::gtest_main)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endforeach()
