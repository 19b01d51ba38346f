// JSON lines: one JSON object per line, the format of the reports the daemons keep for people and
// tools (the learner's train.jsonl and reports.jsonl, the evaluator's evaluations.jsonl). Written
// and read through the file-system seam. Appends are not fsynced: these files report on data
// (the dataset log and checkpoints hold it), and a reader skips a line torn by a crash.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "common/core/status.h"
#include "common/storage/file_system.h"

namespace mimic::storage {

// Appends record's one-line dump and "\n" to path, creating it when missing.
Status AppendJsonLine(const std::string& path, const nlohmann::json& record,
                      FileSystem* fs = FileSystem::Default());

struct JsonLine {
  std::string text;      // the line as stored, without its newline
  nlohmann::json value;  // an object
};
struct JsonLines {
  std::vector<JsonLine> lines;  // in file order
  int bad_lines = 0;  // lines that are not a JSON object (torn, garbage); empty lines are skipped
};

// Every line of path that is a JSON object. A missing file has none; an unreadable one is an error.
Result<JsonLines> ReadJsonLines(const std::string& path, FileSystem* fs = FileSystem::Default());

}  // namespace mimic::storage
