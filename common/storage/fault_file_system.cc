#include "common/storage/fault_file_system.h"

#include <algorithm>

namespace mimic::storage {

class FaultInjectionFileSystem::File final : public WritableFile {
 public:
  File(FaultInjectionFileSystem* fs, std::unique_ptr<WritableFile> base)
      : fs_(fs), base_(std::move(base)) {}

  Status Append(std::string_view data) override {
    size_t partial = 0;
    if (fs_->NextAppendFails(&partial)) {
      if (partial > 0) MIMIC_RETURN_IF_ERROR(base_->Append(data.substr(0, partial)));
      return Status::IoError("injected write failure");
    }
    return base_->Append(data);
  }
  Status Sync() override {
    if (fs_->NextSyncFails()) return Status::IoError("injected fdatasync failure");
    return base_->Sync();
  }
  Status Truncate(uint64_t size) override {
    if (fs_->TruncateFails()) return Status::IoError("injected ftruncate failure");
    return base_->Truncate(size);
  }
  uint64_t Size() const override { return base_->Size(); }
  Status Close() override { return base_->Close(); }

 private:
  FaultInjectionFileSystem* fs_;
  std::unique_ptr<WritableFile> base_;
};

void FaultInjectionFileSystem::FailNthAppend(int n, size_t partial_bytes) {
  std::lock_guard<std::mutex> lock(mu_);
  fail_append_at_ = appends_ + std::max(n, 1);
  partial_bytes_ = partial_bytes;
}

void FaultInjectionFileSystem::FailNthSync(int n) {
  std::lock_guard<std::mutex> lock(mu_);
  fail_sync_at_ = syncs_ + std::max(n, 1);
}

void FaultInjectionFileSystem::set_fail_truncate(bool fail) {
  std::lock_guard<std::mutex> lock(mu_);
  fail_truncate_ = fail;
}

void FaultInjectionFileSystem::set_fail_rename(bool fail) {
  std::lock_guard<std::mutex> lock(mu_);
  fail_rename_ = fail;
}

void FaultInjectionFileSystem::set_no_links(bool no_links) {
  std::lock_guard<std::mutex> lock(mu_);
  no_links_ = no_links;
}

void FaultInjectionFileSystem::Reset() {
  std::lock_guard<std::mutex> lock(mu_);
  fail_append_at_ = 0;
  fail_sync_at_ = 0;
  fail_truncate_ = false;
  fail_rename_ = false;
  no_links_ = false;
}

int FaultInjectionFileSystem::appends() const {
  std::lock_guard<std::mutex> lock(mu_);
  return appends_;
}

int FaultInjectionFileSystem::syncs() const {
  std::lock_guard<std::mutex> lock(mu_);
  return syncs_;
}

bool FaultInjectionFileSystem::NextAppendFails(size_t* partial) {
  std::lock_guard<std::mutex> lock(mu_);
  ++appends_;
  if (appends_ != fail_append_at_) return false;
  fail_append_at_ = 0;
  *partial = partial_bytes_;
  return true;
}

bool FaultInjectionFileSystem::NextSyncFails() {
  std::lock_guard<std::mutex> lock(mu_);
  ++syncs_;
  if (syncs_ != fail_sync_at_) return false;
  fail_sync_at_ = 0;
  return true;
}

bool FaultInjectionFileSystem::TruncateFails() {
  std::lock_guard<std::mutex> lock(mu_);
  return fail_truncate_;
}

Result<std::unique_ptr<SequentialFile>> FaultInjectionFileSystem::NewSequentialFile(
    const std::string& path) {
  return base_->NewSequentialFile(path);
}

Result<std::unique_ptr<WritableFile>> FaultInjectionFileSystem::NewWritableFile(
    const std::string& path, int permissions) {
  auto f = base_->NewWritableFile(path, permissions);
  if (!f.ok()) return f.status();
  return std::unique_ptr<WritableFile>(new File(this, std::move(*f)));
}

Result<std::unique_ptr<WritableFile>> FaultInjectionFileSystem::ReopenWritableFile(
    const std::string& path) {
  auto f = base_->ReopenWritableFile(path);
  if (!f.ok()) return f.status();
  return std::unique_ptr<WritableFile>(new File(this, std::move(*f)));
}

Status FaultInjectionFileSystem::RenameFile(const std::string& from, const std::string& to) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (fail_rename_) return Status::IoError("injected rename failure");
  }
  return base_->RenameFile(from, to);
}

Status FaultInjectionFileSystem::LinkFile(const std::string& from, const std::string& to) {
  {
    std::lock_guard<std::mutex> lock(mu_);
    if (no_links_) return Status::Unimplemented("injected: no hard links");
  }
  return base_->LinkFile(from, to);
}

}  // namespace mimic::storage
