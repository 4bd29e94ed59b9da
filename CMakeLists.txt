cmake_minimum_required(VERSION 3.25)
project(rheodem VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -fno-math-errno lets sqrt and log compile to plain instructions (nothing here reads
# errno); IEEE semantics are otherwise kept (no -ffast-math), so results are reproducible.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -fno-math-errno")

option(RHEODEM_WERROR "Treat warnings as errors" OFF)
# Code for this machine's instruction set (AVX2 / AVX-512 where present): faster on the
# machine that built it, unusable on older ones, and results differ from the generic
# build's in the last bits (fused multiply-adds). Off: binaries run on any x86-64.
option(RHEODEM_NATIVE "Compile for the building machine's CPU (-march=native)" OFF)
if(RHEODEM_NATIVE)
  add_compile_options(-march=native)
endif()
option(RHEODEM_TESTS "Build the tests" ON)
option(RHEODEM_BENCH "Build the micro-benchmarks (Google Benchmark)" ON)

find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Eigen3 REQUIRED NO_MODULE)
find_package(ZLIB REQUIRED)  # CRC-32 of checkpoints
# SuiteSparse CHOLMOD (Debian's libsuitesparse-dev ships no CMake package for it).
find_path(CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
find_library(CHOLMOD_LIBRARY cholmod REQUIRED)

# The commit a binary was built from, for its summaries: found at every build (not only
# when CMake configures), so an incremental build never reports an older commit.
set(RHEODEM_REVISION_HEADER ${CMAKE_BINARY_DIR}/generated/rheodem_revision.hpp)
add_custom_target(rheodem_revision
                  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUTPUT=${RHEODEM_REVISION_HEADER}
                          -P ${CMAKE_SOURCE_DIR}/cmake/revision.cmake
                  BYPRODUCTS ${RHEODEM_REVISION_HEADER}
                  COMMENT "Source revision")

add_library(rheodem_warnings INTERFACE)
target_compile_options(rheodem_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow -Wconversion
                       -Wno-sign-conversion $<$<BOOL:${RHEODEM_WERROR}>:-Werror>
                       # -Wpsabi notes that AVX vectors passed by value in code compiled without
                       # AVX would change the ABI of such calls; the pair laws' lane instances
                       # (core/vec3_lanes.hpp) are always inlined into AVX code, never called.
                       -Wno-psabi
                       # GCC 12 reports (maybe-)uninitialized inside its own avx512fintrin.h
                       $<$<BOOL:${RHEODEM_NATIVE}>:-Wno-maybe-uninitialized -Wno-uninitialized>)

# One library per layer of src/ (cmake/layers.cmake), each linked only to the layers
# below it; a build step fails on any include from a higher layer.
file(GLOB_RECURSE RHEODEM_ALL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/*.hpp ${CMAKE_SOURCE_DIR}/src/*.cpp)
set(RHEODEM_LAYER_STAMP ${CMAKE_BINARY_DIR}/generated/layers.stamp)
add_custom_command(OUTPUT ${RHEODEM_LAYER_STAMP}
                   COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DSTAMP=${RHEODEM_LAYER_STAMP}
                           -P ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake
                   DEPENDS ${RHEODEM_ALL_SOURCES} ${CMAKE_SOURCE_DIR}/cmake/layers.cmake
                           ${CMAKE_SOURCE_DIR}/cmake/check_layers.cmake
                   COMMENT "Layering of src/ (cmake/layers.cmake)")
add_custom_target(rheodem_layers DEPENDS ${RHEODEM_LAYER_STAMP})

# core: header-only plain data and maths.
add_library(rheodem_layer_core INTERFACE)
target_include_directories(rheodem_layer_core INTERFACE src)
target_link_libraries(rheodem_layer_core INTERFACE OpenMP::OpenMP_CXX Eigen3::Eigen)

# rheodem_layer(NAME LOWER SOURCES...): a layer's library on top of LOWER.
function(rheodem_layer name lower)
  add_library(rheodem_layer_${name} STATIC ${ARGN})
  target_link_libraries(rheodem_layer_${name} PUBLIC rheodem_layer_${lower} PRIVATE rheodem_warnings)
  add_dependencies(rheodem_layer_${name} rheodem_layers)
endfunction()

rheodem_layer(geometry core
  src/box/box.cpp
  src/box/boundaries.cpp
  src/box/kraynik_reinelt.cpp
  src/box/lattice_reduction.cpp
  src/box/deformation.cpp
  src/box/matrix_exponential.cpp
  src/flow/imposed_flow.cpp)
rheodem_layer(neighbours geometry
  src/neighbours/cell_list.cpp
  src/neighbours/pair_list.cpp
  src/neighbours/spatial_order.cpp)
rheodem_layer(state neighbours
  src/state/particles.cpp
  src/state/contact_history.cpp
  src/state/wrap.cpp)
rheodem_layer(physics state
  src/forces/interactions.cpp
  src/integrate/velocity_verlet.cpp
  src/init/packing.cpp)
rheodem_layer(observables physics
  src/observables/stress.cpp
  src/observables/contact_statistics.cpp
  src/observables/flow_observables.cpp
  src/observables/window_average.cpp
  src/observables/block_average.cpp)
rheodem_layer(overdamped observables
  src/overdamped/block_incomplete_cholesky.cpp
  src/overdamped/block_matrix.cpp
  src/overdamped/contact_jacobian.cpp
  src/overdamped/spring_growth.cpp
  src/overdamped/force_balance.cpp
  src/overdamped/resistance_matrix.cpp
  src/overdamped/sparse_solver.cpp
  src/overdamped/network_preconditioner.cpp
  src/overdamped/stress_control.cpp)
target_include_directories(rheodem_layer_overdamped SYSTEM PUBLIC ${CHOLMOD_INCLUDE_DIR})
target_link_libraries(rheodem_layer_overdamped PRIVATE ${CHOLMOD_LIBRARY})
rheodem_layer(config overdamped
  src/config/config.cpp
  src/config/config_keys.cpp
  src/config/derived.cpp)
target_link_libraries(rheodem_layer_config PRIVATE tomlplusplus::tomlplusplus)
rheodem_layer(io config
  src/io/timeseries.cpp
  src/io/dump.cpp
  src/io/checkpoint.cpp
  src/io/output_file.cpp
  src/io/run_directory.cpp
  src/io/summary.cpp)
target_include_directories(rheodem_layer_io PRIVATE ${CMAKE_BINARY_DIR}/generated)
add_dependencies(rheodem_layer_io rheodem_revision)
target_link_libraries(rheodem_layer_io PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
rheodem_layer(sim io
  src/sim/initial_cell.cpp
  src/sim/protocol.cpp
  src/sim/simulation.cpp
  src/sim/inertialess_step.cpp
  src/sim/verlet_step.cpp
  src/sim/runner.cpp
  src/sim/thread_affinity.cpp)
rheodem_layer(sweep sim
  src/sweep/sweep_spec.cpp
  src/sweep/sweep_runner.cpp
  src/sweep/results_table.cpp)
target_link_libraries(rheodem_layer_sweep PRIVATE tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)

# Everything below the command line, for the executables, tests and benchmarks.
add_library(rheodem_core INTERFACE)
target_link_libraries(rheodem_core INTERFACE rheodem_layer_sweep)

add_executable(rheodem src/app/main.cpp)
target_link_libraries(rheodem PRIVATE rheodem_core rheodem_warnings CLI11::CLI11)
target_compile_definitions(rheodem PRIVATE RHEODEM_PYTHON_DIR="${CMAKE_SOURCE_DIR}/python")

if(RHEODEM_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(RHEODEM_BENCH)
  add_subdirectory(bench)
endif()
