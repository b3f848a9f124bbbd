// hullcap export --formats bvh,fbx,gltf,csv on a tracked session (the synthetic body's poses written
// as pose files, one frame failed), then the files read by independent tools: Blender (headless)
// imports the FBX and the GLB (armature with clavicles and toes, skinned mesh, a keyframe per session
// frame, horizontal arms in the T-pose rest, every joint where the written pose puts it), the
// Khronos glTF validator checks the GLB, and a retargeting onto a second character in Blender
// renders the pictures of docs/retargeting.md.
#include "icp/tracking_io.h"
#include "rigs/ring_rig.h"
#include "session/session.h"
#include "skeleton/forward_kinematics.h"
#include "tests/support/synthetic_body.h"
#include "skeleton/template_io.h"

#include "command_run.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using testing::CommandRun;
using testing::Hullcap;
using testing::RunCommand;
using testing::Slurp;

bool HaveBlender() { return std::system("command -v blender > /dev/null 2>&1") == 0; }

// Imports one file, checks it and writes the figures as JSON (argv: file, expected.json, out.json).
const char* kImportScript = R"PY(
import bpy, sys, json, math
import numpy
from mathutils import Vector
# Blender 3.4's glTF importer uses numpy.bool, which numpy 1.24 removed.
numpy.bool = bool
argv = sys.argv[sys.argv.index('--') + 1:]
path, expected_path, out_path = argv
exp = json.load(open(expected_path))
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = exp['fps']
if path.endswith('.fbx'):
    bpy.ops.import_scene.fbx(filepath=path)
else:
    bpy.ops.import_scene.gltf(filepath=path)
res = {}
arms = [o for o in scene.objects if o.type == 'ARMATURE']
assert len(arms) == 1, [o.name for o in scene.objects]
arm = arms[0]
bones = [b.name for b in arm.data.bones]
res['bones'] = len(bones)
res['missing_bones'] = [n for n in exp['joints'] if n not in bones]
meshes = [o for o in scene.objects if o.type == 'MESH']
assert len(meshes) == 1, [o.name for o in scene.objects]
mesh = meshes[0]
res['armature_modifier'] = any(m.type == 'ARMATURE' and m.object == arm for m in mesh.modifiers)
groups = {g.index: g.name for g in mesh.vertex_groups}
res['vertex_groups'] = len(groups)
res['groups_not_bones'] = [n for n in groups.values() if n not in bones]
unweighted, worst_sum, max_infl = 0, 0.0, 0
for v in mesh.data.vertices:
    ws = [g.weight for g in v.groups if g.weight > 0]
    if not ws:
        unweighted += 1
        continue
    worst_sum = max(worst_sum, abs(sum(ws) - 1.0))
    max_infl = max(max_infl, len(ws))
res.update(vertices=len(mesh.data.vertices), triangles=len(mesh.data.polygons), unweighted=unweighted,
           worst_weight_sum_error=worst_sum, max_influences=max_infl)
action = arm.animation_data.action
keys = sorted({round(k.co[0], 4) for fc in action.fcurves for k in fc.keyframe_points})
res['keyframes'] = len(keys)
res['keys_per_curve'] = sorted({len(fc.keyframe_points) for fc in action.fcurves})
# Rest pose: arm segments (joint centre to joint centre) and the bones drawn along them.
mw = arm.matrix_world
head = lambda n: mw @ arm.data.bones[n].head_local
tail = lambda n: mw @ arm.data.bones[n].tail_local
res['arm_elevation_deg'] = {}
res['bone_direction_error_deg'] = {}
for a, b in exp['arm_segments'].items():  # parent joint -> its child
    d = head(b) - head(a)
    res['arm_elevation_deg'][a] = math.degrees(math.asin(max(-1.0, min(1.0, d.z / d.length))))
    res['bone_direction_error_deg'][a] = math.degrees((tail(a) - head(a)).angle(d))
# Every tracked joint at every keyframe, against the written poses.
worst = 0.0
for i, f in enumerate(keys[:len(exp['frames'])]):
    scene.frame_set(int(math.floor(f)), subframe=f - math.floor(f))
    for name, pos in exp['frames'][i].items():
        h = arm.matrix_world @ arm.pose.bones[name].head
        worst = max(worst, (h - Vector(pos)).length)
