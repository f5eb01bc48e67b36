# One test program per component: every tests/*_test.cpp becomes an executable and a ctest test.
# A test file can add helpers of its own; nothing else needs editing when a component is added.
find_package(Catch2 2 REQUIRED)

add_library(matchstick_catch_main OBJECT catch_main.cpp)
target_link_libraries(matchstick_catch_main PUBLIC Catch2::Catch2 matchstick_dev)

file(GLOB MATCHSTICK_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
set(MATCHSTICK_CATCH_ARGS)
if(MATCHSTICK_SKIP_SLOW)
  set(MATCHSTICK_CATCH_ARGS "~[slow]")
endif()
foreach(src IN LISTS MATCHSTICK_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src} $<TARGET_OBJECTS:matchstick_catch_main>)
  target_link_libraries(${name} PRIVATE Catch2::Catch2 matchstick_dev)
  target_compile_definitions(${name} PRIVATE
    MATCHSTICK_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    MATCHSTICK_BINARY_DIR="${PROJECT_BINARY_DIR}")
  add_test(NAME ${name} COMMAND ${name} ${MATCHSTICK_CATCH_ARGS})
  # Idle OpenMP threads sleep instead of spinning (as scripts/riser runs): ctest -j2 runs two
  # multi-threaded tests on two cores, and spinning threads took 270 s for two parcel_weight_test
  # runs side by side against 76 s passive (48 s alone). The results do not depend on it.
  set_tests_properties(${name} PROPERTIES LABELS unit TIMEOUT 900
                       ENVIRONMENT "OMP_WAIT_POLICY=passive")
endforeach()

