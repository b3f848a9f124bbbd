// BVH export imported by a real animation client: Blender, run headless when it is installed.
// Blender's armature must have one bone per joint, the clip's frame count, and put every joint
// where the clip's forward kinematics does (Blender's world is Z up, metres, like hullcap's).
#include "studio_app/export/bvh_writer.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>

namespace hullcap::exporting {
namespace {
namespace fs = std::filesystem;

const char* kScript = R"PY(
import bpy, sys, json, builtins
import io_anim_bvh.import_bvh as importer
# Blender 3.4's importer opens files with mode 'rU', which Python 3.11 rejects.
_open = builtins.open
importer.open = lambda f, mode='r', *a, **k: _open(f, mode.replace('U', ''), *a, **k)
argv = sys.argv[sys.argv.index('--') + 1:]
bvh_path, expected_path = argv
expected = json.load(open(expected_path))
for o in list(bpy.data.objects):
    bpy.data.objects.remove(o)
bpy.ops.import_anim.bvh(filepath=bvh_path, global_scale=0.01, axis_forward='-Z', axis_up='Y',
                        update_scene_duration=True, frame_start=1)
arm = [o for o in bpy.data.objects if o.type == 'ARMATURE']
assert len(arm) == 1, 'no armature imported'
arm = arm[0]
names = [b.name for b in arm.data.bones]
assert sorted(names) == sorted(expected['joints']), names
scene = bpy.context.scene
first, last = arm.animation_data.action.frame_range
assert int(round(last - first)) + 1 == len(expected['frames']), (first, last)
worst = 0.0
for f, frame in enumerate(expected['frames']):
    scene.frame_set(f + 1)
    for name, pos in frame.items():
        head = arm.matrix_world @ arm.pose.bones[name].head
        worst = max(worst, max(abs(head[i] - pos[i]) for i in range(3)))
print('BLENDER_WORST_M', worst)
assert worst < 2e-3, worst
)PY";

AnimationClip Clip() {
  AnimationClip clip;
  clip.joints = {{"Hips", -1, {0, 0, 1.0}, {}},
                 {"Spine", 0, {0, 0, 1.25}, {}},
                 {"Head", 1, {0, 0, 1.6}, {0, 0, 1.8}},
                 {"LeftArm", 1, {0.2, 0, 1.45}, {}},
                 {"LeftForeArm", 3, {0.2, 0.01, 1.15}, {0.2, 0, 0.9}},
                 {"RightUpLeg", 0, {-0.1, 0, 0.95}, {}},
                 {"RightLeg", 5, {-0.1, 0.02, 0.5}, {-0.1, 0.1, 0.05}}};
  std::mt19937 rng(11);
  std::normal_distribution<double> n(0.0, 0.4);
  for (int f = 0; f < 5; ++f) {
    ClipFrame cf;
    cf.frame = f;
    cf.root_position = Eigen::Vector3d(0.05 * f, 0.1, 1.0);
    for (std::size_t j = 0; j < clip.joints.size(); ++j) {
      const Eigen::Vector3d aa(n(rng), n(rng), n(rng));
      cf.world_rotation.push_back(Eigen::Quaterniond(Eigen::AngleAxisd(aa.norm(), aa.normalized())));
    }
    clip.frames.push_back(cf);
  }
  return clip;
}

TEST(BlenderBvh, ImportsCleanlyAndPlacesEveryJoint) {
  if (std::system("command -v blender > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "Blender is not installed (apt-get install blender); the BVH import check is skipped";
  const fs::path dir = fs::temp_directory_path() / ("hullcap_blender_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const AnimationClip clip = Clip();
  WriteBvh(clip, (dir / "clip.bvh").string());
  std::ofstream(dir / "check.py") << kScript;
  {
    std::ostringstream js;
    js << "{\"joints\":[";
    for (std::size_t j = 0; j < clip.joints.size(); ++j) js << (j ? "," : "") << "\"" << clip.joints[j].name << "\"";
    js << "],\"frames\":[";
    for (std::size_t f = 0; f < clip.frames.size(); ++f) {
      const auto p = clip.JointPositions(clip.frames[f]);
      js << (f ? "," : "") << "{";
      for (std::size_t j = 0; j < p.size(); ++j)
        js << (j ? "," : "") << "\"" << clip.joints[j].name << "\":[" << p[j].x() << "," << p[j].y() << "," << p[j].z() << "]";
      js << "}";
    }
    js << "]}";
    std::ofstream(dir / "expected.json") << js.str();
  }
  const std::string cmd = "blender -b --factory-startup --python-exit-code 1 --python " + (dir / "check.py").string() +
                          " -- " + (dir / "clip.bvh").string() + " " + (dir / "expected.json").string() + " > " +
                          (dir / "blender.log").string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream log(dir / "blender.log");
  std::stringstream ss;
  ss << log.rdbuf();
  EXPECT_EQ(rc, 0) << ss.str();
  EXPECT_NE(ss.str().find("BLENDER_WORST_M"), std::string::npos) << ss.str();
  fs::remove_all(dir);
}

}  // namespace
}  // namespace hullcap::exporting
