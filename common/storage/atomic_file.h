// Atomic file replacement for checkpoints and snapshots: readers see the old file or the new one,
// never a mix, whatever point a crash interrupts the write at. And a framed variant whose reader
// refuses a truncated or corrupt file with a Status.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

#include "common/core/status.h"
#include "common/storage/file_system.h"

namespace google::protobuf {
class MessageLite;
}

namespace mimic::storage {

struct AtomicFileOptions {
  int permissions = 0644;  // of the new file (0600 for secret keys)
  // fdatasync the data and fsync the directory. Only tests and benchmarks turn this off.
  bool sync = true;
};

// Replaces path by contents: writes "<path>.tmp", fdatasyncs it, renames it over path and fsyncs
// the directory. After a crash path holds its old contents or the new ones; a stale "<path>.tmp"
// may be left and is overwritten by the next call. On error path is untouched and the temporary
// file removed when the error came before the rename. REQUIRES one writer per path at a time.
Status ReplaceFileAtomically(const std::string& path, std::string_view contents,
                             const AtomicFileOptions& options = {},
                             FileSystem* fs = FileSystem::Default());

// Keeps the current contents of path under the new name kept_as, so that a later replacement of
// path (a rename over it) does not take them away: a hard link where the file system has them
// (FileSystem::LinkFile, no copy), else a copy written as ReplaceFileAtomically writes (streamed,
// not held in memory); then the directory is synced. kFailedPrecondition, nothing done, when
// kept_as exists. path itself is never written.
Status KeepFileAs(const std::string& path, const std::string& kept_as,
                  const AtomicFileOptions& options = {}, FileSystem* fs = FileSystem::Default());

// Replaces path atomically by a record file (record_file.h) tagged content that holds payload as
// its single frame. REQUIRES 1 <= payload.size() < 4 GiB.
Status WriteFramedFile(const std::string& path, uint32_t content, std::string_view payload,
                       const AtomicFileOptions& options = {},
                       FileSystem* fs = FileSystem::Default());
// WriteFramedFile of message's serialization.
Status WriteMessageFile(const std::string& path, uint32_t content,
                        const google::protobuf::MessageLite& message,
                        const AtomicFileOptions& options = {},
                        FileSystem* fs = FileSystem::Default());

// The payload of a file WriteFramedFile wrote. kNotFound when path does not exist; kCorruption
// when it is truncated, fails a checksum, or has bytes after the frame; kInvalidArgument when it
// holds other content (content kAnyContent accepts any). A frame above max_bytes is corruption.
Result<std::string> ReadFramedFile(const std::string& path, uint32_t content,
                                   uint32_t max_bytes = 1u << 30,
                                   FileSystem* fs = FileSystem::Default());

}  // namespace mimic::storage
