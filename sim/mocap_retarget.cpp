#include "sim/mocap_retarget.h"

#include "common/input_error.h"
#include "sim/joint_limits.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

namespace hullcap::sim {

namespace mocap_maps {
const char* EmbeddedText(const char* name);  // sim/mocap_maps/<name>.json, compiled in (sim/CMakeLists.txt)
}

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
// Source feet within this share of the leg length of their lowest count as on the floor.
constexpr double kContactClearance = 0.03;
using Quat = Eigen::Quaterniond;
using Vec = Eigen::Vector3d;
using S = SimSegment;

S SegmentFromName(const std::string& name, const std::string& where) {
  for (int i = 0; i < kSimSegmentCount; ++i)
    if (name == SegmentName(S(i))) return S(i);
  throw InputError(where + ": '" + name +
                   "' is not a simulator segment (Hips, Spine, Chest, Neck, Head, LeftShoulder, "
                   "LeftArm, LeftForeArm, LeftHand, LeftUpLeg, LeftLeg, LeftFoot and the Right ones)");
}

// The segment whose origin ends a segment's bone; kCount for the head, hands and feet (bone ends at a tip).
S BoneChild(S s) {
  switch (s) {
    case S::kHips:
      return S::kSpine;
    case S::kSpine:
      return S::kChest;
    case S::kChest:
      return S::kNeck;
    case S::kNeck:
      return S::kHead;
    case S::kLeftShoulder:
      return S::kLeftArm;
    case S::kLeftArm:
      return S::kLeftForeArm;
    case S::kLeftForeArm:
      return S::kLeftHand;
    case S::kRightShoulder:
      return S::kRightArm;
    case S::kRightArm:
      return S::kRightForeArm;
    case S::kRightForeArm:
      return S::kRightHand;
    case S::kLeftUpLeg:
      return S::kLeftLeg;
    case S::kLeftLeg:
      return S::kLeftFoot;
    case S::kRightUpLeg:
      return S::kRightLeg;
    case S::kRightLeg:
      return S::kRightFoot;
    default:
      return S::kCount;
  }
}

bool ArmChain(S s) { return (s >= S::kLeftShoulder && s <= S::kRightHand); }
bool IsFoot(S s) { return s == S::kLeftFoot || s == S::kRightFoot; }

// The segment's bone direction at rest, roughly: what a reference frame of the clip should resemble.
Vec CanonicalRestDirection(S s) {
  if (s <= S::kHead) return Vec::UnitZ();
  if (IsFoot(s)) return -Vec::UnitY();
  if (s == S::kLeftShoulder) return Vec::UnitX();
  if (s == S::kRightShoulder) return -Vec::UnitX();
  return -Vec::UnitZ();
}

// The canonical axis used to fix each bone's twist at the reference: the body's forward (-Y) for the
// arms (perpendicular to them hanging, in a T-pose and an A-pose), its left (+X) for everything else.
Vec TwistReferenceAxis(S s) { return ArmChain(s) ? Vec(-Vec::UnitY()) : Vec(Vec::UnitX()); }

// The rotation taking e to d and the part of a perpendicular to e to the part of b perpendicular to d.
Quat TwoVectorRotation(Vec e, const Vec& a, Vec d, const Vec& b) {
  e.normalize();
  d.normalize();
  Vec a1 = a - a.dot(e) * e, b1 = b - b.dot(d) * d;
  if (a1.norm() < 1e-6 || b1.norm() < 1e-6) return Quat::FromTwoVectors(e, d);
  a1.normalize();
  b1.normalize();
  Eigen::Matrix3d from, to;
  from << e, a1, e.cross(a1);
  to << d, b1, d.cross(b1);
  return Quat(Eigen::Matrix3d(to * from.transpose())).normalized();
}

Vec AxisFromName(const std::string& s, const std::string& where) {
  if (s.size() == 2 && (s[0] == '+' || s[0] == '-')) {
    const double sign = s[0] == '+' ? 1.0 : -1.0;
    if (s[1] == 'X' || s[1] == 'x') return sign * Vec::UnitX();
    if (s[1] == 'Y' || s[1] == 'y') return sign * Vec::UnitY();
    if (s[1] == 'Z' || s[1] == 'z') return sign * Vec::UnitZ();
  }
  throw InputError(where + ": up must be \"auto\" or one of +X, -X, +Y, -Y, +Z, -Z, not '" + s + "'");
}

std::string AxisName(const Vec& v) {
  int a = 0;
  for (int i = 1; i < 3; ++i)
    if (std::abs(v[i]) > std::abs(v[a])) a = i;
  return std::string(v[a] >= 0 ? "+" : "-") + char('X' + a);
}

std::string ReadText(const std::string& path, const char* what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(std::string("cannot open ") + what + " '" + path + "'");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

using Placements = std::vector<BvhJointPlacement>;

}  // namespace

// ---- Joint maps ---------------------------------------------------------------------------------

MocapMap ParseMocapMap(const std::string& text, const std::string& source) {
  const std::string where = "joint map '" + source + "'";
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw InputError(where + ": not valid JSON (" + e.what() + ")");
  }
  auto text_field = [&](const char* key, bool required) -> std::string {
    if (!j.contains(key)) {
      if (required) throw InputError(where + ": the field \"" + key + "\" is missing");
      return {};
    }
    if (!j[key].is_string()) throw InputError(where + ": \"" + key + "\" must be a string");
    return j[key].get<std::string>();
  };
  if (!j.is_object()) throw InputError(where + ": the file must hold one JSON object");
  if (text_field("format", true) != "hullcap-mocap-map/1")
    throw InputError(where + ": \"format\" must be \"hullcap-mocap-map/1\"");
  MocapMap m;
  m.name = text_field("name", true);
  m.description = text_field("description", false);
  m.up = j.contains("up") ? text_field("up", false) : "auto";
  if (m.up != "auto") AxisFromName(m.up, where);
  if (!j.contains("joints") || !j["joints"].is_object() || j["joints"].empty())
    throw InputError(where + ": \"joints\" must be an object of BVH joint name -> segment name");
  std::array<std::string, kSimSegmentCount> by_segment;
  for (auto it = j["joints"].begin(); it != j["joints"].end(); ++it) {
    if (!it.value().is_string()) throw InputError(where + ": joints[\"" + it.key() + "\"] must be a segment name");
    const S s = SegmentFromName(it.value().get<std::string>(), where + ", joints[\"" + it.key() + "\"]");
    if (!by_segment[int(s)].empty())
      throw InputError(where + ": segment " + SegmentName(s) + " is mapped twice (from '" + by_segment[int(s)] +
                       "' and '" + it.key() + "')");
    by_segment[int(s)] = it.key();
    m.joints.emplace_back(it.key(), s);
  }
  if (j.contains("bone_ends")) {
    if (!j["bone_ends"].is_object()) throw InputError(where + ": \"bone_ends\" must be an object");
    for (auto it = j["bone_ends"].begin(); it != j["bone_ends"].end(); ++it) {
      const S s = SegmentFromName(it.key(), where + ", bone_ends");
      if (!it.value().is_string() || it.value().get<std::string>().empty())
        throw InputError(where + ": bone_ends[\"" + it.key() +
                         "\"] must be a joint name, \"<joint>:end\" or \"parent\"");
      m.bone_end[int(s)] = it.value().get<std::string>();
    }
  }
  for (S s : RequiredMocapSegments())
    if (by_segment[int(s)].empty())
      throw InputError(where + ": it maps no joint to " + SegmentName(s) + ", which every map needs");
  return m;
}

