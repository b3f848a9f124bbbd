# The skeleton stream (docs/streaming.md): its byte layout, the streamed rig and the UDP sender.
hullcap_add_test(skeleton_stream_format_test SOURCES skeleton_stream_format_test.cpp DEPS hullcap_stream)
hullcap_add_test(skeleton_stream_sender_test SOURCES skeleton_stream_sender_test.cpp
  DEPS hullcap_stream hullcap_test_support)
