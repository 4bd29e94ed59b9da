find_package(benchmark REQUIRED)
add_executable(rheodem_micro micro_benchmarks.cpp)
target_link_libraries(rheodem_micro PRIVATE rheodem_core rheodem_warnings benchmark::benchmark)

find_package(Threads REQUIRED)
add_executable(rheodem_core_latency core_latency.cpp)
target_link_libraries(rheodem_core_latency PRIVATE rheodem_warnings Threads::Threads)
