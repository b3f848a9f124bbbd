// Fuzz target: skeleton stream datagrams (studio_app/stream/skeleton_stream_format.h), every
// datagram through the header decoder and the decoder of both message types, as a client does.
// Contract: a datagram decodes or is refused with InputError; nothing else may escape.
#include "studio_app/stream/skeleton_stream_format.h"

#include "common/input_error.h"

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hullcap::stream;
  try {
    DecodeMessageHeader(data, size);
  } catch (const hullcap::InputError&) {
  }
  try {
    const SkeletonDescription d = DecodeSkeletonDescription(data, size);
    EncodeSkeletonDescription(d, 0);  // what decodes must encode again
  } catch (const hullcap::InputError&) {
  }
  try {
    DecodeSkeletonFrame(data, size);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
