# Chroma keying of the blue-screen studio (docs/keying.md): library hullcap_keying.
hullcap_add_module(NAME keying
  SOURCES keyer_options.cpp clean_plate_stats.cpp chroma_key.cpp keyer_model.cpp mask_cleanup.cpp key_frame.cpp
          mask_metrics.cpp auto_tune.cpp keying_report.cpp key_preview.cpp key_session.cpp key_stage.cpp camera_model_wire.cpp
  PUBLIC_DEPS hullcap_session opencv_core
  PRIVATE_DEPS TBB::tbb opencv_imgproc nlohmann_json::nlohmann_json)