MocapMap LoadMocapMap(const std::string& path) { return ParseMocapMap(ReadText(path, "joint map"), path); }

std::vector<std::string> BuiltInMocapMapNames() { return {"cmu", "cc", "daz"}; }

const MocapMap& BuiltInMocapMap(const std::string& name) {
  static const std::map<std::string, MocapMap> maps = [] {
    std::map<std::string, MocapMap> m;
    for (const std::string& n : BuiltInMocapMapNames())
      m[n] = ParseMocapMap(mocap_maps::EmbeddedText(n.c_str()), "sim/mocap_maps/" + n + ".json");
    return m;
  }();
  const auto it = maps.find(name);
  if (it == maps.end())
    throw InputError("unknown joint map '" + name + "' (use auto, cmu, cc, daz or a .json map file)");
  return it->second;
}

std::vector<SimSegment> RequiredMocapSegments() {
  return {S::kHips,      S::kLeftUpLeg, S::kLeftLeg,     S::kLeftFoot, S::kRightUpLeg,  S::kRightLeg,
          S::kRightFoot, S::kLeftArm,   S::kLeftForeArm, S::kRightArm, S::kRightForeArm};
}

const MocapMap& ChooseMocapMap(const BvhClip& clip) {
  const MocapMap* best = nullptr;
  double best_share = 0;
  std::string shares;
  for (const std::string& n : BuiltInMocapMapNames()) {
    const MocapMap& m = BuiltInMocapMap(n);
    int present = 0;
    for (const auto& [joint, seg] : m.joints) present += clip.JointIndex(joint) >= 0;
    bool required = true;
    for (S s : RequiredMocapSegments())
      for (const auto& [joint, seg] : m.joints)
        if (seg == s && clip.JointIndex(joint) < 0) required = false;
    const double share = double(present) / double(m.joints.size());
    shares += (shares.empty() ? "" : ", ") + n + ": " + std::to_string(present) + " of " +
              std::to_string(m.joints.size()) + " names";
    if (required && share > best_share) best = &m, best_share = share;
  }
  if (!best)
    throw InputError("BVH file '" + clip.source + "': no built-in joint map fits its joint names (" + shares +
                     "); write a map file (docs/formats.md) and pass it as the map");
  return *best;
}

