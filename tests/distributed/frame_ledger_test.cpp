#include "studio_app/distributed/frame_ledger.h"

#include "common/atomic_file.h"
#include "common/input_error.h"
#include "tests/distributed/test_dirs.h"

#include <gtest/gtest.h>

#include <filesystem>

namespace hullcap::distributed {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;

class LedgerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    task.stage = "carve";
    task.base_dir = dir.path();
    task.ledger_dir = dir / "hulls/frame_records";
    fs::create_directories(dir / "hulls");
    WriteFileAtomically(dir / "hulls/000007.occ", std::string("occupancy bytes"));
    WriteFileAtomically(dir / "hulls/000007.ply", std::string("mesh bytes"));
    outcome.status = FrameStatus::kFlagged;
    outcome.message = "frame 7: camera cam03 has no silhouette";
    outcome.record_json = R"({ "frame": 7, "volume_m3": 0.0625, "note": "ü \"quoted\"" })";
    outcome.outputs = {dir / "hulls/000007.occ", "hulls/000007.ply"};  // absolute and relative
  }
  std::string Check(const std::string& fp = "abc") {
    LedgerEntry e;
    return CheckLedgerEntry(task, 7, fp, &e);
  }
  ScratchDir dir{"ledger"};
  FrameTask task;
  FrameOutcome outcome;
};

TEST_F(LedgerTest, RoundTripKeepsEveryFieldAndStoresRelativePaths) {
  const LedgerEntry e = MakeLedgerEntry(task, 7, "abc", outcome);
  ASSERT_EQ(e.outputs.size(), 2u);
  EXPECT_EQ(e.outputs[0].path, "hulls/000007.occ");
  EXPECT_EQ(e.outputs[1].path, "hulls/000007.ply");
  EXPECT_EQ(e.outputs[0].size, 15u);
  const LedgerEntry back = ParseLedgerEntry(LedgerEntryToJson(e), "test");
  EXPECT_EQ(back.stage, "carve");
  EXPECT_EQ(back.frame, 7);
  EXPECT_EQ(back.status, FrameStatus::kFlagged);
  EXPECT_EQ(back.fingerprint, "abc");
  EXPECT_EQ(back.message, outcome.message);
  EXPECT_EQ(back.record_json, e.record_json);
  EXPECT_EQ(back.record_json, CanonicalJson(outcome.record_json, "x"));
  EXPECT_EQ(back.outputs[1].hash, e.outputs[1].hash);
}

TEST_F(LedgerTest, ValidUntilAnOutputOrTheFingerprintChanges) {
  EXPECT_EQ(Check(), "no record");
  WriteLedgerEntry(task.ledger_dir, MakeLedgerEntry(task, 7, "abc", outcome));
  EXPECT_EQ(Check(), "");
  EXPECT_EQ(Check("abd"), "inputs or options changed");
  // Same size, different bytes.
  WriteFileAtomically(dir / "hulls/000007.ply", std::string("mesh BYTES"));
  EXPECT_EQ(Check(), "output hulls/000007.ply changed");
  WriteFileAtomically(dir / "hulls/000007.ply", std::string("mesh bytes"));
  EXPECT_EQ(Check(), "");
  fs::remove(dir / "hulls/000007.occ");
  EXPECT_EQ(Check(), "output hulls/000007.occ is missing");
}

TEST_F(LedgerTest, ACutShortOrForeignRecordIsInvalid) {
  const std::string text = LedgerEntryToJson(MakeLedgerEntry(task, 7, "abc", outcome));
  fs::create_directories(task.ledger_dir);
  WriteFileAtomically(LedgerPath(task.ledger_dir, 7), text.substr(0, text.size() / 2));
  EXPECT_NE(Check().find("unreadable record"), std::string::npos);
  FrameTask other = task;
  other.stage = "key";
  WriteLedgerEntry(task.ledger_dir, MakeLedgerEntry(other, 7, "abc", outcome));
  EXPECT_EQ(Check(), "record of another stage or frame");
}

TEST_F(LedgerTest, SurvivesMovingTheSessionFolder) {
  WriteLedgerEntry(task.ledger_dir, MakeLedgerEntry(task, 7, "abc", outcome));
  ScratchDir moved("ledger_moved");
  fs::remove_all(moved.path());
  fs::rename(dir.path(), moved.path());
  FrameTask there = task;
  there.base_dir = moved.path();
  there.ledger_dir = moved / "hulls/frame_records";
  LedgerEntry e;
  EXPECT_EQ(CheckLedgerEntry(there, 7, "abc", &e), "");
  fs::rename(moved.path(), dir.path());
}

TEST_F(LedgerTest, MissingOutputOrBadRecordIsAnErrorNamingTheFile) {
  outcome.outputs.push_back(dir / "hulls/000007.obj");
  try {
    MakeLedgerEntry(task, 7, "abc", outcome);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("000007.obj"), std::string::npos) << e.what();
  }
  outcome.outputs.pop_back();
  outcome.record_json = "{\"frame\": 7,";
  EXPECT_THROW(MakeLedgerEntry(task, 7, "abc", outcome), InputError);
  EXPECT_THROW(ParseLedgerEntry(R"({"format":"hullcap-frame-record/1","stage":"carve"})", "f.json"), InputError);
  EXPECT_THROW(ParseLedgerEntry(R"({"format":"other"})", "f.json"), InputError);
}

}  // namespace
}  // namespace hullcap::distributed
