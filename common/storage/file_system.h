// The file-system seam (LevelDB's Env idea): every file the daemons write, and the files they
// read back, go through a FileSystem, so tests can inject a failing write or fsync
// (FaultInjectionFileSystem in fault_file_system.h) and check that the caller gets a Status and
// the file stays valid. FileSystem::Default() is POSIX.
//
// Thread safety: FileSystem implementations are thread-safe. A file object is used by one thread
// at a time.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>

#include "common/core/status.h"

namespace mimic::storage {

// Reads a file front to back.
class SequentialFile {
 public:
  virtual ~SequentialFile() = default;
  // Reads up to n bytes into scratch; returns how many were read, 0 only at end of file.
  virtual Result<size_t> Read(char* scratch, size_t n) = 0;
};

// Writes a file at an explicit end position (no O_APPEND), so a rollback by Truncate is exact.
class WritableFile {
 public:
  virtual ~WritableFile() = default;
  // Writes all of data at the current end. On error some prefix of data may have reached the
  // file; the caller rolls back with Truncate.
  virtual Status Append(std::string_view data) = 0;
  // fdatasync: the data and the size are durable when this returns OK.
  virtual Status Sync() = 0;
  // Cuts (or extends with zeros) the file to size and continues appending there.
  virtual Status Truncate(uint64_t size) = 0;
  // The end position the next Append writes at.
  virtual uint64_t Size() const = 0;
  // Idempotent; the destructor closes too (ignoring errors).
  virtual Status Close() = 0;
};

// An advisory exclusive lock, released by destruction.
class FileLock {
 public:
  virtual ~FileLock() = default;
};

class FileSystem {
 public:
  virtual ~FileSystem() = default;
  // The POSIX environment (a process-wide object that is never destroyed).
  static FileSystem* Default();

  virtual Result<std::unique_ptr<SequentialFile>> NewSequentialFile(const std::string& path) = 0;
  // Creates path or truncates it to zero bytes. permissions apply when the file is created.
  virtual Result<std::unique_ptr<WritableFile>> NewWritableFile(const std::string& path,
                                                                int permissions = 0644) = 0;
  // Opens an existing file for writing at its current end.
  virtual Result<std::unique_ptr<WritableFile>> ReopenWritableFile(const std::string& path) = 0;
  virtual Result<uint64_t> FileSize(const std::string& path) = 0;
  // kNotFound when path does not exist.
  virtual Status FileExists(const std::string& path) = 0;
  virtual Status RemoveFile(const std::string& path) = 0;
  // rename(2): atomically replaces to when both are in the same file system.
  virtual Status RenameFile(const std::string& from, const std::string& to) = 0;
  // link(2): gives the file at from a second name to (same file system; to must not exist), so
  // a later rename over from keeps the old contents under to without copying them.
  // kUnimplemented where the file system has no hard links (the default); callers copy instead.
  virtual Status LinkFile(const std::string& from, const std::string& to);
  // fsyncs a directory so a create or rename inside it is durable.
  virtual Status SyncDir(const std::string& dir) = 0;
  // mkdir -p: creates dir and its missing parents; OK when it exists already.
  virtual Status CreateDirs(const std::string& dir) = 0;
  // flock(LOCK_EX | LOCK_NB) on path, which must exist; kFailedPrecondition when another open
  // file (this process or another) holds it.
  virtual Result<std::unique_ptr<FileLock>> LockFile(const std::string& path) = 0;
};

// The directory part of path ("." when it has none).
std::string DirName(const std::string& path);

// Reads the whole file through fs.
Result<std::string> ReadFileToString(FileSystem* fs, const std::string& path);

}  // namespace mimic::storage
