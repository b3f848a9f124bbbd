// The PLY and PCD header checks that run before OpenMesh and PCL see a file.
#include "carve/point_file_header.h"

#include <gtest/gtest.h>

namespace hullcap {
namespace {

const std::string kPlyHead =
    "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
    "element face 1\nproperty list uchar int vertex_indices\nend_header\n";

TEST(PointFileHeader, AcceptsSoundPly) {
  EXPECT_EQ(PlyHeaderProblem(kPlyHead + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "");
}

TEST(PointFileHeader, RefusesPlyClaimsTheDataCannotHold) {
  // A face claiming 2^31 indices (OpenMesh would size a vector by it).
  EXPECT_NE(PlyHeaderProblem(kPlyHead + "0 0 0\n1 0 0\n0 1 0\n2147483648 0 1 2\n"), "");
  EXPECT_NE(PlyHeaderProblem(kPlyHead + "0 0 0\n1 0 0\n0 1 0\n300000 0 1 2\n"), "");
  // More vertices than bytes.
  std::string many = kPlyHead;
  many.replace(many.find("vertex 3"), 8, "vertex 3000000");
  EXPECT_NE(PlyHeaderProblem(many + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "");
  // A format version OpenMesh loops on, an element without a count, no end_header.
  std::string version = kPlyHead;
  version.replace(version.find("1.0"), 3, "1e--1");
  EXPECT_NE(PlyHeaderProblem(version + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n"), "");
  EXPECT_NE(PlyHeaderProblem("ply\nformat ascii 1.0\nelement ver3\nproperty float x\nend_header\n0\n"), "");
  EXPECT_NE(PlyHeaderProblem("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n"), "");
}

TEST(PointFileHeader, PcdNeedsEveryEntryInOrderAndTheBytesItClaims) {
  const std::string head = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 2\nHEIGHT 1\n"
                           "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 2\nDATA ascii\n";
  EXPECT_EQ(PcdHeaderProblem(head + "0 0 0\n1 2 3\n"), "");
  EXPECT_NE(PcdHeaderProblem(head + "0 0 0\n"), "");  // 2 points claimed, 1 there
  std::string no_size = head;
  no_size.erase(no_size.find("SIZE"), 11);
  EXPECT_NE(PcdHeaderProblem(no_size + "0 0 0\n1 2 3\n"), "");
  std::string mismatch = head;
  mismatch.replace(mismatch.find("POINTS 2"), 8, "POINTS 7");
  EXPECT_NE(PcdHeaderProblem(mismatch + "0 0 0\n1 2 3\n"), "");
}

}  // namespace
}  // namespace hullcap
