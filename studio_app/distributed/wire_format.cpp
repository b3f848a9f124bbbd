#include "studio_app/distributed/wire_format.h"

#include <cstdint>
#include <cstring>
#include <stdexcept>

namespace hullcap::distributed {

namespace {
class Writer {
 public:
  void U32(std::uint32_t v) {
    for (int i = 0; i < 4; ++i) out_.push_back(char((v >> (8 * i)) & 0xFF));
  }
  void I32(int v) { U32(static_cast<std::uint32_t>(v)); }
  void F64(double v) {
    std::uint64_t bits;
    std::memcpy(&bits, &v, 8);
    U32(std::uint32_t(bits));
    U32(std::uint32_t(bits >> 32));
  }
  void Str(const std::string& s) {
    U32(std::uint32_t(s.size()));
    out_ += s;
  }
  std::string Take() { return std::move(out_); }

 private:
  std::string out_;
};

class Reader {
 public:
  explicit Reader(const std::string& in) : in_(in) {}
  std::uint32_t U32() {
    Need(4);
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v |= std::uint32_t(static_cast<unsigned char>(in_[pos_ + i])) << (8 * i);
    pos_ += 4;
    return v;
  }
  int I32() { return static_cast<int>(U32()); }
  double F64() {
    const std::uint64_t lo = U32(), hi = U32();
    const std::uint64_t bits = lo | (hi << 32);
    double v;
    std::memcpy(&v, &bits, 8);
    return v;
  }
  std::string Str() {
    const std::uint32_t n = U32();
    Need(n);
    std::string s = in_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  bool AtEnd() const { return pos_ == in_.size(); }
  void NeedItems(std::uint32_t n, std::size_t min_bytes_each) const { Need(std::size_t(n) * min_bytes_each); }

 private:
  void Need(std::size_t n) const {
    if (in_.size() - pos_ < n) throw std::runtime_error("a message between ranks is cut short");
  }
  const std::string& in_;
  std::size_t pos_ = 0;
};
}  // namespace

std::string EncodeUnitRecords(const std::vector<UnitRecord>& records) {
  Writer w;
  w.U32(std::uint32_t(records.size()));
  for (const auto& [unit, r] : records) {
    w.I32(unit);
    w.I32(r.frame);
    w.I32(static_cast<int>(r.status));
    w.U32(r.computed ? 1 : 0);
    w.Str(r.record_json);
    w.Str(r.message);
  }
  return w.Take();
}

std::vector<UnitRecord> DecodeUnitRecords(const std::string& bytes) {
  Reader r(bytes);
  const std::uint32_t n = r.U32();
  r.NeedItems(n, 24);
  std::vector<UnitRecord> out;
  out.reserve(n);
  for (std::uint32_t i = 0; i < n; ++i) {
    UnitRecord u;
    u.first = r.I32();
    u.second.frame = r.I32();
    const int status = r.I32();
    if (status < 0 || status > static_cast<int>(FrameStatus::kMissing))
      throw std::runtime_error("a message between ranks has an unknown frame status");
    u.second.status = static_cast<FrameStatus>(status);
    u.second.computed = r.U32() != 0;
    u.second.record_json = r.Str();
    u.second.message = r.Str();
    out.push_back(std::move(u));
  }
  if (!r.AtEnd()) throw std::runtime_error("a message between ranks has trailing bytes");
  return out;
}

std::string EncodeRankStats(const RankStats& s) {
  Writer w;
  w.I32(s.rank);
  w.Str(s.host);
  w.I32(s.threads);
  w.I32(s.frames_computed);
  w.I32(s.frames_checked);
  w.I32(s.chunks);
  w.F64(s.compute_seconds);
  w.F64(s.check_seconds);
  w.F64(s.record_seconds);
  w.F64(s.wait_seconds);
  w.F64(s.wall_seconds);
  return w.Take();
}

RankStats DecodeRankStats(const std::string& bytes) {
  Reader r(bytes);
  RankStats s;
  s.rank = r.I32();
  s.host = r.Str();
  s.threads = r.I32();
  s.frames_computed = r.I32();
  s.frames_checked = r.I32();
  s.chunks = r.I32();
  s.compute_seconds = r.F64();
  s.check_seconds = r.F64();
  s.record_seconds = r.F64();
  s.wait_seconds = r.F64();
  s.wall_seconds = r.F64();
  if (!r.AtEnd()) throw std::runtime_error("a message between ranks has trailing bytes");
  return s;
}

std::string EncodeInts(const std::vector<int>& values) {
  Writer w;
  w.U32(std::uint32_t(values.size()));
  for (int v : values) w.I32(v);
  return w.Take();
}

std::vector<int> DecodeInts(const std::string& bytes) {
  Reader r(bytes);
  const std::uint32_t n = r.U32();
  r.NeedItems(n, 4);
  std::vector<int> out(n);
  for (auto& v : out) v = r.I32();
  if (!r.AtEnd()) throw std::runtime_error("a message between ranks has trailing bytes");
  return out;
}

}  // namespace hullcap::distributed