res['worst_joint_m'] = worst
json.dump(res, open(out_path, 'w'))
)PY";

// Retargets motion.fbx onto a second character (the GLB avatar, its animation removed, scaled to
// 0.9) by bone constraints, bakes it, measures how well the character follows, and renders the
// pictures (argv: fbx, glb, expected.json, picture folder, out.json).
const char* kRetargetScript = R"PY(
import bpy, sys, json, math
import numpy
from mathutils import Vector
# Blender 3.4's glTF importer uses numpy.bool, which numpy 1.24 removed.
numpy.bool = bool
argv = sys.argv[sys.argv.index('--') + 1:]
fbx, glb, expected_path, pictures, out_path = argv
exp = json.load(open(expected_path))
bpy.ops.wm.read_factory_settings(use_empty=True)
scene = bpy.context.scene
scene.render.fps = exp['fps']
res = {}
# Step 1: the motion.
bpy.ops.import_scene.fbx(filepath=fbx)
source = [o for o in scene.objects if o.type == 'ARMATURE'][0]
source.name = 'Motion'
keys = sorted({k.co[0] for fc in source.animation_data.action.fcurves for k in fc.keyframe_points})
first, last = int(keys[0]), int(keys[-1])
scene.frame_start, scene.frame_end = first, last
# Step 2: the character (here the GLB avatar without its animation, smaller, beside the motion,
# in another colour).
before = set(scene.objects)
bpy.ops.import_scene.gltf(filepath=glb)
new = [o for o in scene.objects if o not in before]
char = [o for o in new if o.type == 'ARMATURE'][0]
char.name = 'Character'
char.animation_data_clear()
char.scale = (0.9, 0.9, 0.9)
char.location = (1.4, 0.0, 0.0)
blue = bpy.data.materials.new('CharacterColour')
blue.diffuse_color = (0.35, 0.5, 0.8, 1.0)
for o in new:
    if o.type == 'MESH':
        o.data.materials.clear()
        o.data.materials.append(blue)
bpy.context.view_layer.update()
def worst_direction():
    worst = 0.0
    for f in range(first, last + 1):
        scene.frame_set(f)
        for pb in char.pose.bones:
            if pb.name not in source.pose.bones or pb.parent is None:
                continue
            sp = source.pose.bones[pb.name]
            a = (char.matrix_world @ pb.tail) - (char.matrix_world @ pb.head)
            b = (source.matrix_world @ sp.tail) - (source.matrix_world @ sp.head)
            worst = max(worst, math.degrees(a.angle(b)))
    return worst
res['worst_bone_direction_before_deg'] = worst_direction()
# Step 3: constraints, bone by bone with the same name: rotations copied in world space; the
# root's world position read as a position in the character's own armature space, so the
# character walks the performer's path from where it stands, at its own scale.
for pb in char.pose.bones:
    if pb.name not in source.pose.bones:
        continue
    c = pb.constraints.new('COPY_ROTATION')
    c.target, c.subtarget = source, pb.name
    if pb.parent is None:
        c = pb.constraints.new('COPY_LOCATION')
        c.target, c.subtarget = source, pb.name
        c.target_space, c.owner_space = 'WORLD', 'POSE'
# Step 4: bake to keyframes, constraints removed.
bpy.ops.object.select_all(action='DESELECT')
char.select_set(True)
bpy.context.view_layer.objects.active = char
bpy.ops.object.mode_set(mode='POSE')
bpy.ops.pose.select_all(action='SELECT')
bpy.ops.nla.bake(frame_start=first, frame_end=last, only_selected=True, visual_keying=True,
                 clear_constraints=True, bake_types={'POSE'})
bpy.ops.object.mode_set(mode='OBJECT')
# How well the character follows: every bone's world direction against the motion's, and the
# root at the character's place and scale.
res['worst_bone_direction_deg'] = worst_direction()
worst_root = 0.0
for f in range(first, last + 1):
    scene.frame_set(f)
    want = char.matrix_world @ (source.matrix_world @ source.pose.bones[char.pose.bones[0].name].head)
    got = char.matrix_world @ char.pose.bones[0].head
    worst_root = max(worst_root, (want - got).length)
