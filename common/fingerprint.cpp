#include "common/fingerprint.h"

#include <sys/stat.h>

#include <cstdio>
#include <cstring>
#include <fstream>
#include <vector>

namespace hullcap {

namespace {
constexpr std::uint64_t kMul = 0x9E3779B97F4A7C15ull;

std::uint64_t Mix64(std::uint64_t x) {  // the splitmix64 finaliser
  x ^= x >> 30;
  x *= 0xBF58476D1CE4E5B9ull;
  x ^= x >> 27;
  x *= 0x94D049BB133111EBull;
  x ^= x >> 31;
  return x;
}

// Streaming form of HashBytes: whole 8-byte words are mixed as they arrive, the tail at the end.
class Hasher {
 public:
  explicit Hasher(std::uint64_t seed) : h_(Mix64(seed ^ kMul)) {}
  void Update(const unsigned char* p, std::size_t n) {
    total_ += n;
    while (n > 0 && pending_ > 0 && pending_ < 8) {
      buf_[pending_++] = *p++;
      --n;
      if (pending_ == 8) {
        Word(buf_);
        pending_ = 0;
      }
    }
    for (; n >= 8; p += 8, n -= 8) Word(p);
    for (; n > 0; --n) buf_[pending_++] = *p++;
  }
  std::uint64_t Final() {
    std::uint64_t tail = 0;
    std::memcpy(&tail, buf_, pending_);
    h_ = Mix64(h_ ^ tail ^ (std::uint64_t(pending_) << 56));
    return Mix64(h_ ^ total_);
  }

 private:
  void Word(const unsigned char* p) {
    std::uint64_t w;
    std::memcpy(&w, p, 8);
    h_ = (h_ ^ Mix64(w)) * kMul;
    h_ ^= h_ >> 32;
  }
  std::uint64_t h_;
  std::uint64_t total_ = 0;
  unsigned char buf_[8] = {};
  std::size_t pending_ = 0;
};
}  // namespace

std::uint64_t HashBytes(const void* data, std::size_t size, std::uint64_t seed) {
  Hasher h(seed);
  h.Update(static_cast<const unsigned char*>(data), size);
  return h.Final();
}

std::string HexDigest(std::uint64_t hash) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(hash));
  return buf;
}

FileDigest DigestFile(const std::string& path) {
  FileDigest d;
  std::ifstream in(path, std::ios::binary);
  if (!in) return d;
  Hasher h(0);
  std::vector<char> buf(1 << 16);
  while (in) {
    in.read(buf.data(), std::streamsize(buf.size()));
    const std::streamsize got = in.gcount();
    if (got <= 0) break;
    h.Update(reinterpret_cast<const unsigned char*>(buf.data()), std::size_t(got));
    d.size += std::uint64_t(got);
  }
  if (in.bad()) return d;
  d.exists = true;
  d.hash = h.Final();
  return d;
}

Fingerprint::Fingerprint(std::string base_dir) : base_dir_(std::move(base_dir)), state_(Mix64(kMul)) {
  while (base_dir_.size() > 1 && base_dir_.back() == '/') base_dir_.pop_back();
}

void Fingerprint::Mix(const std::string& bytes) {
  // Length-prefixed, so ("ab","c") and ("a","bc") differ.
  state_ = HashBytes(bytes.data(), bytes.size(), state_ ^ Mix64(bytes.size()));
}

std::string Fingerprint::Relative(const std::string& path) const {
  if (!base_dir_.empty() && path.size() > base_dir_.size() && path.compare(0, base_dir_.size(), base_dir_) == 0 &&
      path[base_dir_.size()] == '/')
    return path.substr(base_dir_.size() + 1);
  return path;
}

Fingerprint& Fingerprint::Add(const std::string& name, const std::string& value) {
  Mix("v");
  Mix(name);
  Mix(value);
  return *this;
}

Fingerprint& Fingerprint::Add(const std::string& name, long long value) { return Add(name, std::to_string(value)); }

Fingerprint& Fingerprint::AddFile(const std::string& path) {
  Mix("f");
  Mix(Relative(path));
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    Mix("missing");
  } else {
    Mix(std::to_string(static_cast<long long>(st.st_size)) + ":" + std::to_string(static_cast<long long>(st.st_mtim.tv_sec)) +
        "." + std::to_string(static_cast<long long>(st.st_mtim.tv_nsec)));
  }
  return *this;
}

Fingerprint& Fingerprint::AddFileContents(const std::string& path) {
  Mix("c");
  Mix(Relative(path));
  const FileDigest d = DigestFile(path);
  Mix(d.exists ? std::to_string(d.size) + ":" + HexDigest(d.hash) : std::string("missing"));
  return *this;
}

std::string Fingerprint::Digest() const { return HexDigest(Mix64(state_)); }

}  // namespace hullcap
