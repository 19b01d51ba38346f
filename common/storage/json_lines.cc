#include "common/storage/json_lines.h"

namespace mimic::storage {

Status AppendJsonLine(const std::string& path, const nlohmann::json& record, FileSystem* fs) {
  const Status exists = fs->FileExists(path);
  if (!exists.ok() && exists.code() != Status::Code::kNotFound) return exists;
  auto file = exists.ok() ? fs->ReopenWritableFile(path) : fs->NewWritableFile(path);
  if (!file.ok()) return file.status();
  MIMIC_RETURN_IF_ERROR((*file)->Append(record.dump() + "\n"));
  return (*file)->Close();
}

Result<JsonLines> ReadJsonLines(const std::string& path, FileSystem* fs) {
  JsonLines out;
  auto text = ReadFileToString(fs, path);
  if (text.status().code() == Status::Code::kNotFound) return out;
  if (!text.ok()) return text.status();
  size_t begin = 0;
  while (begin < text->size()) {
    size_t end = text->find('\n', begin);
    if (end == std::string::npos) end = text->size();
    std::string line = text->substr(begin, end - begin);
    begin = end + 1;
    if (line.empty()) continue;
    nlohmann::json value = nlohmann::json::parse(line, nullptr, /*allow_exceptions=*/false);
    if (value.is_discarded() || !value.is_object()) {
      ++out.bad_lines;
      continue;
    }
    out.lines.push_back({std::move(line), std::move(value)});
  }
  return out;
}

}  // namespace mimic::storage