MocapMap ResolveMocapMap(const BvhClip& clip, const std::string& choice) {
  if (choice == "auto" || choice.empty()) return ChooseMocapMap(clip);
  if (choice.size() > 5 && choice.compare(choice.size() - 5, 5, ".json") == 0) return LoadMocapMap(choice);
  return BuiltInMocapMap(choice);
}

const char* MocapFloorName(MocapFloor f) {
  switch (f) {
    case MocapFloor::kContact:
      return "contact";
    case MocapFloor::kClipLowest:
      return "clip";
    case MocapFloor::kPerFrame:
      return "frame";
  }
  return "?";
}

MocapFloor ParseMocapFloor(const std::string& s) {
  for (MocapFloor f : {MocapFloor::kContact, MocapFloor::kClipLowest, MocapFloor::kPerFrame})
    if (s == MocapFloorName(f)) return f;
  throw InputError("unknown floor placement '" + s + "' (use contact, clip or frame)");
}

std::string RetargetOptions::Check() const {
  if (!(start_seconds >= 0 && std::isfinite(start_seconds))) return "start_seconds must be 0 or more";
  if (!(duration_seconds == -1 || (duration_seconds >= 0 && std::isfinite(duration_seconds))))
    return "duration_seconds must be -1 (to the clip's end) or 0 or more";
  return {};
}

// A twentieth of a frame of slack: frame times are rounded in the files (0.033333 for 1/30 s).
int RetargetedClip::FrameCount(double fps) const { return int(std::floor(duration * fps + 0.05)) + 1; }

// ---- Retargeting --------------------------------------------------------------------------------

