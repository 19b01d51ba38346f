#include "learner/huge_pages.h"

#include <unistd.h>

#include <cstdlib>

namespace mimic::learner {

void ReexecWithHugePageMalloc(char** argv) {
  if (std::getenv("GLIBC_TUNABLES") != nullptr) return;  // set by the user, or by the re-exec
  if (setenv("GLIBC_TUNABLES", "glibc.malloc.hugetlb=1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // Only reached when the exec failed: go on with ordinary pages.
}

}  // namespace mimic::learner