# Tests that run the example programs (tests/*_e2e_test.cpp, the settling test) find them through
# MATCHSTICK_BINARY_DIR; every test program depends on every example so they are built first.
if(MATCHSTICK_BUILD_EXAMPLES)
  file(GLOB MATCHSTICK_EXAMPLE_SOURCES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/examples/*.cpp)
  foreach(src IN LISTS MATCHSTICK_TEST_SOURCES)
    get_filename_component(name ${src} NAME_WE)
    foreach(ex IN LISTS MATCHSTICK_EXAMPLE_SOURCES)
      get_filename_component(exname ${ex} NAME_WE)
      add_dependencies(${name} ${exname})
    endforeach()
  endforeach()
endif()

# ---- the orientation study (scripts/study orientation, scripts/orientation_study.py) ----
# Plotting is never a build or test dependency: these tests exist only when /usr/bin/python3 (the
# interpreter the scripts use) imports numpy and matplotlib, checked here at configure time;
# otherwise they are absent, not failing. Reconfigure after installing python3-matplotlib.
execute_process(COMMAND /usr/bin/python3 -c "import numpy, matplotlib"
  RESULT_VARIABLE matchstick_study_python_rc OUTPUT_QUIET ERROR_QUIET)
if(matchstick_study_python_rc STREQUAL "0")
  # the statistics and claim rules on synthetic data (a few seconds)
  add_test(NAME orientation_study_selftest
    COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/orientation_study_test.py)
  set_tests_properties(orientation_study_selftest PROPERTIES LABELS unit TIMEOUT 120)
  # the whole pipeline: 18 quick riser runs (~1.5 min on 2 cores), the report and its figures in
  # a scratch directory of the build tree. Like the [slow] Catch2 cases, not in the ASan suite.
  if(MATCHSTICK_BUILD_EXAMPLES AND NOT MATCHSTICK_SKIP_SLOW)
    add_test(NAME orientation_study_quick
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/orientation_study_quick.sh
              ${CMAKE_CURRENT_BINARY_DIR}/orientation_study_quick)
    set_tests_properties(orientation_study_quick PROPERTIES
      LABELS slow TIMEOUT 600 PROCESSORS 2
      ENVIRONMENT "MATCHSTICK_RISER=$<TARGET_FILE:riser>")
  endif()
else()
  message(STATUS "matchstick: /usr/bin/python3 cannot import numpy and matplotlib; "
                 "the orientation_study tests are not registered")
endif()

# ---- every public header compiles on its own ----
file(GLOB_RECURSE MATCHSTICK_HEADERS CONFIGURE_DEPENDS RELATIVE ${PROJECT_SOURCE_DIR}/include
  ${PROJECT_SOURCE_DIR}/include/matchstick/*.hpp)
set(header_sources)
if(NOT MATCHSTICK_WITH_MPI) # the MPI headers need <mpi.h>
  list(FILTER MATCHSTICK_HEADERS EXCLUDE REGEX "^matchstick/parallel/")
endif()
foreach(h IN LISTS MATCHSTICK_HEADERS)
  string(MAKE_C_IDENTIFIER ${h} id)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/header_check/${id}.cpp)
  file(CONFIGURE OUTPUT ${out} CONTENT "#include <${h}>\n#include <${h}> // include guard works\n")
  list(APPEND header_sources ${out})
endforeach()
add_library(matchstick_header_check OBJECT ${header_sources})
target_link_libraries(matchstick_header_check PRIVATE matchstick_dev)
if(MATCHSTICK_WITH_MPI)
  target_link_libraries(matchstick_header_check PRIVATE matchstick::mpi)
endif()
# Build the check as a test so a header that stops compiling alone fails ctest, not just make.
add_test(NAME header_self_contained
  COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target matchstick_header_check)
set_tests_properties(header_self_contained PROPERTIES LABELS unit)

# ---- a consumer project builds against the installed package and against the source tree ----
if(NOT MATCHSTICK_SANITIZE)
  add_test(NAME consumer_package
    COMMAND ${CMAKE_COMMAND}
      -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
      -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer
      -DGENERATOR=${CMAKE_GENERATOR}
      -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
  set_tests_properties(consumer_package PROPERTIES LABELS package TIMEOUT 600)
endif()

# ---- the decomposition over MPI processes (issue 16): 1, 2 and 3 ranks against one process ----
# tests/mpi_riser.cpp has its own main (MPI_Init); each run compares the state hash of the
# decomposed riser with a serial riser's on rank 0, and continues a checkpoint on another rank
# count. Oversubscribed on a 2-core machine: Open MPI then yields when idle (the environment
# below), or three busy-polling ranks starve each other.
if(MATCHSTICK_WITH_MPI)
  add_executable(mpi_riser_test mpi_riser.cpp)
  target_link_libraries(mpi_riser_test PRIVATE matchstick_dev matchstick::mpi)
  execute_process(COMMAND ${MPIEXEC_EXECUTABLE} --version OUTPUT_VARIABLE matchstick_mpiexec_version
                  ERROR_QUIET)
  set(matchstick_mpi_flags)
  if(matchstick_mpiexec_version MATCHES "Open MPI|OpenRTE")
    set(matchstick_mpi_flags --oversubscribe)
  endif()
  set(matchstick_mpi_env "OMP_NUM_THREADS=1;OMP_WAIT_POLICY=passive;OMPI_MCA_mpi_yield_when_idle=1;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")
  set(matchstick_mpi_quick)
  if(MATCHSTICK_SKIP_SLOW) # the sanitizer suite: one case and the restart
    set(matchstick_mpi_quick --quick)
  endif()
  if(MATCHSTICK_SANITIZE)
    # LeakSanitizer reports Open MPI's own allocations at MPI_Finalize (ompi_op_base_op_select,
    # components dlclose'd by then, so no suppression can name them); ASan's memory errors and
    # UBSan stay on
    string(APPEND matchstick_mpi_env ";ASAN_OPTIONS=detect_leaks=0")
  endif()
  foreach(np 1 2 3)
    add_test(NAME mpi_riser_np${np}
      COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${matchstick_mpi_flags}
              ${MPIEXEC_PREFLAGS} $<TARGET_FILE:mpi_riser_test> ${MPIEXEC_POSTFLAGS}
              ${matchstick_mpi_quick})
    set_tests_properties(mpi_riser_np${np} PROPERTIES LABELS mpi TIMEOUT 900 PROCESSORS 2
      ENVIRONMENT "${matchstick_mpi_env}")
  endforeach()
  # the driver under mpiexec: the same summary, files and frames as one process
  if(MATCHSTICK_BUILD_EXAMPLES)
    add_test(NAME mpi_riser_e2e_np2
      COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_riser_e2e.sh $<TARGET_FILE:riser>
              ${MPIEXEC_EXECUTABLE} 2 ${CMAKE_CURRENT_BINARY_DIR}/mpi_riser_e2e ${matchstick_mpi_flags})
    set_tests_properties(mpi_riser_e2e_np2 PROPERTIES LABELS mpi TIMEOUT 600 PROCESSORS 2
      ENVIRONMENT "${matchstick_mpi_env}")
  endif()
endif()