RetargetedClip RetargetBvh(const BvhClip& clip, const MocapMap& map, const RetargetOptions& o) {
  if (const std::string e = o.Check(); !e.empty()) throw InputError("retarget options: " + e);
  const std::string where = "BVH file '" + clip.source + "' (joint map '" + map.name + "')";
  std::array<int, kSimSegmentCount> joint;
  joint.fill(-1);
  for (const auto& [name, seg] : map.joints) joint[int(seg)] = clip.JointIndex(name);
  std::string missing;
  for (S s : RequiredMocapSegments())
    if (joint[int(s)] < 0) {
      for (const auto& [name, seg] : map.joints)
        if (seg == s) missing += (missing.empty() ? "'" : ", '") + name + "'";
    }
  if (!missing.empty()) throw InputError(where + ": the file has no joint " + missing);

  RetargetedClip r;
  r.source = clip.source;
  r.map_name = map.name;
  r.options = o;
  r.frame_time = clip.frame_time;
  const double ft = clip.frame_time, clip_end = clip.Duration();
  if (o.start_seconds > clip_end + 1e-9) {
    char buf[160];
    std::snprintf(buf, sizeof buf, ": the start %.3f s is beyond the clip's end (%.3f s)", o.start_seconds, clip_end);
    throw InputError(where + buf);
  }
  const double available = clip_end - o.start_seconds;
  if (o.duration_seconds > available + 0.5 * ft) {
    char buf[200];
    std::snprintf(buf, sizeof buf, ": %.3f s requested from %.3f s, but the clip ends %.3f s after it",
                  o.duration_seconds, o.start_seconds, available);
    throw InputError(where + buf);
  }
  r.duration = o.duration_seconds < 0 ? available : std::min(o.duration_seconds, available);
  r.first_frame = std::min(clip.frame_count - 1, int(std::floor(o.start_seconds / ft + 1e-9)));
  const int last = std::min(clip.frame_count - 1, int(std::ceil((o.start_seconds + r.duration) / ft - 1e-9)));

  std::vector<Placements> fk(clip.frame_count);
  for (int f = 0; f < clip.frame_count; ++f) fk[f] = BvhForwardKinematics(clip, f);
  const Placements zero = BvhForwardKinematics(clip, -1);
  const int lup = joint[int(S::kLeftUpLeg)], rup = joint[int(S::kRightUpLeg)];
  auto pos = [](const Placements& p, int j) { return p[j].position; };
  auto pelvis = [&](const Placements& p) -> Vec { return 0.5 * (pos(p, lup) + pos(p, rup)); };
  auto shoulders = [&](const Placements& p) -> Vec {
    return 0.5 * (pos(p, joint[int(S::kLeftArm)]) + pos(p, joint[int(S::kRightArm)]));
  };

  // The clip's up axis: the mean direction from the pelvis to the shoulders, snapped to an axis.
  Vec up;
  if (map.up != "auto") {
    up = AxisFromName(map.up, "joint map '" + map.name + "'");
  } else {
    Vec sum = Vec::Zero();
    for (const Placements& p : fk) {
      const Vec d = shoulders(p) - pelvis(p);
      if (d.norm() > 0) sum += d.normalized();
    }
    up = AxisFromName(AxisName(sum), where);
  }
  r.up_axis = AxisName(up);

  // Canonical axes at a pose: Z = up, X = the body's left (right hip to left hip, levelled).
  auto canonical_from_source = [&](const Vec& lateral) -> Eigen::Matrix3d {
    Vec l = lateral - lateral.dot(up) * up;
    if (l.norm() < 1e-9) throw InputError(where + ": the hip joints are one above the other; no left-right axis");
    l.normalize();
    Eigen::Matrix3d t;
    t.row(0) = l.transpose();
    t.row(1) = up.cross(l).transpose();
    t.row(2) = up.transpose();
    return t;
  };
  auto lateral = [&](const Placements& p) -> Vec { return pos(p, lup) - pos(p, rup); };
  // The simulator's world: the canonical axes of the body's mean heading over the first second used.
  Vec heading = Vec::Zero();
  for (int f = r.first_frame; f <= last && (f - r.first_frame) * ft <= 1.0; ++f) {
    Vec l = lateral(fk[f]);
    l -= l.dot(up) * up;
    if (l.norm() > 0) heading += l.normalized();
  }
  const Quat world_from_source(canonical_from_source(heading));
  r.world_from_source = world_from_source;

  // Is the zero pose a standing posture (legs down, trunk up)? Then it is every bone's reference.
  bool standing = (shoulders(zero) - pelvis(zero)).normalized().dot(up) > 0.8;
  for (S s : {S::kLeftUpLeg, S::kLeftLeg, S::kRightUpLeg, S::kRightLeg}) {
    const Vec d = pos(zero, joint[int(BoneChild(s))]) - pos(zero, joint[int(s)]);
    standing = standing && d.norm() > 0 && d.normalized().dot(up) < -0.8;
  }
  r.rest_is_zero_pose = standing;

  // Leg length from the skeleton (distances do not depend on the pose).
  auto dist = [&](S a, S b) { return (pos(zero, joint[int(b)]) - pos(zero, joint[int(a)])).norm(); };
  r.leg_length = 0.5 * (dist(S::kLeftUpLeg, S::kLeftLeg) + dist(S::kLeftLeg, S::kLeftFoot) +
                        dist(S::kRightUpLeg, S::kRightLeg) + dist(S::kRightLeg, S::kRightFoot));
  if (!(r.leg_length > 0)) throw InputError(where + ": the legs have zero length");

  // Bone ends in the source.
  enum class EndKind { kJoint, kEndSite, kParent };
  std::array<EndKind, kSimSegmentCount> end_kind;
  std::array<int, kSimSegmentCount> end_joint;
  end_kind.fill(EndKind::kParent);
  end_joint.fill(-1);
  for (int s = 1; s < kSimSegmentCount; ++s) {
    r.mapped[s] = joint[s] >= 0;
    if (!r.mapped[s]) continue;
    const std::string& e = map.bone_end[s];
    if (e == "parent") continue;
    if (!e.empty()) {
      const bool site = e.size() > 4 && e.compare(e.size() - 4, 4, ":end") == 0;
      const int k = clip.JointIndex(site ? e.substr(0, e.size() - 4) : e);
      if (k >= 0 && (!site || clip.joints[k].has_end_site)) {
        end_kind[s] = site ? EndKind::kEndSite : EndKind::kJoint;
        end_joint[s] = k;
      }
      continue;  // a named end the file lacks: the bone points as its parent's
    }
    const S child = BoneChild(S(s));
    if (child != S::kCount && joint[int(child)] >= 0) {
      end_kind[s] = EndKind::kJoint;
      end_joint[s] = joint[int(child)];
    } else if (clip.joints[joint[s]].has_end_site) {
      end_kind[s] = EndKind::kEndSite;
      end_joint[s] = joint[s];
    }
  }
  r.mapped[0] = true;
  // A bone shorter than this has no direction to speak of: it points as its parent's.
  const double short_bone = 1e-4 * r.leg_length;
  std::function<Vec(int, const Placements&)> bone = [&](int s, const Placements& p) -> Vec {
    if (s != 0 && end_kind[s] != EndKind::kParent) {
      const int k = end_joint[s];
      const Vec end =
          end_kind[s] == EndKind::kJoint ? pos(p, k) : Vec(pos(p, k) + p[k].world_from_joint * clip.joints[k].end_site);
      const Vec d = end - pos(p, joint[s]);
      if (d.norm() > short_bone) return d.normalized();
    }
    int a = int(SegmentParent(S(s)));
    while (a != 0 && !r.mapped[a]) a = int(SegmentParent(S(a)));
    if (s == 0 || a == 0) return up;  // pointing straight up from the pelvis
    return bone(a, p);
  };

  // Each segment's reference: the zero pose, or the clip frame where its bone is nearest its rest direction.
  auto reference = [&](int s) -> int {
    if (standing) return -1;
    const int probe = s == 0 ? int(S::kSpine) : s;  // the pelvis: where the trunk is most upright
    double best = -2;
    int best_frame = 0;
    for (int f = 0; f < clip.frame_count; ++f) {
      const Vec d = canonical_from_source(lateral(fk[f])) * (probe == int(S::kSpine) && !r.mapped[probe]
                                                                 ? Vec(shoulders(fk[f]) - pelvis(fk[f])).normalized()
                                                                 : bone(probe, fk[f]));
      const double c = d.dot(CanonicalRestDirection(S(probe)));
      if (c > best) best = c, best_frame = f;
    }
    return best_frame;
  };
  // The reference pose of each segment: where its joint's world rotation is (joint_rotation), the
  // canonical axes there, and its bone direction (file axes). In a clip whose zero pose is no
  // posture, a bone that continues its parent's in both skeletons (forearm, hand, shin, neck, head)
  // takes its parent's reference with itself in the zero pose's relation to the parent (straight),
  // so a chain shares one reference; the others take their own frame.
  struct Reference {
    Quat joint_rotation = Quat::Identity();
    Eigen::Matrix3d canonical = Eigen::Matrix3d::Identity();
    Vec direction = Vec::UnitZ();
    bool chained = false;  // the parent's reference
  };
  std::array<Reference, kSimSegmentCount> ref;
  auto mapped_parent = [&](int s) {
    int a = s == 0 ? -1 : int(SegmentParent(S(s)));
    while (a > 0 && !r.mapped[a]) a = int(SegmentParent(S(a)));
    return a;
  };
  std::array<Quat, kSimSegmentCount>
      reference_change;  // (world_from_joint at the reference)^-1 composed with canonical axes
  for (int s = 0; s < kSimSegmentCount; ++s) {
    r.reference_frame[s] = -1;
    r.reference_direction[s] = CanonicalRestDirection(S(s));
    if (!r.mapped[s]) continue;
    const int parent = mapped_parent(s);
    const S g = S(s);
    const bool continues = g == S::kHead || g == S::kLeftForeArm || g == S::kLeftHand || g == S::kRightForeArm ||
                           g == S::kRightHand || g == S::kLeftLeg || g == S::kRightLeg;
    const bool chained = !standing && parent >= 0 && continues &&
                         CanonicalRestDirection(S(s)) == CanonicalRestDirection(S(parent)) &&
                         bone(s, zero).dot(bone(parent, zero)) > std::cos(30 * kDeg);
    if (chained) {
      ref[s].chained = true;
      r.reference_frame[s] = r.reference_frame[parent];
      ref[s].joint_rotation = ref[parent].joint_rotation;
      ref[s].canonical = ref[parent].canonical;
      ref[s].direction = ref[s].joint_rotation * bone(s, zero);
    } else {
      const int f = reference(s);
      r.reference_frame[s] = f;
      const Placements& p = f < 0 ? zero : fk[f];
      ref[s].joint_rotation = p[joint[s]].world_from_joint;
      ref[s].canonical = canonical_from_source(lateral(p));
      ref[s].direction = bone(s, p);
    }
    Vec d = ref[s].canonical * ref[s].direction;
    if (IsFoot(S(s))) {
      d.z() = 0;
      d = d.norm() > 1e-6 ? Vec(d.normalized()) : Vec(-Vec::UnitY());
    }
    r.reference_direction[s] = s == 0 ? Vec(Vec::UnitX()) : d;
    reference_change[s] = (ref[s].joint_rotation.conjugate() * Quat(ref[s].canonical).conjugate()).normalized();
  }

  // Twist references; for the knees and elbows from the hinge axis the clip bends them about. The
  // child's rotation in its parent's frame, L(f), turns about one axis h (parent's axes) from the
  // straightest frame: h is the mean rotation vector of L(f) L(straight)^-1, signed by flexion.
  for (int s = 0; s < kSimSegmentCount; ++s) {
    r.rest_twist_axis[s] = TwistReferenceAxis(S(s));
    r.reference_twist_axis[s] = TwistReferenceAxis(S(s));
  }
  struct Hinge {
    S parent, child;
    double flexion_sign;  // + : flexion turns about the performer's +X (knee); - : about -X (elbow)
  };
  for (const Hinge& h : {Hinge{S::kLeftUpLeg, S::kLeftLeg, 1}, Hinge{S::kRightUpLeg, S::kRightLeg, 1},
                         Hinge{S::kLeftArm, S::kLeftForeArm, -1}, Hinge{S::kRightArm, S::kRightForeArm, -1}}) {
    const int p = int(h.parent), c = int(h.child), jp = joint[p], jc = joint[c];
    int straight = 0;
    double lo = 1e9, hi = -1e9;
    for (int f = 0; f < clip.frame_count; ++f) {
      const double angle = std::acos(std::clamp(bone(p, fk[f]).dot(bone(c, fk[f])), -1.0, 1.0));
      if (angle < lo) lo = angle, straight = f;
      hi = std::max(hi, angle);
    }
    if (hi - lo < 20 * kDeg) continue;  // too little bending to tell the hinge
    const Quat straight_local = fk[straight][jp].world_from_joint.conjugate() * fk[straight][jc].world_from_joint;
    Vec sum = Vec::Zero();
    for (int f = 0; f < clip.frame_count; ++f) {
      Quat q = fk[f][jp].world_from_joint.conjugate() * fk[f][jc].world_from_joint * straight_local.conjugate();
      if (q.w() < 0) q.coeffs() = -q.coeffs();
      const Eigen::AngleAxisd aa(q.normalized());
      sum += aa.angle() * aa.axis();
    }
    if (sum.norm() < 1e-9) continue;
    const Vec axis = sum.normalized();  // parent's axes
    for (int s : {p, c}) {
      // The parent joint's rotation in this segment's reference pose.
      const int f = r.reference_frame[s];
      const Quat parent_rotation =
          s == p || ref[c].chained ? ref[p].joint_rotation : (f < 0 ? zero : fk[f])[jp].world_from_joint;
      const Vec hinge = ref[s].canonical * (parent_rotation * axis);
      const Vec d = r.reference_direction[s];
      if ((hinge - hinge.dot(d) * d).norm() < 0.5) continue;  // the hinge lies near the bone: keep the default
      r.rest_twist_axis[s] = Vec::UnitX();
      r.reference_twist_axis[s] = h.flexion_sign * hinge;
      r.hinge_estimated[s] = true;
    }
  }

  // Foot clearance: every joint and end site of the feet (ankle, toes), each against a low
  // percentile of its height over the clip (robust to a few stray frames).
  std::vector<int> foot_joints;
  for (S foot : {S::kLeftFoot, S::kRightFoot})
    for (int k = 0; k < int(clip.joints.size()); ++k)
      for (int a = k; a >= 0; a = clip.joints[a].parent)
        if (a == joint[int(foot)]) {
          foot_joints.push_back(k);
          break;
        }
  auto foot_points = [&](const Placements& p) {
    std::vector<double> h;
    for (int k : foot_joints) {
      h.push_back(up.dot(pos(p, k)));
      if (clip.joints[k].has_end_site) h.push_back(up.dot(pos(p, k) + p[k].world_from_joint * clip.joints[k].end_site));
    }
    return h;
  };
  std::vector<std::vector<double>> heights;  // per point, over the clip
  for (const Placements& p : fk) {
    const std::vector<double> h = foot_points(p);
    heights.resize(h.size());
    for (std::size_t i = 0; i < h.size(); ++i) heights[i].push_back(h[i]);
  }
  std::vector<double> low;
  for (std::vector<double>& v : heights) {
    const std::size_t q = v.size() / 20;  // 5th percentile
    std::nth_element(v.begin(), v.begin() + q, v.end());
    low.push_back(v[q]);
  }

  for (int f = r.first_frame; f <= last; ++f) {
    const std::vector<double> h = foot_points(fk[f]);
    double clearance = 1e300;
    for (std::size_t i = 0; i < h.size(); ++i) clearance = std::min(clearance, h[i] - low[i]);
    r.foot_clearance.push_back(std::max(0.0, clearance));
    std::array<Quat, kSimSegmentCount> w;
    for (int s = 0; s < kSimSegmentCount; ++s)
      w[s] = r.mapped[s] ? (world_from_source * fk[f][joint[s]].world_from_joint * reference_change[s]).normalized()
                         : Quat::Identity();
    r.world_change.push_back(w);
    r.pelvis.push_back(world_from_source * pelvis(fk[f]));
  }
  return r;
}

