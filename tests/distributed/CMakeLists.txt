# Tests of the frame runner (studio_app/distributed/, docs/distributed.md).
# The probe stage: a synthetic per-frame task shared by the tests and bench_distributed.
add_library(hullcap_distributed_probe STATIC probe_task.cpp)
target_include_directories(hullcap_distributed_probe PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hullcap_distributed_probe PUBLIC hullcap_distributed hullcap_session
  PRIVATE nlohmann_json::nlohmann_json opencv_core)
add_executable(distributed_probe distributed_probe.cpp)
target_link_libraries(distributed_probe PRIVATE hullcap_distributed_probe CLI11::CLI11)

hullcap_add_test(distributed_test
  SOURCES frame_ledger_test.cpp frame_schedule_test.cpp wire_format_test.cpp
          frame_runner_test.cpp chain_runner_test.cpp session_digest_stage_test.cpp
  DEPS hullcap_distributed_probe nlohmann_json::nlohmann_json opencv_core
  LABELS distributed TSAN_PARALLEL_LOOPS)
if(HULLCAP_WITH_MPI)
  # Runs distributed_probe under mpirun: 3 ranks on this machine, compared with one process.
  hullcap_add_test(distributed_mpi_test SOURCES distributed_mpi_test.cpp
    DEPS hullcap_distributed_probe nlohmann_json::nlohmann_json
    LABELS distributed TIMEOUT 120)
  add_dependencies(distributed_mpi_test distributed_probe)
  target_compile_definitions(distributed_mpi_test PRIVATE
    HULLCAP_MPIEXEC="${MPIEXEC_EXECUTABLE}" HULLCAP_PROBE="$<TARGET_FILE:distributed_probe>")
  # `hullcap batch` itself under mpirun; the carve stage on analytic silhouettes (tests/carve).
  target_sources(distributed_mpi_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/carve/analytic_scene.cpp)
  target_link_libraries(distributed_mpi_test PRIVATE hullcap_session TBB::tbb opencv_imgcodecs)
  target_compile_definitions(distributed_mpi_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
  add_dependencies(distributed_mpi_test hullcap)

  # `hullcap key` and `hullcap track` under mpirun, against one process and the library.
  hullcap_add_test(distributed_commands_mpi_test SOURCES commands_mpi_test.cpp
    DEPS hullcap_keying hullcap_icp hullcap_skeleton hullcap_carve hullcap_session hullcap_test_support
         nlohmann_json::nlohmann_json
    LABELS distributed TIMEOUT 120)
  add_dependencies(distributed_commands_mpi_test hullcap)
  target_compile_definitions(distributed_commands_mpi_test PRIVATE
    HULLCAP_MPIEXEC="${MPIEXEC_EXECUTABLE}" HULLCAP_EXE="$<TARGET_FILE:hullcap>")
endif()
# Keyer models built once and shared between ranks: the encoding round trip and the plan it gives.
hullcap_add_test(distributed_key_models_test SOURCES key_models_test.cpp
  DEPS hullcap_distributed hullcap_keying hullcap_session opencv_core opencv_imgproc opencv_imgcodecs
  LABELS distributed)
# The stages chained in memory against the same stages through the session's files.
hullcap_add_test(stage_chain_test SOURCES stage_chain_test.cpp
  DEPS hullcap_distributed hullcap_keying hullcap_carve hullcap_icp hullcap_skeleton hullcap_sim hullcap_session
       hullcap_test_support opencv_core opencv_imgcodecs
  LABELS distributed TIMEOUT 300)
target_include_directories(stage_chain_test PRIVATE ${PROJECT_SOURCE_DIR})
