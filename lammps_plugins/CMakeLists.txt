cmake_minimum_required(VERSION 3.16)
project(erosim_lammps_plugins LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -fno-math-errno -march=native")
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

# where the plugin goes: the erosim Python package directory that the lammps.plugins entry point names
set(EROSIM_PLUGIN_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../python/erosim/_plugins" CACHE PATH "plugin output directory")

include(cmake/LammpsWheel.cmake)

add_library(erosimplugin MODULE
  src/erosimplugin.cpp
  src/pair_sph_solid.cpp
  src/fix_sph_solid_integrate.cpp
  src/compute_sph_solid_energy.cpp
  src/fix_erodent.cpp
  src/fix_sph_solid_energy_guard.cpp
  src/fix_sph_solid_absorbing.cpp)
target_include_directories(erosimplugin PRIVATE src)
target_link_libraries(erosimplugin PRIVATE LAMMPS::lammps erosim::mpich)
target_compile_options(erosimplugin PRIVATE -Wall -Wextra -Wno-unused-parameter)
set_target_properties(erosimplugin PROPERTIES
  PREFIX ""
  SUFFIX ".so"
  LIBRARY_OUTPUT_DIRECTORY "${EROSIM_PLUGIN_DIR}")

# unit tests of the pure material and geometry laws (no LAMMPS needed)
option(EROSIM_UNIT_TESTS "build the C++ unit tests" ON)
if(EROSIM_UNIT_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  add_executable(erosim_unit_tests tests/test_material.cpp tests/test_geometry.cpp tests/test_guards.cpp)
  target_include_directories(erosim_unit_tests PRIVATE src)
  target_link_libraries(erosim_unit_tests PRIVATE GTest::gtest_main)
  include(GoogleTest)
  gtest_discover_tests(erosim_unit_tests)
endif()
