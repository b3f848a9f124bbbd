hullcap_add_test(common_test
  SOURCES contained_path_test.cpp path_within_test.cpp fingerprint_test.cpp free_space_test.cpp json_integer_test.cpp png_fast_decode_test.cpp grey_png_encode_test.cpp image_codec_test.cpp
  DEPS hullcap_session nlohmann_json::nlohmann_json opencv_imgcodecs)
