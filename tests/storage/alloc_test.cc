// Staging and committing a batch costs a constant number of heap allocations, not one per record:
// a separate binary, because it replaces the global operator new to count.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "common/storage/dataset_log.h"
#include "tests/testing/files.h"
#include "tests/testing/status.h"

namespace {
std::atomic<long> g_allocations{0};
}

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace mimic::storage {
namespace {

TEST(DatasetLogAllocations, StageAndCommitDoNotAllocatePerRecord) {
  test::TempDir dir;
  DatasetLogOptions options;
  options.fsync = false;  // counting allocations, not waiting for the disk
  auto log = DatasetLog::Open(dir.File("dataset.log"), options, nullptr);
  ASSERT_OK(log);
  proto::TransitionBatch batch = test::MakeBatch(1, 1, 256);
  ASSERT_OK((*log)->AppendBatch(batch));  // warm-up: buffers and the cursor exist now
  for (uint64_t sequence = 2; sequence <= 4; ++sequence) {
    batch.set_sequence(sequence);
    const long before = g_allocations.load();
    ASSERT_OK((*log)->Stage(batch));
    ASSERT_OK((*log)->Commit());
    EXPECT_LE(g_allocations.load() - before, 2) << "sequence " << sequence;  // the staged cursor
  }
  EXPECT_EQ((*log)->record_count(), 4u * 256u);
}

}  // namespace
}  // namespace mimic::storage
