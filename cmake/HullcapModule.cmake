# hullcap_add_module(NAME <name> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# A module is one folder and one static library `hullcap_<name>`. Its public headers are the
# .h files in the folder; they are included as "<folder>/<file>.h" from the repository root.
function(hullcap_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(hullcap_${M_NAME} STATIC ${M_SOURCES})
  target_include_directories(hullcap_${M_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(hullcap_${M_NAME} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
endfunction()

# A build that runs slower than the product (a sanitizer's) multiplies every test's time limit by
# this whole factor, and hands it to the tests as HULLCAP_TEST_TIME_SCALE for their own deadlines
# (tests/support/time_scale.h). scripts/sanitize.sh sets it; a normal build keeps 1.
set(HULLCAP_TEST_TIMEOUT_SCALE 1 CACHE STRING "Factor on every test's time limit (a whole number, 1 = as written)")
if(NOT HULLCAP_TEST_TIMEOUT_SCALE MATCHES "^[1-9][0-9]*$")
  message(FATAL_ERROR "HULLCAP_TEST_TIMEOUT_SCALE must be a whole number of at least 1, not '${HULLCAP_TEST_TIMEOUT_SCALE}'")
endif()

# A ThreadSanitizer build (scripts/sanitize.sh thread passes -fsanitize=thread in CMAKE_CXX_FLAGS).
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize=thread")
  set(HULLCAP_TSAN_BUILD ON)
else()
  set(HULLCAP_TSAN_BUILD OFF)
endif()

# hullcap_tsan_test_program(<target>): in a ThreadSanitizer build, a test program (or a program a
# test runs) runs oneTBB's parallel loops on the thread that calls them (tests/support/tsan_serial_tbb.cpp
# says why). Nothing in other builds.
function(hullcap_tsan_test_program TARGET)
  if(HULLCAP_TSAN_BUILD)
    target_sources(${TARGET} PRIVATE ${PROJECT_SOURCE_DIR}/tests/support/tsan_serial_tbb.cpp)
    target_link_libraries(${TARGET} PRIVATE TBB::tbb)
  endif()
endfunction()

# hullcap_add_test(<name> SOURCES ... DEPS ... [TIMEOUT s] [LABELS ...] [RESOURCE_LOCK name] [RUN_SERIAL]
#                  [TSAN_PARALLEL_LOOPS]):
# a GoogleTest executable registered with ctest; tests sharing a RESOURCE_LOCK never run at the same
# time, a RUN_SERIAL test runs alone. TIMEOUT is the limit at the product's speed (scaled above).
# TSAN_PARALLEL_LOOPS keeps oneTBB's loops parallel in a ThreadSanitizer build, for tests of code
# whose concurrency is those loops (the frame runner's concurrent frames).
function(hullcap_add_test NAME)
  cmake_parse_arguments(T "RUN_SERIAL;TSAN_PARALLEL_LOOPS" "TIMEOUT;RESOURCE_LOCK" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${NAME} ${T_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  if(NOT T_TSAN_PARALLEL_LOOPS)
    hullcap_tsan_test_program(${NAME})
  endif()
  include(GoogleTest)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  math(EXPR T_TIMEOUT "${T_TIMEOUT} * ${HULLCAP_TEST_TIMEOUT_SCALE}")
  set(props TIMEOUT ${T_TIMEOUT})
  if(NOT HULLCAP_TEST_TIMEOUT_SCALE EQUAL 1)
    list(APPEND props ENVIRONMENT "HULLCAP_TEST_TIME_SCALE=${HULLCAP_TEST_TIMEOUT_SCALE}")
  endif()
  if(T_LABELS)
    list(APPEND props LABELS "${T_LABELS}")
  endif()
  if(T_RESOURCE_LOCK)
    # Tests that stream cameras in real time must not compete with each other for the 2 cores.
    list(APPEND props RESOURCE_LOCK ${T_RESOURCE_LOCK})
  endif()
  if(T_RUN_SERIAL)
    # Real-time tests that must have the machine to themselves (nothing else runs meanwhile).
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  math(EXPR discovery_timeout "60 * ${HULLCAP_TEST_TIMEOUT_SCALE}")
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT ${discovery_timeout} PROPERTIES ${props})
endfunction()
