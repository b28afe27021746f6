cmake_minimum_required(VERSION 3.23)
project(regolith VERSION 0.1.0 DESCRIPTION "Lunar dust physics: DSMC plume gas, DEM grains, coupling, meteoroid ejecta" LANGUAGES CXX)

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

if(CMAKE_CURRENT_SOURCE_DIR STREQUAL CMAKE_SOURCE_DIR)
  set(REGOLITH_TOP_LEVEL ON)
else()
  set(REGOLITH_TOP_LEVEL OFF)
endif()

option(REGOLITH_OPENMP "Use OpenMP in the hot loops when it is found" ON)
option(REGOLITH_BUILD_TESTS "Build the doctest suite" ${REGOLITH_TOP_LEVEL})
option(REGOLITH_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${REGOLITH_TOP_LEVEL})
option(REGOLITH_BUILD_EXAMPLES "Build the examples" ${REGOLITH_TOP_LEVEL})
option(REGOLITH_SANITIZE "Build project code with ASan + UBSan" OFF)
option(REGOLITH_NATIVE "Compile tests, benchmarks and examples for the build machine's instruction set (-march=native)"
       ${REGOLITH_TOP_LEVEL})

find_package(Eigen3 3.4 REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED)
set(REGOLITH_HAVE_OPENMP OFF)
if(REGOLITH_OPENMP)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    set(REGOLITH_HAVE_OPENMP ON)
  endif()
endif()

# Generated header: version and how the package was configured.
if(REGOLITH_HAVE_OPENMP)
  set(REGOLITH_HAVE_OPENMP_BOOL true)
else()
  set(REGOLITH_HAVE_OPENMP_BOOL false)
endif()
configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/regolith/version.hpp @ONLY)

add_library(regolith INTERFACE)
add_library(regolith::regolith ALIAS regolith)
target_compile_features(regolith INTERFACE cxx_std_20)
file(GLOB_RECURSE REGOLITH_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/regolith/*.hpp)
target_sources(regolith INTERFACE
  FILE_SET HEADERS BASE_DIRS ${CMAKE_CURRENT_SOURCE_DIR}/include FILES ${REGOLITH_HEADERS}
  FILE_SET generated TYPE HEADERS BASE_DIRS ${CMAKE_CURRENT_BINARY_DIR}/generated
    FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/regolith/version.hpp)
target_link_libraries(regolith INTERFACE Eigen3::Eigen Boost::headers)
if(REGOLITH_HAVE_OPENMP)
  target_link_libraries(regolith INTERFACE OpenMP::OpenMP_CXX)
endif()

# Developer-only flags: never exported, linked only by tests, benchmarks and examples.
add_library(regolith_dev INTERFACE)
target_compile_options(regolith_dev INTERFACE -Wall -Wextra -Wpedantic -Werror)
# -march=native gives the grain contact kernel 4 lanes (AVX) instead of 2 (SSE2) and the
# compiler the machine's vector width; -ffp-contract=off keeps a * b + c two roundings, so
# that the lane kernel and the scalar law stay bitwise equal (test_lanes) with FMA present.
# AVX-512 stays off: GCC 12 warns falsely inside its own AVX-512 intrinsics as Eigen uses
# them (GCC bug 105593), and an 8-lane contact kernel measured no faster than 4 lanes.
# Header-only: code that includes regolith chooses its own flags; see docs/performance.md.
if(REGOLITH_NATIVE)
  include(CheckCXXCompilerFlag)
  check_cxx_compiler_flag("-march=native -mno-avx512f" REGOLITH_HAVE_MARCH_NATIVE)
  if(REGOLITH_HAVE_MARCH_NATIVE)
    target_compile_options(regolith_dev INTERFACE -march=native -mno-avx512f -ffp-contract=off)
  endif()
endif()
if(REGOLITH_SANITIZE)
  target_compile_options(regolith_dev INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(regolith_dev INTERFACE -fsanitize=address,undefined)
  target_compile_definitions(regolith_dev INTERFACE REGOLITH_SANITIZED=1)
endif()

if(REGOLITH_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(REGOLITH_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
if(REGOLITH_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()

# ---- install and package config ----
set(REGOLITH_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/regolith)
install(TARGETS regolith EXPORT regolithTargets FILE_SET HEADERS FILE_SET generated)
install(EXPORT regolithTargets NAMESPACE regolith:: DESTINATION ${REGOLITH_CMAKE_DIR})
export(EXPORT regolithTargets NAMESPACE regolith:: FILE ${CMAKE_CURRENT_BINARY_DIR}/regolithTargets.cmake)
configure_package_config_file(cmake/regolithConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/regolithConfig.cmake INSTALL_DESTINATION ${REGOLITH_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/regolithConfigVersion.cmake
  COMPATIBILITY SameMajorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/regolithConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/regolithConfigVersion.cmake
  DESTINATION ${REGOLITH_CMAKE_DIR})
install(FILES LICENSE DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/regolith)
