# The skeleton stream (docs/streaming.md): "hullcap-skeleton-stream/1" datagrams, their encoder and
# decoder, the export rig as streamed, and the non-blocking UDP sender (plain POSIX sockets).
hullcap_add_module(NAME stream
  SOURCES skeleton_stream_format.cpp skeleton_stream_rig.cpp skeleton_stream_sender.cpp skeleton_stream_receiver.cpp
  PUBLIC_DEPS hullcap_export hullcap_icp hullcap_common Eigen3::Eigen)
