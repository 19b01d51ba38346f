// What ThisCpu() reads against what Linux reports in /proc/cpuinfo (the kernel lists an extension
// only when the CPU has it and the kernel saves its state), and the log line.
#include "common/core/cpu.h"

#include <gtest/gtest.h>

#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "common/core/logging.h"

namespace mimic {
namespace {

// The first processor's flags and model name, or empty when there is no /proc/cpuinfo.
struct ProcCpu {
  std::set<std::string> flags;
  std::string model;
};

ProcCpu ReadProcCpuinfo() {
  ProcCpu p;
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = line.substr(0, colon);
    key.erase(key.find_last_not_of(" \t") + 1);
    const std::string value = colon + 2 <= line.size() ? line.substr(colon + 2) : "";
    if (key == "model name" && p.model.empty()) p.model = value;
    if (key == "flags" && p.flags.empty()) {
      std::istringstream words(value);
      for (std::string w; words >> w;) p.flags.insert(w);
    }
  }
  return p;
}

TEST(CpuTest, ExtensionsAgreeWithProcCpuinfo) {
  const CpuInfo& cpu = ThisCpu();
  const ProcCpu proc = ReadProcCpuinfo();
#if !defined(__x86_64__)
  GTEST_SKIP() << "CPUID is read on x86-64 only";
#endif
  if (proc.flags.empty()) GTEST_SKIP() << "no /proc/cpuinfo flags here";
  EXPECT_EQ(cpu.avx2, proc.flags.count("avx2") == 1);
  EXPECT_EQ(cpu.fma, proc.flags.count("fma") == 1);
  EXPECT_EQ(cpu.avx512f, proc.flags.count("avx512f") == 1);
  EXPECT_EQ(cpu.avx512bw, proc.flags.count("avx512bw") == 1);
  EXPECT_EQ(cpu.avx512vl, proc.flags.count("avx512vl") == 1);
  EXPECT_EQ(cpu.avx512dq, proc.flags.count("avx512dq") == 1);
  EXPECT_EQ(cpu.avx512vnni, proc.flags.count("avx512_vnni") == 1);
  EXPECT_EQ(cpu.avx512bf16, proc.flags.count("avx512_bf16") == 1);
  if (!proc.model.empty()) {
    EXPECT_EQ(cpu.model, proc.model);
  }
  EXPECT_NE(cpu.brand, "unknown");
  // Every CPU with AVX-512 also has AVX2 and FMA; the kernels rely on it.
  if (cpu.has_avx512()) {
    EXPECT_TRUE(cpu.has_avx2_fma());
  }
}

TEST(CpuTest, CoresCachesAndTheLogLine) {
  const CpuInfo& cpu = ThisCpu();
  EXPECT_EQ(cpu.logical_cpus, static_cast<int>(std::thread::hardware_concurrency()));
  EXPECT_GE(cpu.l2_bytes, 0);
  const std::string line = DescribeCpu(cpu);
  EXPECT_EQ(line.rfind("cpu=" + LogValue(cpu.model) + " cpu_brand=" + LogValue(cpu.brand) +
                           " cpu_flags=" + LogValue(cpu.Flags()) + " ",
                       0),
            0)
      << line;
  // A name with a quote or a newline stays one token of one line.
  CpuInfo odd;
  odd.model = "Evil\" cpu_flags=\"avx512f\nlevel=error";
  const std::string odd_line = DescribeCpu(odd);
  EXPECT_EQ(odd_line.find('\n'), std::string::npos) << odd_line;
  EXPECT_EQ(odd_line.rfind("cpu=" + LogValue(odd.model) + " ", 0), 0) << odd_line;
  EXPECT_NE(line.find(" l2_kb=" + std::to_string(cpu.l2_bytes / 1024)), std::string::npos);
  CpuInfo none;
  EXPECT_EQ(none.Flags(), "none");
  none.avx2 = none.fma = true;
  EXPECT_EQ(none.Flags(), "avx2 fma");
  EXPECT_TRUE(none.has_avx2_fma());
  EXPECT_FALSE(none.has_avx512());
}

}  // namespace
}  // namespace mimic
