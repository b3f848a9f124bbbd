// The motion rotation of a joint about the axes of its fixed frame ("Hierarchical 3D Pose Estimation
// for Articulated Human Body Models from a Sequence of Volume Data", eq. 3:
// M_B = R_X(alpha) * R_Y(beta) * R_Z(gamma)).
//
// A joint's degrees of freedom are written as an axis string: the axes of its fixed frame it may
// turn about, in the order the elementary rotations compose, e.g. "XYZ" (3 DOF, the paper's order),
// "ZYX" (yaw, pitch, roll) or "Y" (a hinge). The motion rotation is
//     R = R_{axes[0]}(angles[0]) * R_{axes[1]}(angles[1]) * ...   (angles in radians)
// and it acts in the joint's fixed frame: parent_from_moving = parent_from_fixed * R.
#pragma once

#include <Eigen/Core>

#include <string>

namespace hullcap {

// True when `axes` is 1 to 3 distinct letters of "XYZ".
bool ValidJointAxes(const std::string& axes);
// 0, 1, 2 for 'X', 'Y', 'Z'.
int AxisIndex(char axis);

// Elementary rotation about X, Y or Z of the fixed frame by `angle` radians.
Eigen::Matrix3d AxisRotation(int axis_index, double angle);

// R = prod_k R_{axes[k]}(angles[k]). Entries of `angles` beyond axes.size() are ignored.
Eigen::Matrix3d RotationFromAngles(const std::string& axes, const Eigen::Vector3d& angles);

// The angles of the rotation in the joint's DOF set closest to R (largest trace(R_dof^T * R), i.e. the
// smallest rotation angle between them). For three axes this is the exact Euler/Tait-Bryan
// decomposition (middle angle in [-pi/2, pi/2]; at gimbal lock the last angle is set to 0 and
// RotationFromAngles still reproduces R). For one axis it is the twist of R about that axis in closed
// form; for two axes an alternating closed-form iteration. Unused entries are 0.
Eigen::Vector3d AnglesFromRotation(const std::string& axes, const Eigen::Matrix3d& R);

// The angle (radians, in [0, pi]) of the rotation A^T * B: the geodesic distance between rotations.
double RotationAngleBetween(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

// Wraps an angle to (-pi, pi].
double WrapAngle(double radians);

}  // namespace hullcap