std::shared_ptr<const RetargetedClip> LoadMocapClip(const std::string& bvh_path, const std::string& map_choice,
                                                    const RetargetOptions& options) {
  const BvhClip clip = LoadBvh(bvh_path);
  return std::make_shared<const RetargetedClip>(RetargetBvh(clip, ResolveMocapMap(clip, map_choice), options));
}

// ---- Binding to a performer ---------------------------------------------------------------------

MocapMotion::MocapMotion(std::shared_ptr<const RetargetedClip> clip, const Performer& performer)
    : clip_(std::move(clip)), performer_(&performer) {
  if (!clip_ || clip_->SampleCount() == 0) throw InputError("motion capture: an empty retargeted clip");
  const RetargetedClip& c = *clip_;
  const PoseTruth rest = performer.Truth(performer.RestPose());
  // Rest alignment: the performer's rest bone turned to point as the source bone at its reference.
  std::array<Quat, kSimSegmentCount> align;
  align.fill(Quat::Identity());
  for (int s = 1; s < kSimSegmentCount; ++s) {
    if (!c.mapped[s]) continue;
    Vec e = rest.segment_end[s] - rest.joint_position[s];
    if (IsFoot(S(s))) e.z() = 0;
    Vec a = c.rest_twist_axis[s], b = c.reference_twist_axis[s];
    const Vec& d = c.reference_direction[s];
    if ((b - b.dot(d) * d).norm() < 0.2 || (a - a.dot(e.normalized()) * e.normalized()).norm() < 0.2)
      a = b = ArmChain(S(s)) ? Vec(Vec::UnitX()) : Vec(-Vec::UnitY());  // the bone lies along the axis: use the other
    align[s] = TwoVectorRotation(e, a, d, b);
  }
  const double leg = 0.5 * (performer.BoneLength(S::kLeftUpLeg) + performer.BoneLength(S::kLeftLeg) +
                            performer.BoneLength(S::kRightUpLeg) + performer.BoneLength(S::kRightLeg));
  scale_ = leg / c.leg_length;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const Vec& p : c.pelvis) lo = lo.cwiseMin(scale_ * p.head<2>()), hi = hi.cwiseMax(scale_ * p.head<2>());
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  double lowest = 1e300;
  for (int k = 0; k < c.SampleCount(); ++k) {
    std::array<Quat, kSimSegmentCount> world;
    SimPose pose;
    for (int s = 0; s < kSimSegmentCount; ++s) {
      world[s] = c.mapped[s] ? (c.world_change[k][s] * align[s]).normalized() : world[int(SegmentParent(S(s)))];
      pose.local_rotation[s] =
          s == 0 ? world[0] : (world[int(SegmentParent(S(s)))].conjugate() * world[s]).normalized();
    }
    // The wrist's twist is the forearm's pronation: moved to the forearm, the hand keeps its swing.
    for (S hand : {S::kLeftHand, S::kRightHand}) {
      const int hs = int(hand), fa = int(SegmentParent(hand));
      const Vec axis = SegmentJointLimit(hand).twist_axis;
      Quat q = pose.local_rotation[hs];
      const double t = q.vec().dot(axis);
      Quat twist(q.w(), t * axis.x(), t * axis.y(), t * axis.z());
      if (twist.norm() < 1e-9) continue;
      twist.normalize();
      pose.local_rotation[fa] = (pose.local_rotation[fa] * twist).normalized();
      pose.local_rotation[hs] = (twist.conjugate() * q).normalized();
    }
    pose.root_position = scale_ * c.pelvis[k];
    pose.root_position.head<2>() -= centre;
    if (c.options.floor == MocapFloor::kClipLowest) lowest = std::min(lowest, performer.SoleHeight(pose));
    if (c.options.floor == MocapFloor::kContact) {
      lift_.push_back(scale_ * std::max(0.0, c.foot_clearance[k] - kContactClearance * c.leg_length));
      pose.root_position.z() += lift_.back() - performer.SoleHeight(pose);
    }
    samples_.push_back(pose);
  }
  if (c.options.floor == MocapFloor::kClipLowest)
    for (SimPose& p : samples_) p.root_position.z() -= lowest;
}

