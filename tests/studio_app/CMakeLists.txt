hullcap_add_test(report_test SOURCES report_test.cpp DEPS hullcap_report opencv_imgcodecs)
hullcap_add_test(bvh_export_test SOURCES bvh_export_test.cpp DEPS hullcap_export)
hullcap_add_test(blender_bvh_test SOURCES blender_bvh_test.cpp DEPS hullcap_export)
hullcap_add_test(app_commands_test SOURCES app_commands_test.cpp command_run.cpp
  DEPS hullcap_icp hullcap_skeleton hullcap_session hullcap_test_support nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(app_commands_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(app_commands_test hullcap)
# Each writing command killed at random points, or stopped by a full disk, then run again.
hullcap_add_test(interrupted_commands_test SOURCES interrupted_commands_test.cpp folder_contents.cpp ../capture/namespace_runner.cpp
                 DEPS nlohmann_json::nlohmann_json TIMEOUT 600 LABELS faults)
target_compile_definitions(interrupted_commands_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(interrupted_commands_test hullcap)
# Video files in (import-video) and review videos out (export-video), through the hullcap program.
hullcap_add_test(video_pipeline_test SOURCES video_pipeline_test.cpp command_run.cpp
  DEPS hullcap_icp hullcap_sim hullcap_session opencv_videoio opencv_imgproc opencv_imgcodecs nlohmann_json::nlohmann_json TIMEOUT 180)
target_compile_definitions(video_pipeline_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(video_pipeline_test hullcap hullcap_video_io)
# C3D, TRC, MOT and the motion filter, read back by readers written from the formats' descriptions.
hullcap_add_test(biomech_export_test SOURCES biomech_export_test.cpp DEPS hullcap_export)
# hullcap export's biomechanics formats and --filter as an operator runs them.
hullcap_add_test(biomech_cli_test SOURCES biomech_cli_test.cpp command_run.cpp
  DEPS hullcap_icp hullcap_skeleton hullcap_session hullcap_test_support nlohmann_json::nlohmann_json TIMEOUT 120)
target_compile_definitions(biomech_cli_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(biomech_cli_test hullcap)
# Filtered vs raw joint centres of simulated, carved and tracked performances against the truth.
hullcap_add_test(filter_accuracy_test SOURCES filter_accuracy_test.cpp
  DEPS hullcap_icp hullcap_carve hullcap_sim hullcap_skeleton hullcap_session nlohmann_json::nlohmann_json TIMEOUT 300)
target_include_directories(filter_accuracy_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(filter_accuracy_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(filter_accuracy_test hullcap)
hullcap_add_test(export_rig_test SOURCES export_rig_test.cpp DEPS hullcap_avatar hullcap_carve hullcap_skeleton hullcap_test_support TIMEOUT 120)
# hullcap export to FBX and GLB, imported by Blender (headless) and checked by the Khronos glTF
# validator (npm, installed into the build directory); renders the pictures of docs/retargeting.md.
hullcap_add_test(avatar_export_test SOURCES avatar_export_test.cpp command_run.cpp
  DEPS hullcap_icp hullcap_skeleton hullcap_session hullcap_test_support TIMEOUT 300)
target_compile_definitions(avatar_export_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>"
  HULLCAP_GLTF_VALIDATOR_SOURCE="${CMAKE_CURRENT_SOURCE_DIR}/gltf_validator"
  HULLCAP_GLTF_VALIDATOR_DIR="${CMAKE_CURRENT_BINARY_DIR}/gltf_validator"
  HULLCAP_PICTURE_DIR="${CMAKE_CURRENT_BINARY_DIR}/retargeting_pictures")
add_dependencies(avatar_export_test hullcap)
# hullcap batch with the stages chained in memory: the separate commands' files, resume after a kill.
hullcap_add_test(batch_chain_test SOURCES batch_chain_test.cpp command_run.cpp folder_contents.cpp
  DEPS nlohmann_json::nlohmann_json TIMEOUT 300 LABELS distributed)
target_include_directories(batch_chain_test PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(batch_chain_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>")
add_dependencies(batch_chain_test hullcap)
