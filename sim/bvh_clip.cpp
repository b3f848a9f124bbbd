#include "sim/bvh_clip.h"

#include "common/input_error.h"

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace hullcap::sim {

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

struct Token {
  std::string text;
  int line = 0;
};

// Whitespace-separated tokens with their line numbers ("{" and "}" are tokens even when glued to a word).
class Tokens {
 public:
  Tokens(const std::string& text, std::string source) : source_(std::move(source)) {
    int line = 1;
    std::string cur;
    int cur_line = 1;
    auto flush = [&] {
      if (!cur.empty()) tokens_.push_back({cur, cur_line});
      cur.clear();
    };
    for (char ch : text) {
      if (ch == '\n' || ch == ' ' || ch == '\t' || ch == '\r' || ch == '\f' || ch == '\v') {
        flush();
        if (ch == '\n') ++line;
      } else if (ch == '{' || ch == '}') {
        flush();
        tokens_.push_back({std::string(1, ch), line});
      } else {
        if (cur.empty()) cur_line = line;
        cur += ch;
      }
    }
    flush();
    last_line_ = line;
  }
  bool AtEnd() const { return pos_ >= tokens_.size(); }
  const Token& Peek() const { return tokens_[pos_]; }
  std::size_t Position() const { return pos_; }
  const Token& Next(const char* what) {
    if (AtEnd()) Fail(last_line_, std::string("unexpected end of file, expected ") + what);
    return tokens_[pos_++];
  }
  void Expect(const std::string& word) {
    const Token& t = Next(("'" + word + "'").c_str());
    if (t.text != word) Fail(t.line, "expected '" + word + "', found '" + t.text + "'");
  }
  double Number(const char* what) {
    const Token& t = Next(what);
    return ParseNumber(t, what);
  }
  double ParseNumber(const Token& t, const char* what) const {
    errno = 0;
    char* end = nullptr;
    const double v = std::strtod(t.text.c_str(), &end);
    if (end != t.text.c_str() + t.text.size() || errno == ERANGE || !std::isfinite(v))
      Fail(t.line, std::string("'") + t.text + "' is not a number (" + what + ")");
    return v;
  }
  [[noreturn]] void Fail(int line, const std::string& message) const {
    throw InputError("BVH file '" + source_ + "', line " + std::to_string(line) + ": " + message);
  }
  const std::vector<Token>& All() const { return tokens_; }
  int LastLine() const { return last_line_; }

 private:
  std::string source_;
  std::vector<Token> tokens_;
  std::size_t pos_ = 0;
  int last_line_ = 1;
};

bool ParseChannel(const std::string& s, BvhChannel* c) {
  for (BvhChannel k : {BvhChannel::kXposition, BvhChannel::kYposition, BvhChannel::kZposition, BvhChannel::kXrotation,
                       BvhChannel::kYrotation, BvhChannel::kZrotation}) {
    // Channel names are case-insensitive in some exporters ("XPOSITION").
    const std::string n = BvhChannelName(k);
    if (s.size() == n.size()) {
      bool same = true;
      for (std::size_t i = 0; i < s.size(); ++i)
        if (std::tolower(static_cast<unsigned char>(s[i])) != std::tolower(static_cast<unsigned char>(n[i])))
          same = false;
      if (same) {
        *c = k;
        return true;
      }
    }
  }
  return false;
}

// JOINT/ROOT body after its name: { OFFSET x y z CHANNELS n ... children }
void ParseJoint(Tokens& tk, BvhClip& clip, const std::string& name, int parent, int name_line) {
  for (const BvhJoint& j : clip.joints)
    if (j.name == name) tk.Fail(name_line, "joint name '" + name + "' appears twice");
  const int index = int(clip.joints.size());
  clip.joints.push_back({});
  clip.joints[index].name = name;
  clip.joints[index].parent = parent;
  tk.Expect("{");
  tk.Expect("OFFSET");
  Eigen::Vector3d offset;
  for (int a = 0; a < 3; ++a) offset[a] = tk.Number("joint offset");
  clip.joints[index].offset = offset;
  const Token& ch = tk.Next("'CHANNELS'");
  if (ch.text != "CHANNELS") tk.Fail(ch.line, "expected 'CHANNELS' for joint '" + name + "', found '" + ch.text + "'");
  const Token& count_token = tk.Next("a channel count");
  const double count = tk.ParseNumber(count_token, "channel count");
  if (count != 3 && count != 6)
    tk.Fail(count_token.line, "joint '" + name + "' has " + count_token.text + " channels; a joint has 3 or 6");
  std::vector<BvhChannel> channels;
  for (int i = 0; i < int(count); ++i) {
    const Token& t = tk.Next("a channel name");
    BvhChannel c;
    if (!ParseChannel(t.text, &c))
      tk.Fail(t.line, "joint '" + name + "' declares " + count_token.text + " channels but channel " +
                          std::to_string(i + 1) + " is '" + t.text + "' (expected Xposition .. Zrotation)");
    for (BvhChannel d : channels)
      if (d == c) tk.Fail(t.line, "joint '" + name + "' lists channel " + t.text + " twice");
    channels.push_back(c);
  }
  clip.joints[index].channels = channels;
  clip.joints[index].first_channel = clip.channel_count;
  clip.channel_count += int(channels.size());
  for (;;) {
    const Token& t = tk.Next("'JOINT', 'End Site' or '}'");
    if (t.text == "}") return;
    if (t.text == "JOINT") {
      const Token& n = tk.Next("a joint name");
      ParseJoint(tk, clip, n.text, index, n.line);
    } else if (t.text == "End") {
      tk.Expect("Site");
      tk.Expect("{");
      tk.Expect("OFFSET");
      Eigen::Vector3d e;
      for (int a = 0; a < 3; ++a) e[a] = tk.Number("end site offset");
      tk.Expect("}");
      if (clip.joints[index].has_end_site) tk.Fail(t.line, "joint '" + name + "' has two End Sites");
      clip.joints[index].has_end_site = true;
      clip.joints[index].end_site = e;
    } else {
      tk.Fail(t.line, "expected 'JOINT', 'End Site' or '}' in joint '" + name + "', found '" + t.text + "'");
    }
  }
}

Eigen::Quaterniond AxisRotation(BvhChannel c, double degrees) {
  const Eigen::Vector3d axis = c == BvhChannel::kXrotation   ? Eigen::Vector3d::UnitX()
                               : c == BvhChannel::kYrotation ? Eigen::Vector3d::UnitY()
                                                             : Eigen::Vector3d::UnitZ();
  return Eigen::Quaterniond(Eigen::AngleAxisd(degrees * kDeg, axis));
}

}  // namespace

