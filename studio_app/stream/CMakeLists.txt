# The skeleton stream (docs/streaming.md): "hullcap-skeleton-stream/1" datagrams, their encoder and
# decoder, the export rig as streamed, the non-blocking UDP sender and a receiver (plain POSIX
# sockets), and the same skeleton as OSC bundles (liblo).
hullcap_add_module(NAME stream
  SOURCES skeleton_stream_format.cpp skeleton_stream_rig.cpp skeleton_stream_sender.cpp skeleton_stream_receiver.cpp
          osc_skeleton_sender.cpp
  PUBLIC_DEPS hullcap_export hullcap_icp hullcap_common Eigen3::Eigen
  PRIVATE_DEPS PkgConfig::LIBLO)
