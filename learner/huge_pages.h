// Transparent huge pages for the learner's heap. The in-memory dataset grows by 4.7 MB chunks
// that are touched for the first time as tuples arrive; with 4 KiB pages that is one page fault
// per 14 tuples, the largest single cost of ingest in a VM. glibc's malloc backs its memory with
// transparent huge pages (the kernel's "madvise" mode) only when the environment says so before
// the process starts (GLIBC_TUNABLES=glibc.malloc.hugetlb=1, glibc >= 2.35), so mimic-learner
// re-executes itself once with that set. Measured: about 30% less CPU per ingested tuple
// (docs/BENCHMARKS.md, "Learner ingest").
#pragma once

namespace mimic::learner {

// When GLIBC_TUNABLES is unset: sets it to glibc.malloc.hugetlb=1 and execv's /proc/self/exe with
// argv (does not return on success). Otherwise, or when the exec fails, returns and the process
// goes on as it is. Call first thing in main, before any thread starts.
void ReexecWithHugePageMalloc(char** argv);

}  // namespace mimic::learner
