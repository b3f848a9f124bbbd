// On-disk layout of a raw recording ("hullcap-recording/1", docs/formats.md "Recordings"):
//
//   <rec>/recording.json         cameras, formats, frame rate, state; written first
//   <rec>/rig.json, capture_profile.json
//   <rec>/cameras/<camera>.raw   append-only: a 4096-byte file header, then fixed-size records
//   <rec>/index.bin              append-only: a 64-byte header, then one entry per frameset,
//                                appended after all of that frameset's records were written
//   <rec>/stats.json             capture statistics, written when recording stops
//
// A record is a 64-byte RecordHeader followed by the sensor data, padded to `record_bytes` (a
// multiple of 4096), so record r of a camera starts at 4096 + r * record_bytes. Every header,
// payload and index entry carries a CRC-32C. Integers are little-endian.
//
// Crash safety: a frameset exists once its index entry is complete and its CRC matches. A killed
// recorder leaves at most a partial record beyond the last indexed one and a partial index entry;
// readers ignore both.
#pragma once

#include "capture/frameset_assembler.h"
#include "capture/pixel_format.h"

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::capture {

constexpr std::size_t kRawFileHeaderBytes = 4096;
constexpr std::size_t kRecordHeaderBytes = 64;
constexpr std::size_t kIndexHeaderBytes = 64;
constexpr std::uint32_t kNoRecord = 0xFFFFFFFFu;

#pragma pack(push, 1)
struct RawFileHeader {         // first bytes of cameras/<camera>.raw (the rest of 4096 is zero)
  char magic[8];               // "HCRAW01\0"
  std::uint32_t header_bytes;  // 4096
  std::uint32_t record_bytes;  // fixed size of every record, a multiple of 4096
  std::uint32_t payload_bytes;  // width * height * bytes per pixel
  std::uint32_t width;
  std::uint32_t height;
  std::uint32_t pfnc;          // GenICam PFNC pixel format code
  std::uint32_t camera_index;  // position in recording.json "cameras"
  char camera_name[64];        // NUL-terminated
  std::uint32_t crc;           // CRC-32C of the bytes before it
};

struct RecordHeader {
  std::uint32_t magic;            // kRecordMagic
  std::uint32_t version;          // 1
  std::int64_t seq;               // frameset sequence number
  std::uint64_t camera_timestamp_ns;  // the camera's timestamp
  std::uint64_t system_timestamp_ns;  // host time of arrival
  std::uint64_t frame_id;         // the camera's frame id
  std::uint32_t payload_bytes;
  std::uint32_t pfnc;
  std::uint32_t width;
  std::uint32_t height;
  std::uint32_t payload_crc;      // CRC-32C of the payload
  std::uint32_t header_crc;       // CRC-32C of the 60 bytes before it
};

struct IndexHeader {
  char magic[8];                // "HCIDX01\0"
  std::uint32_t header_bytes;   // 64
  std::uint32_t entry_bytes;    // IndexEntryBytes(camera_count)
  std::uint32_t camera_count;
  std::uint8_t reserved[40];
  std::uint32_t crc;            // CRC-32C of the 60 bytes before it
};

struct IndexEntryHead {
  std::uint32_t magic;          // kIndexMagic
  std::uint32_t camera_count;
  std::int64_t seq;
  std::uint64_t timestamp_ns;   // frameset time
  std::uint64_t spread_ns;      // timestamp spread of its frames
};
struct IndexEntrySlot {
  std::uint32_t record;         // record number in the camera's file, kNoRecord when none
  std::uint8_t state;           // SlotState
  std::uint8_t reserved[3];
};
struct IndexEntryTail {
  std::uint32_t ordinal;        // 0, 1, 2, ... (position in the index)
  std::uint32_t crc;            // CRC-32C of the whole entry before it
};
#pragma pack(pop)

static_assert(sizeof(RecordHeader) == kRecordHeaderBytes, "record header layout");
static_assert(sizeof(IndexHeader) == kIndexHeaderBytes, "index header layout");
static_assert(sizeof(IndexEntryHead) == 32 && sizeof(IndexEntrySlot) == 8 && sizeof(IndexEntryTail) == 8,
              "index entry layout");

constexpr std::uint32_t kRecordMagic = 0x52464348u;  // "HCFR"
constexpr std::uint32_t kIndexMagic = 0x58494348u;   // "HCIX"

inline std::size_t IndexEntryBytes(int camera_count) {
  return sizeof(IndexEntryHead) + std::size_t(camera_count) * sizeof(IndexEntrySlot) + sizeof(IndexEntryTail);
}
inline std::size_t RecordBytes(std::size_t payload_bytes) {
  return (kRecordHeaderBytes + payload_bytes + 4095) / 4096 * 4096;
}

// One camera of a recording (recording.json "cameras").
struct RecordingCamera {
  std::string name;
  std::string serial;
  int width = 0;
  int height = 0;
  PixelFormat format = PixelFormat::kMono8;
  std::size_t PayloadBytes() const;
};

// One frameset of the index.
struct RecordingFrameset {
  std::int64_t seq = 0;
  std::uint64_t timestamp_ns = 0;
  std::uint64_t spread_ns = 0;
  std::vector<std::uint32_t> record;  // per camera, kNoRecord when none
  std::vector<SlotState> state;       // per camera
  bool Complete() const;
  std::vector<int> MissingCameras() const;
};

}  // namespace hullcap::capture
