# Frame-parallel processing of sessions (docs/distributed.md): library hullcap_distributed.
# With HULLCAP_WITH_MPI the runner spreads frames over the ranks of an MPI job; without it the same
# interface runs every frame in one process. MPI's headers stay in mpi_frame_runner.cpp.
# The product's stages (key, carve, track) are here too: the commands and the batch use them.
set(HULLCAP_DISTRIBUTED_SOURCES
  frame_ledger.cpp frame_schedule.cpp wire_format.cpp thread_limit.cpp unit_executor.cpp
  frame_runner.cpp chain_runner.cpp shared_work.cpp stage_task.cpp session_digest_stage.cpp)
if(HULLCAP_WITH_MPI)
  list(APPEND HULLCAP_DISTRIBUTED_SOURCES mpi_frame_runner.cpp)
endif()
hullcap_add_module(NAME distributed
  SOURCES ${HULLCAP_DISTRIBUTED_SOURCES}
  PUBLIC_DEPS hullcap_session hullcap_keying hullcap_carve hullcap_icp hullcap_skeleton
  PRIVATE_DEPS TBB::tbb opencv_core nlohmann_json::nlohmann_json Threads::Threads)
if(HULLCAP_WITH_MPI)
  target_link_libraries(hullcap_distributed PRIVATE MPI::MPI_CXX)
  target_compile_definitions(hullcap_distributed PRIVATE HULLCAP_HAVE_MPI=1)
endif()
