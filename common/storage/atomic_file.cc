#include "common/storage/atomic_file.h"

#include <google/protobuf/message_lite.h>

#include "common/storage/record_file.h"

namespace mimic::storage {

Status ReplaceFileAtomically(const std::string& path, std::string_view contents,
                             const AtomicFileOptions& options, FileSystem* fs) {
  const std::string tmp = path + ".tmp";
  Status s;
  {
    auto file = fs->NewWritableFile(tmp, options.permissions);
    if (!file.ok()) return file.status();
    s = (*file)->Append(contents);
    if (s.ok() && options.sync) s = (*file)->Sync();
    Status closed = (*file)->Close();
    if (s.ok()) s = closed;
  }
  if (s.ok()) s = fs->RenameFile(tmp, path);
  if (!s.ok()) {
    fs->RemoveFile(tmp);  // best effort: a stale temporary is harmless
    return s;
  }
  if (options.sync) return fs->SyncDir(DirName(path));
  return Status::Ok();
}

namespace {

// Streams from into a new file at to (no sync, no rename).
Status CopyContents(const std::string& from, const std::string& to, int permissions, bool sync,
                    FileSystem* fs) {
  auto in = fs->NewSequentialFile(from);
  if (!in.ok()) return in.status();
  auto out = fs->NewWritableFile(to, permissions);
  if (!out.ok()) return out.status();
  std::string chunk(1u << 20, '\0');
  while (true) {
    auto n = (*in)->Read(chunk.data(), chunk.size());
    if (!n.ok()) return n.status();
    if (*n == 0) break;
    MIMIC_RETURN_IF_ERROR((*out)->Append(std::string_view(chunk.data(), *n)));
  }
  if (sync) MIMIC_RETURN_IF_ERROR((*out)->Sync());
  return (*out)->Close();
}

}  // namespace

Status KeepFileAs(const std::string& path, const std::string& kept_as,
                  const AtomicFileOptions& options, FileSystem* fs) {
  const Status exists = fs->FileExists(kept_as);
  if (exists.ok()) return Status::FailedPrecondition(kept_as + " exists already");
  if (exists.code() != Status::Code::kNotFound) return exists;
  Status linked = fs->LinkFile(path, kept_as);
  if (!linked.ok()) {
    if (linked.code() != Status::Code::kUnimplemented) return linked;
    // No hard links here: a whole copy, complete under its name or not there at all.
    const std::string tmp = kept_as + ".tmp";
    Status s = CopyContents(path, tmp, options.permissions, options.sync, fs);
    if (s.ok()) s = fs->RenameFile(tmp, kept_as);
    if (!s.ok()) {
      fs->RemoveFile(tmp);  // best effort
      return s;
    }
  }
  if (options.sync) return fs->SyncDir(DirName(kept_as));
  return Status::Ok();
}

Status WriteFramedFile(const std::string& path, uint32_t content, std::string_view payload,
                       const AtomicFileOptions& options, FileSystem* fs) {
  if (payload.empty() || payload.size() > UINT32_MAX) {
    return Status::InvalidArgument("framed file " + path + ": payload of " +
                                   std::to_string(payload.size()) + " bytes (must be 1..2^32-1)");
  }
  std::string bytes = EncodeFileHeader(content);
  bytes.reserve(bytes.size() + kFrameHeaderBytes + payload.size());
  AppendFrame(payload, &bytes);
  return ReplaceFileAtomically(path, bytes, options, fs);
}

Status WriteMessageFile(const std::string& path, uint32_t content,
                        const google::protobuf::MessageLite& message,
                        const AtomicFileOptions& options, FileSystem* fs) {
  std::string payload;
  if (!message.SerializeToString(&payload)) {
    return Status::InvalidArgument("cannot serialize " + message.GetTypeName() + " for " + path);
  }
  return WriteFramedFile(path, content, payload, options, fs);
}

Result<std::string> ReadFramedFile(const std::string& path, uint32_t content, uint32_t max_bytes,
                                   FileSystem* fs) {
  RecordFileOptions options;
  options.content = content;
  options.max_record_bytes = max_bytes;
  auto reader = RecordReader::Open(path, options, fs);
  if (!reader.ok()) return reader.status();
  std::string_view payload;
  auto got = (*reader)->Next(&payload);
  if (!got.ok()) return got.status();
  if (!*got) {
    Status why = (*reader)->stop_status();
    if (why.ok()) return Status::Corruption(path + ": framed file holds no record");
    return why;
  }
  // A file written whole holds its frame right after the header: anything skipped before it is
  // damage (a resynchronising reader found a later frame).
  if (!(*reader)->skipped().empty()) {
    const DamagedRange& d = (*reader)->skipped().front();
    return Status::Corruption(path + ": damaged bytes " + std::to_string(d.offset) + " to " +
                              std::to_string(d.offset + d.bytes) + " before its record (" +
                              d.reason + ")");
  }
  std::string out(payload);
  const uint64_t record_end = (*reader)->valid_bytes();
  std::string_view extra;
  got = (*reader)->Next(&extra);
  if (!got.ok()) return got.status();
  if (*got || (*reader)->stop() != ReadStop::kEndOfFile) {
    return Status::Corruption(path + ": unexpected bytes after the record at offset " +
                              std::to_string(record_end));
  }
  return out;
}

}  // namespace mimic::storage
