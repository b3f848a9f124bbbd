// What a frame's result depends on, boiled down to 16 hex digits, and content digests of files.
// A stage builds a Fingerprint per frame from its options and its input files; the frame ledger
// (frame_ledger.h) stores it with the frame's outputs, and a later run recomputes the frame when the
// fingerprint differs (options changed, an input was rewritten, appeared or vanished).
//
// Input files enter by size and modification time (cheap: no file is read), or by content
// (AddFileContents: robust to copies that do not keep modification times, but reads the file).
// Paths enter relative to the base folder, so nodes that mount the shared session folder at
// different paths agree. The hash is a fixed 64-bit function (the same on every little-endian node),
// not a cryptographic one: it detects changes, not tampering.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace hullcap {

// 64-bit hash of bytes (deterministic across runs and machines of the same byte order).
std::uint64_t HashBytes(const void* data, std::size_t size, std::uint64_t seed = 0);
std::string HexDigest(std::uint64_t hash);  // 16 lower-case hex digits

struct FileDigest {
  bool exists = false;
  std::uint64_t size = 0;  // bytes
  std::uint64_t hash = 0;  // HashBytes of the whole content
};
// Reads the whole file; exists = false when it cannot be opened.
FileDigest DigestFile(const std::string& path);

class Fingerprint {
 public:
  explicit Fingerprint(std::string base_dir = "");
  // A named value: options text, a model's version, a frame range, ...
  Fingerprint& Add(const std::string& name, const std::string& value);
  Fingerprint& Add(const std::string& name, long long value);
  // An input file by (relative) path, size and modification time (ns); a missing file enters as
  // "missing", so its later appearance changes the fingerprint.
  Fingerprint& AddFile(const std::string& path);
  // An input file by content.
  Fingerprint& AddFileContents(const std::string& path);
  std::string Digest() const;  // 16 hex digits

 private:
  void Mix(const std::string& bytes);
  std::string Relative(const std::string& path) const;
  std::string base_dir_;
  std::uint64_t state_;
};

}  // namespace hullcap
