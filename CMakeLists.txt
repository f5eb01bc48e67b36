cmake_minimum_required(VERSION 3.21)
project(matchstick
  VERSION 0.1.0
  DESCRIPTION "Header-only CFD-DEM of rigid cylinders in a circulating fluidized bed riser"
  LANGUAGES CXX)

# Tests, examples and benchmarks only when matchstick is the top-level project,
# or when a consumer asks for them.
option(MATCHSTICK_BUILD_TESTS "Build the test suite" ${PROJECT_IS_TOP_LEVEL})
option(MATCHSTICK_BUILD_EXAMPLES "Build the example drivers (riser, duct_flow, ...)" ${PROJECT_IS_TOP_LEVEL})
option(MATCHSTICK_BUILD_BENCHMARKS "Build the Google Benchmark programs" ${PROJECT_IS_TOP_LEVEL})
option(MATCHSTICK_SANITIZE "Build the project's own targets with ASan+UBSan" OFF)
option(MATCHSTICK_SKIP_SLOW "Skip the test cases tagged [slow] (used by the sanitizer build)" OFF)
option(MATCHSTICK_WERROR "Treat warnings as errors in the project's own targets" ${PROJECT_IS_TOP_LEVEL})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
include(GNUInstallDirs)

# ---- the library: an INTERFACE target, Eigen and the standard library only ----
add_library(matchstick INTERFACE)
add_library(matchstick::matchstick ALIAS matchstick)
target_compile_features(matchstick INTERFACE cxx_std_20)
target_include_directories(matchstick INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(matchstick INTERFACE Eigen3::Eigen)

# matchstick::io: the writers in include/matchstick/io/ (VTK, JSON) need fmt, and the checkpoint
# file (io/checkpoint_file.hpp) zlib's crc32; the core does not.
find_package(fmt QUIET)
find_package(ZLIB QUIET)
if(fmt_FOUND AND ZLIB_FOUND)
  set(MATCHSTICK_HAS_IO TRUE)
else()
  set(MATCHSTICK_HAS_IO FALSE)
  if(PROJECT_IS_TOP_LEVEL)
    message(STATUS "matchstick::io not built: it needs fmt and zlib (Debian: libfmt-dev zlib1g-dev)")
  endif()
endif()
if(MATCHSTICK_HAS_IO)
  add_library(matchstick_io INTERFACE)
  add_library(matchstick::io ALIAS matchstick_io)
  set_target_properties(matchstick_io PROPERTIES EXPORT_NAME io)
  target_link_libraries(matchstick_io INTERFACE matchstick fmt::fmt ZLIB::ZLIB)
endif()

# matchstick::mpi: the processes' decomposition over MPI (include/matchstick/parallel/; issue 16).
# Optional and auto-detected: ON when CMake finds an MPI C++ compiler wrapper and library (Debian:
# libopenmpi-dev), and then the riser driver runs under mpirun and the MPI tests are registered.
# The core headers, coupling/slab_decomposition.hpp included, do not include <mpi.h>.
find_package(MPI QUIET COMPONENTS CXX)
option(MATCHSTICK_WITH_MPI "Build the MPI decomposition (matchstick::mpi), its tests and an MPI riser" ${MPI_CXX_FOUND})
if(MATCHSTICK_WITH_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
  add_library(matchstick_mpi INTERFACE)
  add_library(matchstick::mpi ALIAS matchstick_mpi)
  set_target_properties(matchstick_mpi PROPERTIES EXPORT_NAME mpi)
  target_link_libraries(matchstick_mpi INTERFACE matchstick MPI::MPI_CXX)
  target_compile_definitions(matchstick_mpi INTERFACE MATCHSTICK_WITH_MPI=1)
elseif(PROJECT_IS_TOP_LEVEL)
  message(STATUS "matchstick::mpi not built: no MPI found (Debian: libopenmpi-dev openmpi-bin)")
endif()

# ---- install + exported package ----
include(CMakePackageConfigHelpers)
install(DIRECTORY include/matchstick DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(TARGETS matchstick EXPORT matchstickTargets)
if(MATCHSTICK_HAS_IO)
  install(TARGETS matchstick_io EXPORT matchstickTargets)
endif()
if(MATCHSTICK_WITH_MPI)
  install(TARGETS matchstick_mpi EXPORT matchstickTargets)
endif()
set(MATCHSTICK_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/matchstick)
install(EXPORT matchstickTargets NAMESPACE matchstick:: DESTINATION ${MATCHSTICK_CMAKE_DIR})
configure_package_config_file(cmake/matchstickConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/matchstickConfig.cmake
  INSTALL_DESTINATION ${MATCHSTICK_CMAKE_DIR})
# A header-only library does not depend on the architecture.
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/matchstickConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/matchstickConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/matchstickConfigVersion.cmake
        DESTINATION ${MATCHSTICK_CMAKE_DIR})

# ---- the project's own targets ----
if(MATCHSTICK_BUILD_TESTS OR MATCHSTICK_BUILD_EXAMPLES OR MATCHSTICK_BUILD_BENCHMARKS)
  include(cmake/Warnings.cmake)
  include(cmake/Sanitizers.cmake)
  # Internal target the project's own programs link: the library plus warnings/sanitizers.
  add_library(matchstick_dev INTERFACE)
  target_link_libraries(matchstick_dev INTERFACE matchstick::matchstick)
  if(MATCHSTICK_HAS_IO)
    target_link_libraries(matchstick_dev INTERFACE matchstick::io)
  endif()
  matchstick_set_warnings(matchstick_dev)
  matchstick_set_sanitizers(matchstick_dev)
  find_package(OpenMP COMPONENTS CXX)
  if(OpenMP_CXX_FOUND)
    target_link_libraries(matchstick_dev INTERFACE OpenMP::OpenMP_CXX)
  endif()
endif()

if(MATCHSTICK_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(MATCHSTICK_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(MATCHSTICK_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
