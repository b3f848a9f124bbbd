# Frame-parallel processing of sessions (docs/distributed.md): library hullcap_distributed.
# With HULLCAP_WITH_MPI the runner spreads frames over the ranks of an MPI job; without it the same
# interface runs every frame in one process. MPI's headers stay in mpi_frame_runner.cpp.
set(HULLCAP_DISTRIBUTED_SOURCES
  fingerprint.cpp frame_ledger.cpp frame_schedule.cpp wire_format.cpp thread_limit.cpp unit_executor.cpp
  frame_runner.cpp shared_work.cpp session_digest_stage.cpp)
if(HULLCAP_WITH_MPI)
  list(APPEND HULLCAP_DISTRIBUTED_SOURCES mpi_frame_runner.cpp)
endif()
# The product's stages, each when its module is part of the build (the commands and the batch use them).
set(HULLCAP_DISTRIBUTED_STAGE_DEPS)
if(TARGET hullcap_keying)
  list(APPEND HULLCAP_DISTRIBUTED_SOURCES key_stage.cpp)
  list(APPEND HULLCAP_DISTRIBUTED_STAGE_DEPS hullcap_keying)
endif()
if(TARGET hullcap_carve)
  list(APPEND HULLCAP_DISTRIBUTED_SOURCES carve_stage.cpp)
  list(APPEND HULLCAP_DISTRIBUTED_STAGE_DEPS hullcap_carve)
endif()
if(TARGET hullcap_icp AND TARGET hullcap_skeleton)
  list(APPEND HULLCAP_DISTRIBUTED_SOURCES track_stage.cpp)
  list(APPEND HULLCAP_DISTRIBUTED_STAGE_DEPS hullcap_icp hullcap_skeleton)
endif()
hullcap_add_module(NAME distributed
  SOURCES ${HULLCAP_DISTRIBUTED_SOURCES}
  PUBLIC_DEPS hullcap_rigs ${HULLCAP_DISTRIBUTED_STAGE_DEPS}
  PRIVATE_DEPS TBB::tbb opencv_core opencv_imgcodecs nlohmann_json::nlohmann_json Threads::Threads)
# Lets the hullcap commands know the runner exists (cmd_batch.cpp).
target_compile_definitions(hullcap_distributed PUBLIC HULLCAP_HAVE_DISTRIBUTED=1)
foreach(stage KEY CARVE TRACK)
  string(TOLOWER ${stage} stage_file)
  if("${stage_file}_stage.cpp" IN_LIST HULLCAP_DISTRIBUTED_SOURCES)
    target_compile_definitions(hullcap_distributed PUBLIC HULLCAP_HAVE_${stage}_STAGE=1)
  endif()
endforeach()
if(HULLCAP_WITH_MPI)
  target_link_libraries(hullcap_distributed PRIVATE MPI::MPI_CXX)
  target_compile_definitions(hullcap_distributed PRIVATE HULLCAP_HAVE_MPI=1)
endif()
