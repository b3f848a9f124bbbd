# Google Benchmark programs bench_<subject> (docs/benchmarks.md). ctest does not run them.
# Each is added by one line: hullcap_add_benchmark(<name> <source> <deps...>)
function(hullcap_add_benchmark NAME SRC)
  add_executable(${NAME} ${SRC})
  target_include_directories(${NAME} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(${NAME} PRIVATE ${ARGN} benchmark::benchmark)
endfunction()
