// CRC-32C (Castagnoli), the checksum of every record and index entry of a recording.
// Uses the SSE4.2 crc32 instruction when the CPU has it (about 10x faster than the table),
// so checksumming 150 MB/s of sensor data costs a few percent of one core.
#pragma once

#include <cstddef>
#include <cstdint>

namespace hullcap::capture {

// CRC of `size` bytes continuing from `crc` (0 for a fresh checksum). Crc32c("123456789") = 0xE3069283.
std::uint32_t Crc32c(const void* data, std::size_t size, std::uint32_t crc = 0);
// The portable table implementation (the reference the fast path is tested against).
std::uint32_t Crc32cPortable(const void* data, std::size_t size, std::uint32_t crc = 0);
bool Crc32cIsHardwareAccelerated();

}  // namespace hullcap::capture