const char* BvhChannelName(BvhChannel c) {
  switch (c) {
    case BvhChannel::kXposition:
      return "Xposition";
    case BvhChannel::kYposition:
      return "Yposition";
    case BvhChannel::kZposition:
      return "Zposition";
    case BvhChannel::kXrotation:
      return "Xrotation";
    case BvhChannel::kYrotation:
      return "Yrotation";
    case BvhChannel::kZrotation:
      return "Zrotation";
  }
  return "?";
}

int BvhClip::JointIndex(const std::string& name) const {
  for (int i = 0; i < int(joints.size()); ++i)
    if (joints[i].name == name) return i;
  return -1;
}

BvhClip ParseBvh(const std::string& text, const std::string& source) {
  Tokens tk(text, source);
  BvhClip clip;
  clip.source = source;
  tk.Expect("HIERARCHY");
  const Token& root = tk.Next("'ROOT'");
  if (root.text != "ROOT") tk.Fail(root.line, "expected 'ROOT', found '" + root.text + "'");
  const Token& name = tk.Next("the root joint's name");
  ParseJoint(tk, clip, name.text, -1, name.line);
  const Token& motion = tk.Next("'MOTION'");
  if (motion.text != "MOTION")
    tk.Fail(motion.line, motion.text == "ROOT" ? "a second ROOT: only one skeleton per file is supported"
                                               : "expected 'MOTION', found '" + motion.text + "'");
  // "Frames: N" (also "Frames : N") and "Frame Time: t".
  const Token& frames = tk.Next("'Frames:'");
  if (frames.text != "Frames:") {
    if (frames.text != "Frames") tk.Fail(frames.line, "expected 'Frames:', found '" + frames.text + "'");
    tk.Expect(":");
  }
  const Token& count = tk.Next("the frame count");
  const double n = tk.ParseNumber(count, "frame count");
  if (n < 1 || n != std::floor(n) || n > 1e8)
    tk.Fail(count.line, "the frame count must be a positive integer, found '" + count.text + "'");
  clip.frame_count = int(n);
  tk.Expect("Frame");
  const Token& time = tk.Next("'Time:'");
  if (time.text != "Time:") {
    if (time.text != "Time") tk.Fail(time.line, "expected 'Time:', found '" + time.text + "'");
    tk.Expect(":");
  }
  const Token& ft = tk.Next("the frame time");
  clip.frame_time = tk.ParseNumber(ft, "frame time");
  if (!(clip.frame_time > 0)) tk.Fail(ft.line, "the frame time must be positive, found '" + ft.text + "'");

  // Frame values: one frame per line, exactly channel_count numbers each.
  const std::vector<Token>& all = tk.All();
  std::size_t i = tk.Position();
  clip.values.resize(std::size_t(clip.frame_count) * clip.channel_count);
  for (int f = 0; f < clip.frame_count; ++f) {
    if (i >= all.size())
      tk.Fail(tk.LastLine(), "truncated motion data: " + std::to_string(clip.frame_count) + " frames declared, " +
                                 std::to_string(f) + " present");
    const int line = all[i].line;
    int k = 0;
    for (; i < all.size() && all[i].line == line; ++i, ++k) {
      if (k >= clip.channel_count)
        tk.Fail(line, "frame " + std::to_string(f) + " has more than " + std::to_string(clip.channel_count) +
                          " values (the hierarchy declares " + std::to_string(clip.channel_count) + " channels)");
      clip.values[std::size_t(f) * clip.channel_count + k] = tk.ParseNumber(all[i], "frame value");
    }
    if (k != clip.channel_count)
      tk.Fail(line, "frame " + std::to_string(f) + " has " + std::to_string(k) + " values, the hierarchy declares " +
                        std::to_string(clip.channel_count) + " channels" +
                        (i >= all.size() ? " (truncated motion data)" : ""));
  }
  if (i < all.size())
    tk.Fail(all[i].line, "more motion data than the " + std::to_string(clip.frame_count) + " frames declared");
  return clip;
}