res['worst_root_m'] = worst_root
res['baked_keyframes'] = sorted({len(fc.keyframe_points) for fc in char.animation_data.action.fcurves})
# Pictures: Workbench, orthographic front view.
scene.render.engine = 'BLENDER_WORKBENCH'
scene.display.shading.light = 'STUDIO'
scene.display.shading.color_type = 'MATERIAL'
scene.render.resolution_x, scene.render.resolution_y = 400, 300
scene.render.film_transparent = False
scene.render.image_settings.file_format = 'PNG'
scene.render.image_settings.color_mode = 'RGB'
scene.render.image_settings.compression = 100
scene.view_settings.view_transform = 'Standard'
scene.world = bpy.data.worlds.new('World')
scene.world.color = (1.0, 1.0, 1.0)
cam_data = bpy.data.cameras.new('Camera')
cam_data.type = 'ORTHO'
cam_data.ortho_scale = 3.4
cam = bpy.data.objects.new('Camera', cam_data)
scene.collection.objects.link(cam)
scene.camera = cam
cam.location = (0.7, -6.0, 1.0)
cam.rotation_euler = (math.radians(90), 0, 0)
shots = {'retarget_rest.png': first, 'retarget_motion.png': first + (last - first) // 2}
# The rest pose: both rigs without their animation.
for name, frame in shots.items():
    if name == 'retarget_rest.png':
        for o in (source, char):
            o.data.pose_position = 'REST'
    else:
        for o in (source, char):
            o.data.pose_position = 'POSE'
    scene.frame_set(frame)
    scene.render.filepath = pictures + '/' + name
    bpy.ops.render.render(write_still=True)
    img = bpy.data.images.load(scene.render.filepath)
    px = img.pixels[:]
    # Pixels that differ from the background (the corner's colour).
    bg = px[0:3]
    drawn = sum(1 for i in range(0, len(px), 4) if max(abs(px[i + k] - bg[k]) for k in range(3)) > 0.1)
    res.setdefault('drawn_fraction', {})[name] = drawn / (len(px) // 4)
res['pictures'] = list(shots)
json.dump(res, open(out_path, 'w'))
)PY";

class AvatarExportTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(fs::temp_directory_path() / ("hullcap_avatar_export_" + std::to_string(::getpid())));
    fs::remove_all(*dir_);
    const SyntheticBody body = MakeSyntheticBody();
    SessionInfo info;
    info.kind = SessionKind::kPerformance;
    info.frame_count = kFrames;
    info.fps = 25;
    SessionWriter writer(dir_->string(), info, MakeRingRig(RingRigOptions{}));
    writer.Finish();
    const std::string template_path = (*dir_ / "template.json").string();
    SaveTemplate(MakeSyntheticTemplate(body), template_path);
    std::mt19937 rng(7);
    std::vector<TrackedFrame> frames;
    RandomPoseOptions po;
    po.max_root_turn_deg = 20;
    po.max_joint_deg = 20;
    nlohmann::json expected_frames = nlohmann::json::array();
    nlohmann::json held;
    fs::create_directories(*dir_ / "tracking");
    for (int f = 0; f < kFrames; ++f) {
      TrackedFrame t;
      t.frame = f;
      if (f == kFailedFrame) {
        t.fit.status = FitStatus::kFailed;
        t.fit.reason = "frame 3: only 120 hull points";
      } else {
        t.fit.status = FitStatus::kOk;
        t.fit.pose = RandomPose(body, po, rng);
        t.fit.world_from_joint = ForwardKinematics(body.model, t.fit.pose);
        t.fit.inlier_ratio = 0.95;
        t.fit.residual_rms = 0.004;
        held = nlohmann::json::object();
        for (int j = 0; j < body.model.JointCount(); ++j) {
          const Eigen::Vector3d p = t.fit.world_from_joint[std::size_t(j)].translation();
          held[body.model.name(j)] = {p.x(), p.y(), p.z()};
        }
      }
      expected_frames.push_back(held);  // a failed frame holds the last pose
      char name[32];
      std::snprintf(name, sizeof name, "%06d.json", f);
      SaveTrackedFrame(body.model, t, (*dir_ / "tracking" / name).string());
      frames.push_back(t);
    }
    TrackingRunInfo run;
    run.session = dir_->string();
    run.template_path = template_path;
    run.fps = 25;
    WriteTrackingSummary(body.model, frames, run, (*dir_ / "tracking").string());
    nlohmann::json expected;
    expected["fps"] = 25;
    expected["frames"] = expected_frames;
    expected["joints"] = nlohmann::json::array();
    for (int j = 0; j < body.model.JointCount(); ++j) expected["joints"].push_back(body.model.name(j));
    for (const char* d : {"LeftShoulder", "RightShoulder", "LeftToeBase", "RightToeBase"}) expected["joints"].push_back(d);
    expected["arm_segments"] = {{"LeftArm", "LeftForeArm"}, {"LeftForeArm", "LeftHand"},
                                {"RightArm", "RightForeArm"}, {"RightForeArm", "RightHand"}};
    std::ofstream(*dir_ / "expected.json") << expected.dump();
    export_run_ = new CommandRun(RunCommand(std::string(HULLCAP_EXE) + " export " + dir_->string() +
                                     " --formats bvh,fbx,gltf,csv --avatar-triangles 3000"));
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
    delete export_run_;
  }

  static fs::path Out(const char* name) { return *dir_ / "export" / name; }

  // Runs a Blender script; returns its JSON figures (empty object on failure, with the log).
  static nlohmann::json Blender(const char* script, const std::string& args, std::string* log) {
    const fs::path py = *dir_ / "script.py", out = *dir_ / "blender_out.json";
    fs::remove(out);
    std::ofstream(py) << script;
    const CommandRun r = RunCommand("blender -b --factory-startup --python-exit-code 1 --python " + py.string() + " -- " + args +
                             " " + out.string());
    *log = r.output;
    if (r.code != 0 || !fs::exists(out)) return nlohmann::json::object();
    std::ifstream in(out);
    return nlohmann::json::parse(in);
  }

  void CheckImport(const fs::path& file) {
    ASSERT_EQ(export_run_->code, 0) << export_run_->output;
    if (!HaveBlender()) GTEST_SKIP() << "Blender is not installed (apt-get install blender)";
    std::string log;
    const nlohmann::json r = Blender(kImportScript, file.string() + " " + (*dir_ / "expected.json").string(), &log);
    ASSERT_FALSE(r.empty()) << log;
    std::cout << file.filename().string() << " in Blender: " << r.dump() << "\n";
    EXPECT_GE(r["bones"].get<int>(), 21);
    EXPECT_TRUE(r["missing_bones"].empty()) << r["missing_bones"].dump();
    EXPECT_TRUE(r["armature_modifier"].get<bool>());
    EXPECT_GE(r["vertex_groups"].get<int>(), 17);
    EXPECT_TRUE(r["groups_not_bones"].empty());
    EXPECT_GT(r["triangles"].get<int>(), 1000);
    EXPECT_LE(r["triangles"].get<int>(), 3000);
    EXPECT_EQ(r["unweighted"].get<int>(), 0);
    EXPECT_LT(r["worst_weight_sum_error"].get<double>(), 1e-3);
    EXPECT_LE(r["max_influences"].get<int>(), 4);
    EXPECT_EQ(r["keyframes"].get<int>(), kFrames);
    EXPECT_EQ(r["keys_per_curve"], nlohmann::json::array({kFrames}));
    for (const auto& [bone, deg] : r["arm_elevation_deg"].items()) EXPECT_LT(std::abs(deg.get<double>()), 0.5) << bone;
    for (const auto& [bone, deg] : r["bone_direction_error_deg"].items()) EXPECT_LT(deg.get<double>(), 1.0) << bone;
    EXPECT_LT(r["worst_joint_m"].get<double>(), 2e-3);
  }

  static constexpr int kFrames = 8;
  static constexpr int kFailedFrame = 3;
  static fs::path* dir_;
  static CommandRun* export_run_;
};
fs::path* AvatarExportTest::dir_ = nullptr;
CommandRun* AvatarExportTest::export_run_ = nullptr;

