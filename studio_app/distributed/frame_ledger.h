// The frame ledger: one completion record per frame, <ledger_dir>/<frame, 6 digits>.json, format
// "hullcap-frame-record/1" (docs/formats.md, "Frame records"). It is written by the process that
// computed the frame, atomically and only after all the frame's outputs were written, so a run that
// dies (a rank killed, a node lost) leaves every recorded frame complete and every unrecorded frame
// to be computed again. A record is valid for a later run when it parses, names the same stage and
// frame, carries the same input fingerprint, and every listed output still exists with the recorded
// size and content hash.
#pragma once

#include "studio_app/distributed/frame_task.h"

#include <cstdint>
#include <string>
#include <vector>

namespace hullcap::distributed {

struct LedgerOutput {
  std::string path;        // relative to the task's base folder when inside it, else absolute
  std::uint64_t size = 0;  // bytes
  std::string hash;        // HexDigest(HashBytes(content))
};

struct LedgerEntry {
  std::string stage;
  int frame = 0;
  FrameStatus status = FrameStatus::kOk;  // kOk or kFlagged
  std::string fingerprint;
  std::vector<LedgerOutput> outputs;
  std::string message;
  std::string record_json = "{}";  // canonical (compact) JSON text
};

std::string LedgerPath(const std::string& ledger_dir, int frame);

// The entry for a frame just computed: hashes every output. Throws InputError naming the frame and
// the file when an output is missing, or when the record is not valid JSON.
LedgerEntry MakeLedgerEntry(const FrameTask& task, int frame, const std::string& fingerprint,
                            const FrameOutcome& outcome);
// Writes the entry atomically (creating the folder); throws InputError naming the file.
void WriteLedgerEntry(const std::string& ledger_dir, const LedgerEntry& entry);

std::string LedgerEntryToJson(const LedgerEntry& entry);
// Throws InputError naming `source` and the field.
LedgerEntry ParseLedgerEntry(const std::string& text, const std::string& source);

// Reads and validates a frame's entry for the given fingerprint. Returns an empty string and fills
// *entry when it is valid, else the reason in a few words ("no record", "inputs or options changed",
// "output hulls/000012.occ changed", ...).
std::string CheckLedgerEntry(const FrameTask& task, int frame, const std::string& fingerprint, LedgerEntry* entry);

// Parses JSON text and prints it compactly (the form records are stored and merged in); throws
// InputError naming `source` when the text is not JSON.
std::string CanonicalJson(const std::string& text, const std::string& source);

}  // namespace hullcap::distributed
