cmake_minimum_required(VERSION 3.25)
# The version is set here only; `hullcap --version` and the Debian package take it from here.
project(hullcap VERSION 0.1.0
  DESCRIPTION "Markerless volumetric motion capture studio"
  LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HULLCAP_BUILD_TESTS "Build the unit tests" ON)
option(HULLCAP_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(HULLCAP_WITH_MPI "Build the distributed (MPI) processing path" ON)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HullcapToolchain)
include(HullcapFuzz)
include(HullcapDependencies)
include(HullcapModule)

# Layers, bottom to top (docs/architecture.md): a module may only use those above it in this list.
add_subdirectory(common)
add_subdirectory(rigs)
add_subdirectory(session)
add_subdirectory(rigs/calibration)
add_subdirectory(sim)
add_subdirectory(capture)
add_subdirectory(carve)
add_subdirectory(skeleton)
add_subdirectory(skeleton/scan)
add_subdirectory(icp)
add_subdirectory(icp/functional)
add_subdirectory(live)
add_subdirectory(studio_app)
include(HullcapInstall)  # install rules and the Debian package (after the targets it installs)

# Code shared by the tests and the benchmarks, never part of the product (tests/support/).
if(HULLCAP_BUILD_TESTS OR HULLCAP_BUILD_BENCHMARKS)
  add_subdirectory(tests/support)
endif()
if(HULLCAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HULLCAP_BUILD_BENCHMARKS)
  add_subdirectory(tests/bench)
endif()
