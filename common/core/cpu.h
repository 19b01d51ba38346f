// What the running processor is: its name, the vector extensions it and the operating system
// support, its core count and cache sizes. Read once (CPUID and sysconf) so code can choose
// kernels and block sizes for the CPU it runs on rather than the one it was built on, and so every
// daemon and benchmark can say in its log which CPU it measured.
//
// Thread safety: ThisCpu() may be called from any thread; the first call fills it.
#pragma once

#include <string>

namespace mimic {

struct CpuInfo {
  std::string model = "unknown";  // Linux's "model name", else the CPUID brand string
  std::string brand = "unknown";  // the CPUID brand string (a VM may name itself here)
  // Usable extensions: the CPU has them and the OS saves their registers (XGETBV).
  bool avx2 = false;
  bool fma = false;
  bool avx512f = false;
  bool avx512bw = false;
  bool avx512vl = false;
  bool avx512dq = false;
  bool avx512vnni = false;
  bool avx512bf16 = false;
  bool amx_bf16 = false;  // the CPU has it; Linux also needs a per-process permission to use it
  int logical_cpus = 1;   // online
  long l1d_bytes = 0;     // per core; 0 when the system does not say
  long l2_bytes = 0;
  long l3_bytes = 0;

  // AVX-512 with the subsets the kernels use (F, BW, VL, DQ).
  bool has_avx512() const { return avx512f && avx512bw && avx512vl && avx512dq; }
  bool has_avx2_fma() const { return avx2 && fma; }
  // The usable extensions, space-separated, e.g. "avx2 fma avx512f avx512bw".
  std::string Flags() const;
};

const CpuInfo& ThisCpu();

// The same facts as one log-ready string of key=value pairs, each value through LogValue:
// cpu="AMD EPYC 9B45" cpu_brand=".." cpu_flags="avx2 fma ..." logical_cpus=2 l1d_kb=48 l2_kb=1024
// l3_kb=32768
std::string DescribeCpu(const CpuInfo& cpu);

}  // namespace mimic
