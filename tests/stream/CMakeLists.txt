# The skeleton stream (docs/streaming.md): its byte layout, the streamed rig and the UDP sender.
hullcap_add_test(skeleton_stream_format_test SOURCES skeleton_stream_format_test.cpp DEPS hullcap_stream)
hullcap_add_test(skeleton_stream_sender_test SOURCES skeleton_stream_sender_test.cpp
  DEPS hullcap_stream hullcap_test_support)
hullcap_add_test(osc_skeleton_sender_test SOURCES osc_skeleton_sender_test.cpp
  DEPS hullcap_stream hullcap_test_support PkgConfig::LIBLO)
hullcap_add_test(skeleton_stream_receiver_test SOURCES skeleton_stream_receiver_test.cpp DEPS hullcap_stream)
# hullcap stream to a socket of the test, and to the Blender add-on in a headless Blender (skipped
# when Blender is absent).
hullcap_add_test(stream_cli_test SOURCES stream_cli_test.cpp ../studio_app/command_run.cpp
  DEPS hullcap_stream hullcap_icp hullcap_skeleton hullcap_session hullcap_test_support PkgConfig::LIBLO TIMEOUT 180)
target_compile_definitions(stream_cli_test PRIVATE HULLCAP_EXE="$<TARGET_FILE:hullcap>"
  HULLCAP_LIVE_LINK="${PROJECT_SOURCE_DIR}/python/blender/hullcap_live_link.py")
add_dependencies(stream_cli_test hullcap)
# The Blender add-on's receive path against datagrams that are not valid messages, in a headless
# Blender (skipped when Blender is absent).
add_test(NAME StreamReceiver.BlenderLiveLinkDropsBadDatagrams
  COMMAND sh -c "command -v blender > /dev/null 2>&1 || { echo 'Blender is not installed: skipped'; exit 77; }; \
exec blender -b --factory-startup --python-exit-code 1 --python \"$0\" -- \"$1\" \"$2\""
    ${CMAKE_CURRENT_SOURCE_DIR}/live_link_bad_datagrams.py ${PROJECT_SOURCE_DIR}/python/blender/hullcap_live_link.py
    ${PROJECT_SOURCE_DIR}/tests/python)
set_tests_properties(StreamReceiver.BlenderLiveLinkDropsBadDatagrams PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
  LABELS stream)
