# common/: project-wide utilities every module uses (docs/architecture.md): operator-facing errors,
# atomic and checked file writes, free space, contained paths, guarded image reads, PNG and JPEG codecs, JSON integers.
hullcap_add_module(NAME common
  SOURCES atomic_file.cpp contained_path.cpp path_within.cpp disk_full_error.cpp fingerprint.cpp free_space.cpp grey_png_encode.cpp heap_reuse.cpp image_codec.cpp image_file.cpp png_fast_decode.cpp
  PUBLIC_DEPS opencv_core
  PRIVATE_DEPS PNG::PNG JPEG::JPEG PkgConfig::LIBDEFLATE ZLIB::ZLIB)
