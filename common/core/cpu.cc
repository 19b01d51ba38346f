#include "common/core/cpu.h"

#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <thread>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#endif

#include "common/core/logging.h"

namespace mimic {
namespace {

#if defined(__x86_64__) || defined(__i386__)
// XCR0: which register states the OS saves on a context switch. No `xgetbv` intrinsic: it needs
// -mxsave, and this file is built for any x86-64.
uint64_t ReadXcr0() {
  uint32_t lo = 0, hi = 0;
  __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
  return (uint64_t{hi} << 32) | lo;
}

void ReadExtensions(CpuInfo* c) {
  unsigned a = 0, b = 0, cx = 0, d = 0;
  if (!__get_cpuid(1, &a, &b, &cx, &d)) return;
  const bool osxsave = (cx >> 27) & 1;
  const bool fma = (cx >> 12) & 1;
  if (!osxsave) return;  // no XGETBV: the OS saves no vector state beyond SSE
  const uint64_t xcr0 = ReadXcr0();
  const bool ymm = (xcr0 & 0x6) == 0x6;            // SSE and AVX state
  const bool zmm = (xcr0 & 0xE6) == 0xE6;          // plus opmask, ZMM0-15 upper halves, ZMM16-31
  const bool tiles = (xcr0 & 0x60000) == 0x60000;  // AMX tile config and data
  if (!__get_cpuid_count(7, 0, &a, &b, &cx, &d)) return;
  c->fma = ymm && fma;
  c->avx2 = ymm && ((b >> 5) & 1);
  c->avx512f = zmm && ((b >> 16) & 1);
  c->avx512dq = zmm && ((b >> 17) & 1);
  c->avx512bw = zmm && ((b >> 30) & 1);
  c->avx512vl = zmm && ((b >> 31) & 1);
  c->avx512vnni = zmm && ((cx >> 11) & 1);
  c->amx_bf16 = tiles && ((d >> 22) & 1);
  unsigned a1 = 0, b1 = 0, c1 = 0, d1 = 0;
  if (__get_cpuid_count(7, 1, &a1, &b1, &c1, &d1)) c->avx512bf16 = zmm && ((a1 >> 5) & 1);
}

std::string ReadBrand() {
  unsigned regs[12] = {};
  if (__get_cpuid_max(0x80000000, nullptr) < 0x80000004) return "unknown";
  for (unsigned leaf = 0; leaf < 3; ++leaf) {
    __get_cpuid(0x80000002 + leaf, &regs[4 * leaf], &regs[4 * leaf + 1], &regs[4 * leaf + 2],
                &regs[4 * leaf + 3]);
  }
  char text[sizeof regs + 1] = {};
  std::memcpy(text, regs, sizeof regs);
  std::string s(text);
  // Trim the padding some vendors put around the name.
  const size_t begin = s.find_first_not_of(' ');
  const size_t end = s.find_last_not_of(' ');
  return begin == std::string::npos ? "unknown" : s.substr(begin, end - begin + 1);
}
#endif

// Linux's name for the processor ("model name" in /proc/cpuinfo), which the benchmarks print too;
// a hypervisor may show a different CPUID brand string. Empty when there is none.
std::string ProcModelName() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("model name", 0) != 0) continue;
    const size_t colon = line.find(':');
    if (colon == std::string::npos) return "";
    const size_t begin = line.find_first_not_of(" \t", colon + 1);
    return begin == std::string::npos ? "" : line.substr(begin);
  }
  return "";
}

long SysconfOrZero(int name) {
  const long v = sysconf(name);
  return v > 0 ? v : 0;
}

CpuInfo Detect() {
  CpuInfo c;
#if defined(__x86_64__) || defined(__i386__)
  c.brand = ReadBrand();
  ReadExtensions(&c);
#endif
  c.model = ProcModelName();
  if (c.model.empty()) c.model = c.brand;
  const unsigned n = std::thread::hardware_concurrency();
  c.logical_cpus = n > 0 ? static_cast<int>(n) : 1;
  c.l1d_bytes = SysconfOrZero(_SC_LEVEL1_DCACHE_SIZE);
  c.l2_bytes = SysconfOrZero(_SC_LEVEL2_CACHE_SIZE);
  c.l3_bytes = SysconfOrZero(_SC_LEVEL3_CACHE_SIZE);
  return c;
}

}  // namespace

std::string CpuInfo::Flags() const {
  std::string s;
  auto add = [&](bool on, const char* name) {
    if (!on) return;
    if (!s.empty()) s += ' ';
    s += name;
  };
  add(avx2, "avx2");
  add(fma, "fma");
  add(avx512f, "avx512f");
  add(avx512bw, "avx512bw");
  add(avx512vl, "avx512vl");
  add(avx512dq, "avx512dq");
  add(avx512vnni, "avx512vnni");
  add(avx512bf16, "avx512bf16");
  add(amx_bf16, "amx-bf16");
  return s.empty() ? "none" : s;
}

const CpuInfo& ThisCpu() {
  static const CpuInfo cpu = Detect();
  return cpu;
}

std::string DescribeCpu(const CpuInfo& cpu) {
  // The names come from /proc and CPUID, so they go through LogValue like any read string.
  return "cpu=" + LogValue(cpu.model) + " cpu_brand=" + LogValue(cpu.brand) +
         " cpu_flags=" + LogValue(cpu.Flags()) +
         " logical_cpus=" + std::to_string(cpu.logical_cpus) +
         " l1d_kb=" + std::to_string(cpu.l1d_bytes / 1024) +
         " l2_kb=" + std::to_string(cpu.l2_bytes / 1024) +
         " l3_kb=" + std::to_string(cpu.l3_bytes / 1024);
}

}  // namespace mimic