SimPose MocapMotion::PoseAt(double seconds) const {
  const RetargetedClip& c = *clip_;
  const int n = int(samples_.size());
  double u = (c.options.start_seconds + std::clamp(seconds, 0.0, c.duration)) / c.frame_time - c.first_frame;
  u = std::clamp(u, 0.0, double(n - 1));
  const int k = std::min(int(std::floor(u)), std::max(0, n - 2));
  const double a = n > 1 ? u - k : 0.0;
  const SimPose& p0 = samples_[k];
  const SimPose& p1 = samples_[std::min(k + 1, n - 1)];
  SimPose p;
  for (int s = 0; s < kSimSegmentCount; ++s)
    p.local_rotation[s] = p0.local_rotation[s].slerp(a, p1.local_rotation[s]).normalized();
  p.root_position = (1 - a) * p0.root_position + a * p1.root_position;
  // Between frames the interpolated pose is put on the floor again (or lifted as interpolated).
  if (c.options.floor == MocapFloor::kPerFrame) p.root_position.z() -= performer_->SoleHeight(p);
  if (c.options.floor == MocapFloor::kContact)
    p.root_position.z() += (1 - a) * lift_[k] + a * lift_[std::min(k + 1, n - 1)] - performer_->SoleHeight(p);
  return p;
}

