// An FileSystem for tests that fails on purpose. It wraps another FileSystem (normally
// FileSystem::Default()) and makes a chosen write, sync, truncate or rename fail, so a test can
// check that the caller returns a Status and leaves its files valid. A failing write can first put
// part of its data in the file, as a full disk or a crash mid-write does.
//
// Thread safety: thread-safe.
#pragma once

#include <cstddef>
#include <mutex>

#include "common/storage/file_system.h"

namespace mimic::storage {

class FaultInjectionFileSystem final : public FileSystem {
 public:
  explicit FaultInjectionFileSystem(FileSystem* base = FileSystem::Default()) : base_(base) {}

  // The n-th WritableFile::Append from now (n >= 1) fails once with kIoError, after writing its
  // first partial_bytes bytes.
  void FailNthAppend(int n, size_t partial_bytes = 0);
  // The n-th WritableFile::Sync from now fails once with kIoError.
  void FailNthSync(int n);
  // While set, every WritableFile::Truncate / RenameFile fails with kIoError.
  void set_fail_truncate(bool fail);
  void set_fail_rename(bool fail);
  // While set, LinkFile answers kUnimplemented, as a file system without hard links does.
  void set_no_links(bool no_links);
  // Clears every planned fault.
  void Reset();
  // Calls seen since construction.
  int appends() const;
  int syncs() const;

  // FileSystem
  Result<std::unique_ptr<SequentialFile>> NewSequentialFile(const std::string& path) override;
  Result<std::unique_ptr<WritableFile>> NewWritableFile(const std::string& path,
                                                        int permissions) override;
  Result<std::unique_ptr<WritableFile>> ReopenWritableFile(const std::string& path) override;
  Result<uint64_t> FileSize(const std::string& path) override { return base_->FileSize(path); }
  Status FileExists(const std::string& path) override { return base_->FileExists(path); }
  Status RemoveFile(const std::string& path) override { return base_->RemoveFile(path); }
  Status RenameFile(const std::string& from, const std::string& to) override;
  Status LinkFile(const std::string& from, const std::string& to) override;
  Status SyncDir(const std::string& dir) override { return base_->SyncDir(dir); }
  Status CreateDirs(const std::string& dir) override { return base_->CreateDirs(dir); }
  Result<std::unique_ptr<FileLock>> LockFile(const std::string& path) override {
    return base_->LockFile(path);
  }

 private:
  class File;
  // Counts one call; true when it is the one to fail.
  bool NextAppendFails(size_t* partial);
  bool NextSyncFails();
  bool TruncateFails();

  FileSystem* base_;
  mutable std::mutex mu_;
  int appends_ = 0;
  int syncs_ = 0;
  int fail_append_at_ = 0;  // the appends_ value that fails; 0: none
  size_t partial_bytes_ = 0;
  int fail_sync_at_ = 0;
  bool fail_truncate_ = false;
  bool fail_rename_ = false;
  bool no_links_ = false;
};

}  // namespace mimic::storage