TEST_F(AvatarExportTest, WritesEveryAnimationFormat) {
  ASSERT_EQ(export_run_->code, 0) << export_run_->output;
  for (const char* f : {"motion.bvh", "motion.fbx", "motion.glb", "joint_centres.csv"})
    EXPECT_TRUE(fs::exists(Out(f))) << f << "\n" << export_run_->output;
  EXPECT_NE(export_run_->output.find("avatar:"), std::string::npos) << export_run_->output;
  // The BVH has the derived joints too, in its default (scan) rest pose.
  std::ifstream bvh(Out("motion.bvh"));
  std::stringstream ss;
  ss << bvh.rdbuf();
  for (const char* j : {"JOINT LeftShoulder", "JOINT RightShoulder", "JOINT LeftToeBase", "JOINT RightToeBase"})
    EXPECT_NE(ss.str().find(j), std::string::npos) << j;
  // Options are checked before anything is written.
  const CommandRun bad = RunCommand(std::string(HULLCAP_EXE) + " export " + dir_->string() + " --formats fbx --names maya --out " +
                             (*dir_ / "bad").string());
  EXPECT_NE(bad.code, 0);
  EXPECT_NE(bad.output.find("'maya' is not one of"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(*dir_ / "bad" / "motion.fbx"));
}

TEST_F(AvatarExportTest, ProfilesRenameTheBvhAndFbxJoints) {
  const fs::path out = *dir_ / "unreal";
  const CommandRun r = RunCommand(std::string(HULLCAP_EXE) + " export " + dir_->string() +
                           " --formats bvh,fbx --names unreal --rest tpose --avatar-triangles 500 --out " + out.string());
  ASSERT_EQ(r.code, 0) << r.output;
  std::ifstream bvh(out / "motion.bvh");
  std::stringstream ss;
  ss << bvh.rdbuf();
  EXPECT_NE(ss.str().find("ROOT pelvis"), std::string::npos);
  EXPECT_NE(ss.str().find("JOINT clavicle_l"), std::string::npos);
  EXPECT_EQ(ss.str().find("LeftForeArm"), std::string::npos);
  // T-pose rest: the upper arm's bone (the forearm joint's OFFSET, BVH Y up) is horizontal.
  for (const char* joint : {"JOINT lowerarm_l", "JOINT lowerarm_r", "JOINT hand_l"}) {
    const std::size_t at = ss.str().find(joint);
    ASSERT_NE(at, std::string::npos) << joint;
    std::stringstream offset(ss.str().substr(ss.str().find("OFFSET", at) + 6));
    double x = 0, y = 1, z = 0;
    offset >> x >> y >> z;
    EXPECT_GT(std::abs(x), 10.0) << joint << ": " << x << " " << y << " " << z;
    EXPECT_LT(std::abs(y), 1e-3) << joint << ": " << x << " " << y << " " << z;
  }
  std::ifstream fbx(out / "motion.fbx", std::ios::binary);
  std::stringstream fs_bytes;
  fs_bytes << fbx.rdbuf();
  EXPECT_NE(fs_bytes.str().find("lowerarm_l"), std::string::npos);
}

TEST_F(AvatarExportTest, BlenderImportsTheFbx) { CheckImport(Out("motion.fbx")); }

TEST_F(AvatarExportTest, BlenderImportsTheGlb) { CheckImport(Out("motion.glb")); }

TEST_F(AvatarExportTest, AssimpReadsTheFbx) {
  ASSERT_EQ(export_run_->code, 0) << export_run_->output;
  if (std::system("command -v assimp > /dev/null 2>&1") != 0) GTEST_SKIP() << "assimp is not installed (apt-get install assimp-utils)";
  // A second, independent FBX reader: one triangle mesh skinned to every joint, one animation.
  const CommandRun r = RunCommand("assimp info " + Out("motion.fbx").string());
  ASSERT_EQ(r.code, 0) << r.output;
  auto figure = [&](const std::string& key) {
    const std::size_t at = r.output.find(key + ":");
    return at == std::string::npos ? std::string() : r.output.substr(at, r.output.find('\n', at) - at);
  };
  EXPECT_EQ(figure("Meshes"), "Meshes:             1") << r.output;
  EXPECT_EQ(figure("Animations"), "Animations:         1") << r.output;
  EXPECT_EQ(figure("Bones"), "Bones:              21") << r.output;
  EXPECT_EQ(figure("Animation Channels"), "Animation Channels: 21") << r.output;
  EXPECT_EQ(figure("Faces"), "Faces:              3000") << r.output;
  EXPECT_EQ(figure("Primitive Types"), "Primitive Types:    triangles") << r.output;
}

TEST_F(AvatarExportTest, KhronosValidatorFindsNoErrorInTheGlb) {
  ASSERT_EQ(export_run_->code, 0) << export_run_->output;
  if (std::system("command -v npm > /dev/null 2>&1") != 0) GTEST_SKIP() << "npm is not installed";
  // The validator pinned by package-lock.json, installed once into the build directory.
  const fs::path vdir = HULLCAP_GLTF_VALIDATOR_DIR;
  if (!fs::exists(vdir / "node_modules" / "gltf-validator")) {
    fs::create_directories(vdir);
    for (const char* f : {"package.json", "package-lock.json", "validate.js"})
      fs::copy_file(fs::path(HULLCAP_GLTF_VALIDATOR_SOURCE) / f, vdir / f, fs::copy_options::overwrite_existing);
    const CommandRun install = RunCommand("cd " + vdir.string() + " && npm ci --no-audit --no-fund");
    ASSERT_EQ(install.code, 0) << install.output;
  }
  fs::copy_file(fs::path(HULLCAP_GLTF_VALIDATOR_SOURCE) / "validate.js", vdir / "validate.js", fs::copy_options::overwrite_existing);
  const CommandRun v = RunCommand("node " + (vdir / "validate.js").string() + " " + Out("motion.glb").string());
  ASSERT_EQ(v.code, 0) << v.output;
  const std::string first_line = v.output.substr(0, v.output.find('\n'));
  const nlohmann::json report = nlohmann::json::parse(first_line);
  std::cout << "gltf-validator: " << first_line << "\n";
  EXPECT_EQ(report["issues"]["numErrors"].get<int>(), 0) << v.output;
  EXPECT_EQ(report["info"]["animationCount"].get<int>(), 1);
  EXPECT_EQ(report["info"]["hasSkins"].get<bool>(), true);
}

TEST_F(AvatarExportTest, RetargetingInBlenderFollowsTheMotionAndRendersThePictures) {
  ASSERT_EQ(export_run_->code, 0) << export_run_->output;
  if (!HaveBlender()) GTEST_SKIP() << "Blender is not installed (apt-get install blender)";
  const fs::path pictures = HULLCAP_PICTURE_DIR;
  fs::create_directories(pictures);
  for (const char* p : {"retarget_rest.png", "retarget_motion.png"}) fs::remove(pictures / p);
  std::string log;
  const nlohmann::json r = Blender(kRetargetScript,
                                   Out("motion.fbx").string() + " " + Out("motion.glb").string() + " " +
                                       (*dir_ / "expected.json").string() + " " + pictures.string(),
                                   &log);
  ASSERT_FALSE(r.empty()) << log;
  std::cout << "retargeting: " << r.dump() << "\n";
  EXPECT_GT(r["worst_bone_direction_before_deg"].get<double>(), 20.0) << "the check cannot tell a still character";
  EXPECT_LT(r["worst_bone_direction_deg"].get<double>(), 1.0);
  EXPECT_LT(r["worst_root_m"].get<double>(), 1e-3);
  EXPECT_EQ(r["baked_keyframes"], nlohmann::json::array({kFrames}));
  for (const char* p : {"retarget_rest.png", "retarget_motion.png"}) {
    ASSERT_TRUE(fs::exists(pictures / p)) << p;
    // Not blank: figures covering a real part of the image, not all of it.
    const double drawn = r["drawn_fraction"][p].get<double>();
    std::cout << p << ": " << drawn * 100 << "% of the pixels drawn, " << fs::file_size(pictures / p) << " bytes\n";
    EXPECT_GT(drawn, 0.01) << p << " is blank";
    EXPECT_LT(drawn, 0.9) << p << " is filled";
  }
}

}  // namespace
}  // namespace hullcap
