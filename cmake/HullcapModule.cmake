# hullcap_add_module(NAME <name> SOURCES ... PUBLIC_DEPS ... PRIVATE_DEPS ...)
# A module is one folder and one static library `hullcap_<name>`. Its public headers are the
# .h files in the folder; they are included as "<folder>/<file>.h" from the repository root.
function(hullcap_add_module)
  cmake_parse_arguments(M "" "NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(hullcap_${M_NAME} STATIC ${M_SOURCES})
  target_include_directories(hullcap_${M_NAME} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(hullcap_${M_NAME} PUBLIC ${M_PUBLIC_DEPS} PRIVATE ${M_PRIVATE_DEPS})
endfunction()

# hullcap_add_test(<name> SOURCES ... DEPS ... [TIMEOUT s] [LABELS ...] [RESOURCE_LOCK name] [RUN_SERIAL]):
# a GoogleTest executable registered with ctest; tests sharing a RESOURCE_LOCK never run at the same
# time, a RUN_SERIAL test runs alone.
function(hullcap_add_test NAME)
  cmake_parse_arguments(T "RUN_SERIAL" "TIMEOUT;RESOURCE_LOCK" "SOURCES;DEPS;LABELS" ${ARGN})
  add_executable(${NAME} ${T_SOURCES})
  target_link_libraries(${NAME} PRIVATE ${T_DEPS} GTest::gtest GTest::gtest_main)
  include(GoogleTest)
  if(NOT T_TIMEOUT)
    set(T_TIMEOUT 300)
  endif()
  set(props TIMEOUT ${T_TIMEOUT} LABELS "${T_LABELS}")
  if(T_RESOURCE_LOCK)
    # Tests that stream cameras in real time must not compete with each other for the 2 cores.
    list(APPEND props RESOURCE_LOCK ${T_RESOURCE_LOCK})
  endif()
  if(T_RUN_SERIAL)
    # Real-time tests that must have the machine to themselves (nothing else runs meanwhile).
    list(APPEND props RUN_SERIAL TRUE)
  endif()
  gtest_discover_tests(${NAME} DISCOVERY_TIMEOUT 60 PROPERTIES ${props})
endfunction()