// ---- Joint limits -------------------------------------------------------------------------------

JointLimitExcess MeasureJointLimits(const MocapMotion& motion, double fps, int frames, double tolerance_deg) {
  JointLimitExcess r;
  r.tolerance_deg = tolerance_deg;
  for (int n = 0; n < frames; ++n) {
    const SimPose p = motion.PoseAt(n / fps);
    for (int s = 0; s < kSimSegmentCount; ++s) {
      const JointLimit& l = SegmentJointLimit(S(s));
      const SwingTwist st = DecomposeSwingTwist(S(s), p.local_rotation[s]);
      double excess = 0;
      for (int a = 0; a < 2; ++a)
        excess = std::max({excess, l.swing_min[a] - st.swing[a], st.swing[a] - l.swing_max[a]});
      excess = std::max({excess, l.twist_min - st.twist, st.twist - l.twist_max}) / kDeg;
      ++r.rotations;
      if (excess > tolerance_deg) {
        ++r.outside;
        ++r.outside_per_segment[s];
      }
      r.worst_deg_per_segment[s] = std::max(r.worst_deg_per_segment[s], excess);
      if (excess > r.worst_deg) r.worst_deg = excess, r.worst_segment = S(s);
    }
  }
  return r;
}

std::string JointLimitExcess::Summary() const {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%d of %d rotations (%.1f%%) beyond a joint limit by more than %.0f deg", outside,
                rotations, rotations ? 100.0 * outside / rotations : 0.0, tolerance_deg);
  std::string s = buf;
  std::vector<int> order;
  for (int i = 0; i < kSimSegmentCount; ++i)
    if (outside_per_segment[i] > 0) order.push_back(i);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return worst_deg_per_segment[a] > worst_deg_per_segment[b]; });
  for (std::size_t i = 0; i < order.size() && i < 4; ++i) {
    std::snprintf(buf, sizeof buf, "%s %s %d x, up to %.1f deg", i == 0 ? ";" : ",", SegmentName(S(order[i])),
                  outside_per_segment[order[i]], worst_deg_per_segment[order[i]]);
    s += buf;
  }
  return s;
}

}  // namespace hullcap::sim
