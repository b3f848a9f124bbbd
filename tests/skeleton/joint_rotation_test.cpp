#include "skeleton/joint_rotation.h"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

namespace hullcap {
namespace {

constexpr double kPi = 3.14159265358979323846;

Eigen::Matrix3d RandomRotation(std::mt19937& rng) {
  std::normal_distribution<double> n(0, 1);
  return Eigen::Quaterniond(n(rng), n(rng), n(rng), n(rng)).normalized().toRotationMatrix();
}

double Trace(const std::string& axes, const Eigen::Vector3d& a, const Eigen::Matrix3d& R) {
  return (RotationFromAngles(axes, a).transpose() * R).trace();
}

TEST(JointRotation, ValidAxes) {
  EXPECT_TRUE(ValidJointAxes("XYZ"));
  EXPECT_TRUE(ValidJointAxes("Y"));
  EXPECT_TRUE(ValidJointAxes("ZX"));
  EXPECT_FALSE(ValidJointAxes(""));
  EXPECT_FALSE(ValidJointAxes("XX"));
  EXPECT_FALSE(ValidJointAxes("XYZX"));
  EXPECT_FALSE(ValidJointAxes("xyz"));
}

TEST(JointRotation, ComposesElementaryRotationsInOrder) {
  const Eigen::Vector3d a(0.3, -0.7, 1.1);
  const Eigen::Matrix3d expected = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                   Eigen::AngleAxisd(-0.7, Eigen::Vector3d::UnitX()) *
                                   Eigen::AngleAxisd(1.1, Eigen::Vector3d::UnitY()).toRotationMatrix();
  EXPECT_LT((RotationFromAngles("ZXY", a) - expected).norm(), 1e-14);
}

// Every Tait-Bryan order: angles -> rotation -> angles is the identity away from gimbal lock, and any
// rotation is reproduced exactly by its decomposition.
TEST(JointRotation, ThreeAxisDecompositionRoundTrips) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (const char* axes : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    for (int t = 0; t < 500; ++t) {
      const Eigen::Vector3d a(u(rng) * kPi * 0.999, u(rng) * kPi * 0.49, u(rng) * kPi * 0.999);
      const Eigen::Vector3d back = AnglesFromRotation(axes, RotationFromAngles(axes, a));
      EXPECT_LT((back - a).norm(), 1e-9) << axes << " " << a.transpose();
      const Eigen::Matrix3d R = RandomRotation(rng);
      EXPECT_LT((RotationFromAngles(axes, AnglesFromRotation(axes, R)) - R).norm(), 1e-9) << axes;
    }
    // Gimbal lock: the middle angle at +-90 degrees still reproduces the rotation.
    for (double mid : {kPi / 2, -kPi / 2}) {
      const Eigen::Matrix3d R = RotationFromAngles(axes, Eigen::Vector3d(0.4, mid, -0.9));
      EXPECT_LT((RotationFromAngles(axes, AnglesFromRotation(axes, R)) - R).norm(), 1e-9) << axes;
    }
  }
}

// One and two axes: the decomposition is the closest rotation of the DOF set (checked against a
// brute-force search) and exact for rotations inside the set.
TEST(JointRotation, RestrictedDecompositionIsClosest) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  for (const char* axes : {"X", "Y", "Z"}) {
    for (int t = 0; t < 200; ++t) {
      const double th = u(rng);
      EXPECT_NEAR(AnglesFromRotation(axes, RotationFromAngles(axes, Eigen::Vector3d(th, 0, 0)))[0], th, 1e-12);
      const Eigen::Matrix3d R = RandomRotation(rng);
      const Eigen::Vector3d a = AnglesFromRotation(axes, R);
      EXPECT_EQ(a[1], 0.0);
      const double best = Trace(axes, a, R);
      for (int k = 0; k < 720; ++k)
        EXPECT_LE(Trace(axes, Eigen::Vector3d(-kPi + k * kPi / 360, 0, 0), R), best + 1e-12);
    }
  }
  for (const char* axes : {"XY", "YX", "ZX", "YZ"}) {
    for (int t = 0; t < 40; ++t) {
      const Eigen::Vector3d in(u(rng), u(rng) * 0.45, 0);
      const Eigen::Matrix3d Rin = RotationFromAngles(axes, in);
      EXPECT_LT((RotationFromAngles(axes, AnglesFromRotation(axes, Rin)) - Rin).norm(), 1e-9) << axes;
      const Eigen::Matrix3d R = RandomRotation(rng);
      const Eigen::Vector3d a = AnglesFromRotation(axes, R);
      const double best = Trace(axes, a, R);
      for (int i = 0; i < 90; ++i)
        for (int j = 0; j < 90; ++j)
          EXPECT_LE(Trace(axes, Eigen::Vector3d(-kPi + i * kPi / 45, -kPi + j * kPi / 45, 0), R), best + 1e-9) << axes;
    }
  }
}

TEST(JointRotation, AngleBetweenMatchesAngleAxis) {
  std::mt19937 rng(3);
  for (int t = 0; t < 200; ++t) {
    const Eigen::Matrix3d A = RandomRotation(rng), B = RandomRotation(rng);
    EXPECT_NEAR(RotationAngleBetween(A, B), Eigen::AngleAxisd(A.transpose() * B).angle(), 1e-9);
  }
  const Eigen::Matrix3d A = RandomRotation(rng);
  EXPECT_NEAR(RotationAngleBetween(A, A), 0.0, 1e-12);
  EXPECT_NEAR(RotationAngleBetween(A, A * AxisRotation(1, 1e-7)), 1e-7, 1e-12);
}

TEST(JointRotation, WrapAngle) {
  EXPECT_NEAR(WrapAngle(3 * kPi / 2), -kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(-3 * kPi / 2), kPi / 2, 1e-12);
  EXPECT_NEAR(WrapAngle(kPi), kPi, 1e-12);
  EXPECT_NEAR(WrapAngle(0.25), 0.25, 1e-15);
}

}  // namespace
}  // namespace hullcap
