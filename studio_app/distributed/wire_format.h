// Byte encoding of what ranks send each other: frame records (with their work-unit index) and rank
// statistics. Little-endian fixed-width integers and length-prefixed strings; every rank of a job
// runs the same build, so no versioning is needed.
#pragma once

#include "studio_app/distributed/frame_runner.h"

#include <string>
#include <utility>
#include <vector>

namespace hullcap::distributed {

using UnitRecord = std::pair<int, FrameRecord>;  // work-unit index, record

std::string EncodeUnitRecords(const std::vector<UnitRecord>& records);
// Throws std::runtime_error when the bytes are cut short or malformed.
std::vector<UnitRecord> DecodeUnitRecords(const std::string& bytes);

std::string EncodeRankStats(const RankStats& stats);
RankStats DecodeRankStats(const std::string& bytes);

std::string EncodeInts(const std::vector<int>& values);
std::vector<int> DecodeInts(const std::string& bytes);

}  // namespace hullcap::distributed
