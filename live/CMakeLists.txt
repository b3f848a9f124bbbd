# live/: the live studio's pipeline (docs/live.md): framesets in memory through the key, carve and
# track stages, pipelined across frames. Uses the stage modules; studio_app wires it to a source.
file(GLOB HULLCAP_LIVE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
hullcap_add_module(NAME live
  SOURCES ${HULLCAP_LIVE_SOURCES}
  PUBLIC_DEPS hullcap_keying hullcap_carve hullcap_icp hullcap_session Threads::Threads
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