BvhClip LoadBvh(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("cannot open BVH file '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError("cannot read BVH file '" + path + "'");
  return ParseBvh(ss.str(), path);
}

std::vector<BvhJointPlacement> BvhForwardKinematics(const BvhClip& clip, int frame) {
  if (frame < -1 || frame >= clip.frame_count)
    throw InputError("BVH file '" + clip.source + "': frame " + std::to_string(frame) + " is outside 0.." +
                     std::to_string(clip.frame_count - 1));
  std::vector<BvhJointPlacement> out(clip.joints.size());
  const double* v = frame >= 0 ? clip.values.data() + std::size_t(frame) * clip.channel_count : nullptr;
  for (std::size_t j = 0; j < clip.joints.size(); ++j) {
    const BvhJoint& joint = clip.joints[j];
    Eigen::Vector3d t = joint.offset;
    Eigen::Quaterniond r = Eigen::Quaterniond::Identity();
    if (v) {
      for (std::size_t c = 0; c < joint.channels.size(); ++c) {
        const double x = v[joint.first_channel + c];
        switch (joint.channels[c]) {
          case BvhChannel::kXposition:
            t.x() = x;
            break;
          case BvhChannel::kYposition:
            t.y() = x;
            break;
          case BvhChannel::kZposition:
            t.z() = x;
            break;
          default:
            r = r * AxisRotation(joint.channels[c], x);
            break;
        }
      }
    }
    if (joint.parent < 0) {
      out[j].position = t;
      out[j].world_from_joint = r.normalized();
    } else {
      const BvhJointPlacement& p = out[joint.parent];
      out[j].position = p.position + p.world_from_joint * t;
      out[j].world_from_joint = (p.world_from_joint * r).normalized();
    }
  }
  return out;
}

}  // namespace hullcap::sim
