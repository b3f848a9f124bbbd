#include "studio_app/distributed/frame_ledger.h"

#include "common/atomic_file.h"
#include "common/json_integer.h"
#include "common/input_error.h"
#include "session/session_layout.h"
#include "common/fingerprint.h"

#include <nlohmann/json.hpp>

#include <cstdio>
#include <filesystem>
#include <system_error>

namespace hullcap::distributed {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {
constexpr const char* kFormat = "hullcap-frame-record/1";

std::string StripSlashes(std::string dir) {
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  return dir;
}

// The stored form of an output path: relative to the base folder when inside it.
std::string StoredPath(const std::string& base_dir, const std::string& path) {
  const std::string base = StripSlashes(base_dir);
  if (!base.empty() && path.size() > base.size() && path.compare(0, base.size(), base) == 0 && path[base.size()] == '/')
    return path.substr(base.size() + 1);
  return path;
}

std::string ResolvedPath(const std::string& base_dir, const std::string& stored) {
  if (stored.empty() || stored.front() == '/' || base_dir.empty()) return stored;
  return StripSlashes(base_dir) + "/" + stored;
}

FrameStatus ParseStatus(const std::string& s, const std::string& source) {
  if (s == "ok") return FrameStatus::kOk;
  if (s == "flagged") return FrameStatus::kFlagged;
  throw InputError(source + ": field 'status' must be \"ok\" or \"flagged\", not \"" + s + "\"");
}
}  // namespace

std::string LedgerPath(const std::string& ledger_dir, int frame) {
  return StripSlashes(ledger_dir) + "/" + FrameName(frame) + ".json";
}

std::string CanonicalJson(const std::string& text, const std::string& source) {
  try {
    return json::parse(text).dump();
  } catch (const json::exception& e) {
    throw InputError(source + " is not valid JSON: " + e.what());
  }
}

LedgerEntry MakeLedgerEntry(const FrameTask& task, int frame, const std::string& fingerprint,
                            const FrameOutcome& outcome) {
  LedgerEntry e;
  e.stage = task.stage;
  e.frame = frame;
  e.status = outcome.status == FrameStatus::kFlagged ? FrameStatus::kFlagged : FrameStatus::kOk;
  e.fingerprint = fingerprint;
  e.message = outcome.message;
  e.record_json = CanonicalJson(outcome.record_json, task.stage + " record of frame " + std::to_string(frame));
  for (const std::string& out : outcome.outputs) {
    const std::string path = ResolvedPath(task.base_dir, out);
    const FileDigest d = DigestFile(path);
    if (!d.exists)
      throw InputError(task.stage + " frame " + std::to_string(frame) + ": its output '" + path +
                       "' is missing after the frame was computed");
    e.outputs.push_back({StoredPath(task.base_dir, path), d.size, HexDigest(d.hash)});
  }
  return e;
}

std::string LedgerEntryToJson(const LedgerEntry& e) {
  json j;
  j["format"] = kFormat;
  j["stage"] = e.stage;
  j["frame"] = e.frame;
  j["status"] = ToString(e.status);
  j["fingerprint"] = e.fingerprint;
  json outs = json::array();
  for (const LedgerOutput& o : e.outputs) outs.push_back({{"path", o.path}, {"size", o.size}, {"hash", o.hash}});
  j["outputs"] = std::move(outs);
  j["message"] = e.message;
  j["record"] = json::parse(e.record_json);
  return j.dump(1) + "\n";
}

LedgerEntry ParseLedgerEntry(const std::string& text, const std::string& source) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& ex) {
    throw InputError(source + " is not valid JSON (a frame record cut short?): " + ex.what());
  }
  try {
    if (!j.is_object() || j.value("format", "") != kFormat)
      throw InputError(source + ": field 'format' must be \"" + std::string(kFormat) + "\"");
    LedgerEntry e;
    e.stage = j.at("stage").get<std::string>();
    e.frame = JsonInteger<int>(j.at("frame"), source + ": field 'frame'");
    e.status = ParseStatus(j.at("status").get<std::string>(), source);
    e.fingerprint = j.at("fingerprint").get<std::string>();
    for (const json& o : j.at("outputs"))
      e.outputs.push_back({o.at("path").get<std::string>(), JsonInteger<std::uint64_t>(o.at("size"), source + ": field 'outputs[].size'"), o.at("hash").get<std::string>()});
    e.message = j.value("message", "");
    e.record_json = j.at("record").dump();
    return e;
  } catch (const json::exception& ex) {
    throw InputError(source + ": a field is missing or has the wrong type: " + ex.what());
  }
}

void WriteLedgerEntry(const std::string& ledger_dir, const LedgerEntry& entry) {
  std::error_code ec;
  fs::create_directories(ledger_dir, ec);
  if (ec) throw InputError("cannot create the frame record folder '" + ledger_dir + "': " + ec.message());
  WriteFileAtomically(LedgerPath(ledger_dir, entry.frame), LedgerEntryToJson(entry));
}

std::string CheckLedgerEntry(const FrameTask& task, int frame, const std::string& fingerprint, LedgerEntry* entry) {
  if (task.ledger_dir.empty()) return "no frame records kept";
  const std::string path = LedgerPath(task.ledger_dir, frame);
  std::error_code ec;
  if (!fs::exists(path, ec)) return "no record";
  LedgerEntry e;
  try {
    e = ParseLedgerEntry(ReadFile(path), path);
  } catch (const InputError& ex) {
    return std::string("unreadable record: ") + ex.what();
  }
  if (e.stage != task.stage || e.frame != frame) return "record of another stage or frame";
  if (e.fingerprint != fingerprint) return "inputs or options changed";
  for (const LedgerOutput& o : e.outputs) {
    const FileDigest d = DigestFile(ResolvedPath(task.base_dir, o.path));
    if (!d.exists) return "output " + o.path + " is missing";
    if (d.size != o.size || HexDigest(d.hash) != o.hash) return "output " + o.path + " changed";
  }
  if (entry) *entry = std::move(e);
  return "";
}

}  // namespace hullcap::distributed
