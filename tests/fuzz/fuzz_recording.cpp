// Fuzz target: raw recordings (capture/recording_reader.h): the index and the frame records of a
// recording of one 4 x 4 BayerRG8 camera. recording.json, rig.json and the camera file's header are
// fixed and valid; the input is
//   u32 little-endian n, then n bytes of index.bin (header and entries), then the camera's records
//   packed: record r's bytes (header and payload, 80 each) go to its slot at 4096 + r * 4096 of the
//   camera file, zero padded except the last, which ends the file where the input ends.
// Contract: Open either succeeds or throws InputError; reading a frame either succeeds or returns
// false with a sentence (a damaged record is a flagged frame); nothing else may escape.
#include "capture/crc32c.h"
#include "capture/recording_format.h"
#include "capture/recording_reader.h"
#include "common/input_error.h"
#include "tests/fuzz/fuzz_support.h"

#include <opencv2/core/mat.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

namespace {

namespace cap = hullcap::capture;

constexpr int kSide = 4;
constexpr std::size_t kPacked = cap::kRecordHeaderBytes + kSide * kSide;  // header and payload of one record

const char kRecordingJson[] = R"({"format":"hullcap-recording/1","fps":30,"state":"complete","rig":"rig.json",
"cameras":[{"name":"cam0","width":4,"height":4,"pixel_format":"BayerRG8","file":"cameras/cam0.raw"}]})";

const char kRigJson[] = R"({"format":"hullcap-rig/1","name":"fuzz",
"capture_volume":{"min":[-1,-1,2],"max":[1,1,4]},
"cameras":[{"name":"cam0","width":4,"height":4,"K":[4,0,2,0,4,2,0,0,1],"dist":[0,0,0,0,0],
"R":[1,0,0,0,1,0,0,0,1],"t":[0,0,0]}]})";

std::string CameraFileHeader() {
  cap::RawFileHeader h{};
  std::memcpy(h.magic, "HCRAW01", 8);
  h.header_bytes = cap::kRawFileHeaderBytes;
  h.payload_bytes = kSide * kSide;
  h.record_bytes = std::uint32_t(cap::RecordBytes(h.payload_bytes));
  h.width = h.height = kSide;
  h.pfnc = cap::PfncCode(cap::PixelFormat::kBayerRG8);
  h.camera_index = 0;
  std::strcpy(h.camera_name, "cam0");
  h.crc = cap::Crc32c(&h, offsetof(cap::RawFileHeader, crc));
  std::string out(cap::kRawFileHeaderBytes, '\0');
  std::memcpy(&out[0], &h, sizeof h);
  return out;
}

const std::string& RecordingDir() {
  static const std::string dir = [] {
    const std::string d = hullcap::fuzz::ScratchDir() + "/recording";
    std::filesystem::create_directories(d + "/cameras");
    hullcap::fuzz::WriteScratchFile("recording/recording.json", kRecordingJson);
    hullcap::fuzz::WriteScratchFile("recording/rig.json", kRigJson);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& dir = RecordingDir();
  std::uint32_t n = 0;
  for (std::size_t i = 0; i < 4 && i < size; ++i) n |= std::uint32_t(data[i]) << (8 * i);
  const std::size_t at = std::min<std::size_t>(4, size);
  const std::size_t index_bytes = std::min<std::size_t>(n, size - at);
  hullcap::fuzz::WriteScratchFile("recording/index.bin", data + at, index_bytes);
  const std::uint8_t* packed = data + at + index_bytes;
  const std::size_t packed_bytes = size - at - index_bytes;
  std::string camera = CameraFileHeader();
  const std::size_t slot = cap::RecordBytes(kSide * kSide);
  for (std::size_t r = 0; r * kPacked < packed_bytes; ++r) {
    const std::size_t len = std::min(kPacked, packed_bytes - r * kPacked);
    camera.resize(cap::kRawFileHeaderBytes + r * slot, '\0');
    camera.append(reinterpret_cast<const char*>(packed + r * kPacked), len);
  }
  hullcap::fuzz::WriteScratchFile("recording/cameras/cam0.raw", camera);

  try {
    const cap::Recording rec = cap::Recording::Open(dir);
    rec.Check();
    cv::Mat bgr;
    std::string error;
    for (int f = 0; f < rec.FramesetCount(); ++f) rec.ReadBgr(f, 0, &bgr, &error);
  } catch (const hullcap::InputError&) {
  }
  return 0;
}
