// Training throughput of the mimic networks (issue 4), and the machine's peak GEMM rate measured
// in the same run (the faster of mimic's own tiles on an L2-sized product and Eigen's large
// GEMM, beside the cores' FMA ceiling), so the share of peak training reaches is a same-run
// figure.
//
//   mimic-net-bench [--network unified|separated] [--batch 32] [--threads 2] [--seconds 3]
//                   [--repeats 5] [--peak]
//
// Data: 65536 random samples shaped like the torch peer's (58 features ~ N(0,1), random actions,
// parameters ~ 10 N(0,1)); no held-out split. Each repeat trains for --seconds after a warm-up;
// the figure is the median repeat. Heap allocations are counted over all timed steps.
#include <sys/resource.h>
#include <time.h>

#include <Eigen/Core>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "CLI/CLI.hpp"
#include "bench/load_average.h"
#include "common/core/cpu.h"
#include "common/core/rng.h"
#include "common/net/adadelta.h"
#include "common/net/bf16_inference.h"
#include "common/net/gemm.h"
#include "common/net/inference.h"
#include "common/net/int8_inference.h"
#include "common/net/kernels.h"
#include "common/net/loss.h"
#include "common/net/team.h"
#include "common/net/trainer.h"
#include "tests/net/malloc_counter.h"

namespace mimic::net {
namespace {

double Now() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

// CPU seconds used by this process (all threads).
double CpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

using bench::LoadAverage;

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

double Gaussian(Rng& rng) {
  // Sum of 12 uniforms minus 6: close enough to N(0, 1) for benchmark inputs.
  double s = 0.0;
  for (int i = 0; i < 12; ++i) s += rng.Uniform01();
  return s - 6.0;
}

void FillRandom(Dataset& data, uint64_t seed) {
  Rng rng(seed);
  std::vector<float> f(static_cast<size_t>(data.feature_size()));
  float p[kNumParams];
  while (data.size() < data.capacity()) {
    for (float& v : f) v = static_cast<float>(Gaussian(rng));
    for (float& v : p) v = static_cast<float>(10.0 * Gaussian(rng));
    const int a = static_cast<int>(rng.UniformInt(kNumActions));
    if (!data.Add(f.data(), a, p).ok()) std::abort();
  }
}

struct TrainFigure {
  double samples_per_s = 0.0;
  double gflops = 0.0;
  double allocs_per_step = 0.0;
  // CPU time the process got over wall time x threads: near 1 on a quiet machine, lower when
  // other processes took the cores (then the figure understates the code).
  double cpu_share = 0.0;
  // The training threads' waits for each other, over their training time, and the waits that
  // outlasted the spin and slept, per step (common/net/team.h).
  double wait_share = 0.0;
  double sleeps_per_step = 0.0;
  int64_t spin_ns = 0;
};

TrainFigure BenchTraining(NetworkKind kind, int batch, int threads, double seconds, int repeats) {
  NetworkSpec spec = kind == NetworkKind::kUnified
                         ? NetworkSpec::Unified(58, {1000, 512, 200, 64})
                         : NetworkSpec::Separated(58, {1000, 512, 200, 64});
  Dataset data(58, 65536);
  FillRandom(data, 7);
  TrainerOptions o;
  o.network = spec;
  o.batch_size = batch;
  o.threads = threads;
  o.holdout_fraction = 0.0;
  o.epochs = 0;
  auto trainer = Trainer::Create(o, &data);
  if (!trainer.ok()) {
    std::fprintf(stderr, "%s\n", trainer.status().ToString().c_str());
    std::exit(1);
  }
  Trainer& t = **trainer;
  // Warm up: caches, page faults, the first epoch's buffers.
  const double warm_until = Now() + 0.5;
  while (Now() < warm_until) (void)t.TrainSteps(20);

  std::vector<double> rates, shares;
  uint64_t allocs = 0, steps = 0;
  const TeamWaits waits_before = t.team_waits();
  double timed_s = 0.0;
  for (int r = 0; r < repeats; ++r) {
    const uint64_t samples0 = t.samples_seen();
    const uint64_t steps0 = t.steps();
    testing::StartCountingAllocations();
    const double cpu_start = CpuSeconds();
    const double start = Now();
    double now = start;
    while (now - start < seconds) {
      (void)t.TrainSteps(10);
      now = Now();
    }
    allocs += testing::StopCountingAllocations();
    shares.push_back((CpuSeconds() - cpu_start) / ((now - start) * threads));
    steps += t.steps() - steps0;
    timed_s += now - start;
    rates.push_back(static_cast<double>(t.samples_seen() - samples0) / (now - start));
  }
  TrainFigure f;
  f.samples_per_s = Median(rates);
  f.gflops = f.samples_per_s * TrainFlopsPerSample(spec) * 1e-9;
  f.allocs_per_step = static_cast<double>(allocs) / static_cast<double>(steps);
  f.cpu_share = Median(shares);
  const TeamWaits waits = t.team_waits();
  f.wait_share = (waits.seconds - waits_before.seconds) / (timed_s * threads);
  f.sleeps_per_step =
      static_cast<double>(waits.sleeps - waits_before.sleeps) / static_cast<double>(steps);
  f.spin_ns = t.team_spin_ns();
  return f;
}

// Single-state inference, one thread: InferenceNet::Act (exact), Bf16InferenceNet::Act (weights
// in bfloat16) and Int8InferenceNet::Act (hidden layers in int8) in calls per second and
// microseconds, batch-64 samples/s, and how often each fast path picks a different action than the
// exact one on Gaussian states (weights ~ N(0, 1/fan-in), so the logits are not all ~0).
void BenchInference(NetworkKind kind) {
  const NetworkSpec spec = kind == NetworkKind::kUnified
                               ? NetworkSpec::Unified(58, {1000, 512, 200, 64})
                               : NetworkSpec::Separated(58, {1000, 512, 200, 64});
  Result<Network> net = Network::Create(spec);
  if (!net.ok()) std::abort();
  Rng rng(3);
  net->InitGaussian(0.03f, rng);
  Bf16InferenceNet fast(*net);
  Int8InferenceNet int8(*net);
  InferenceNet inf = InferenceNet::FromNetwork(std::move(*net), {}, 64);
  std::vector<float> x(58 * 64);
  for (float& v : x) v = static_cast<float>(Gaussian(rng));
  std::vector<Decision> out(64);
  enum class Path { kExact, kBf16, kInt8 };
  auto rate = [&](int batch, Path path) {
    int calls = 0;
    const double start = Now();
    double now = start;
    while (now - start < 1.0) {
      for (int i = 0; i < 50; ++i) {
        if (path == Path::kBf16) {
          out[0] = fast.Act(x.data() + 58 * (i % 64));
        } else if (path == Path::kInt8) {
          out[0] = int8.Act(x.data() + 58 * (i % 64));
        } else if (batch == 1) {
          out[0] = inf.Act(x.data() + 58 * (i % 64));
        } else {
          inf.ActBatch(x.data(), batch, out.data());
        }
      }
      calls += 50;
      now = Now();
    }
    return calls * batch / (now - start);
  };
  int differ[2] = {0, 0};
  double max_param_diff[2] = {0, 0};
  constexpr int kStates = 2000;
  std::vector<float> s(58);
  for (int i = 0; i < kStates; ++i) {
    for (float& v : s) v = std::clamp(static_cast<float>(Gaussian(rng)) * 0.5f, -1.0f, 1.0f);
    const Decision a = inf.Act(s.data());
    const Decision fast_paths[2] = {fast.Act(s.data()), int8.Act(s.data())};
    for (int k = 0; k < 2; ++k) {
      const Decision& b = fast_paths[k];
      if (a.action != b.action) ++differ[k];
      for (int j = 0; j < kNumParams; ++j) {
        max_param_diff[k] =
            std::max(max_param_diff[k], static_cast<double>(std::fabs(a.params[j] - b.params[j])));
      }
    }
  }
  const double exact = rate(1, Path::kExact), bf16 = rate(1, Path::kBf16),
               int8_rate = rate(1, Path::kInt8), batch64 = rate(64, Path::kExact);
  std::printf(
      "inference network=%s threads=1 act_per_s=%.0f act_us=%.2f bf16_act_per_s=%.0f "
      "bf16_act_us=%.2f bf16_speedup=%.1f bf16_kernel=%s bf16_action_differs=%.4f "
      "bf16_max_param_diff=%.3g int8_act_per_s=%.0f int8_act_us=%.2f int8_speedup=%.1f "
      "int8_kernel=%s int8_weight_bytes=%zu int8_action_differs=%.4f int8_max_param_diff=%.3g "
      "batch64_samples_per_s=%.0f\n",
      kind == NetworkKind::kUnified ? "unified" : "separated", exact, 1e6 / exact, bf16, 1e6 / bf16,
      bf16 / exact, Bf16InferenceNet::Kernel(), static_cast<double>(differ[0]) / kStates,
      max_param_diff[0], int8_rate, 1e6 / int8_rate, int8_rate / exact, Int8InferenceNet::Kernel(),
      int8.weight_bytes(), static_cast<double>(differ[1]) / kStates, max_param_diff[1], batch64);
}

// CPU microseconds per call of each phase of a step, one thread (thread CPU time, so a busy
// machine inflates it less than wall time): where a step's time goes.
double ThreadCpuSeconds() {
  timespec ts;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

void BenchPhases(NetworkKind kind, int batch) {
  const NetworkSpec spec = kind == NetworkKind::kUnified
                               ? NetworkSpec::Unified(58, {1000, 512, 200, 64})
                               : NetworkSpec::Separated(58, {1000, 512, 200, 64});
  Result<Network> made = Network::Create(spec);
  if (!made.ok()) std::abort();
  Network& net = *made;
  Rng rng(3);
  net.InitGaussian(0.01f, rng);
  AdaDelta opt(net.layout(), AdaDeltaOptions{});
  Workspace ws(net, batch);
  for (int i = 0; i < 58 * batch; ++i) ws.input()[i] = static_cast<float>(Gaussian(rng));
  std::vector<uint8_t> actions(static_cast<size_t>(batch));
  std::vector<float> params(static_cast<size_t>(batch) * kNumParams);
  for (auto& a : actions) a = static_cast<uint8_t>(rng.UniformInt(kNumActions));
  for (float& p : params) p = static_cast<float>(10.0 * Gaussian(rng));
  FloatBuffer grads(net.layout().total_floats());
  auto time = [&](const char* name, auto&& fn) {
    fn();
    double best = 1e9;
    for (int r = 0; r < 5; ++r) {
      const double start = ThreadCpuSeconds();
      for (int i = 0; i < 20; ++i) fn();
      best = std::min(best, (ThreadCpuSeconds() - start) / 20);
    }
    std::printf("  %-22s %8.1f us\n", name, best * 1e6);
    return best;
  };
  std::printf("phases network=%s batch=%d threads=1 (best of 5, thread CPU time)\n",
              kind == NetworkKind::kUnified ? "unified" : "separated", batch);
  time("forward", [&] { Forward(net, ws, batch, Worker{}); });
  DualLoss(ws.outputs(), ws.output_layout(), actions.data(), params.data(), batch, LossOptions{},
           ws.d_outputs(), nullptr);
  time("backward (grads)", [&] { Backward(net, ws, batch, grads.data(), Worker{}); });
  time("adadelta (whole)", [&] { opt.UpdateRange(net.parameters(), grads.data(), 0, grads.size()); });
  const double step = time("train step (fused)", [&] {
    TrainStep(net, ws, batch, actions.data(), params.data(), LossOptions{}, opt, Worker{});
  });
  std::printf("  => %.0f samples per CPU second, %.1f GFLOP/s\n", batch / step,
              batch / step * TrainFlopsPerSample(spec) * 1e-9);
}

// The best of 3 timed runs of `seconds` each of fn() on every member of a team, in GFLOP/s
// (flops_per_member: what one call of fn does on one member).
template <typename Fn>
double TeamRate(Team& team, double flops_per_member, double seconds, Fn&& fn) {
  team.Run(fn);
  double best = 0.0;
  for (int r = 0; r < 3; ++r) {
    int runs = 0;
    const double start = Now();
    double now = start;
    while (now - start < seconds) {
      team.Run(fn);
      ++runs;
      now = Now();
    }
    best = std::max(best, flops_per_member * team.size() * runs / (now - start) * 1e-9);
  }
  return best;
}

#if defined(__x86_64__)
// 12 independent FMA chains on registers, `iters` times: the FMA ceiling of one core at a vector
// width. Each is compiled for its own extensions, so a portable build can run either.
__attribute__((target("avx512f"))) float FmaChains512(int iters) {
  __m512 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm512_set1_ps(1.0f + 1e-7f * i);
  const __m512 x = _mm512_set1_ps(0.9999999f), y = _mm512_set1_ps(1e-7f);
  for (int it = 0; it < iters; ++it) {
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i) acc[i] = _mm512_fmadd_ps(acc[i], x, y);
  }
  // Keep the chains live (GCC 12 warns falsely on _mm512_reduce_add_ps).
  alignas(64) float lanes[16];
  float s = 0.0f;
  for (int i = 0; i < 12; ++i) {
    _mm512_store_ps(lanes, acc[i]);
    s += lanes[i];
  }
  return s;
}

__attribute__((target("avx2,fma"))) float FmaChains256(int iters) {
  __m256 acc[12];
  for (int i = 0; i < 12; ++i) acc[i] = _mm256_set1_ps(1.0f + 1e-7f * i);
  const __m256 x = _mm256_set1_ps(0.9999999f), y = _mm256_set1_ps(1e-7f);
  for (int it = 0; it < iters; ++it) {
#pragma GCC unroll 12
    for (int i = 0; i < 12; ++i) acc[i] = _mm256_fmadd_ps(acc[i], x, y);
  }
  alignas(32) float lanes[8];
  float s = 0.0f;
  for (int i = 0; i < 12; ++i) {
    _mm256_store_ps(lanes, acc[i]);
    s += lanes[i % 8];
  }
  return s;
}
#endif

// The machine's peak rates on `threads` threads, measured in the same run as the training figure.
struct PeakRates {
  double kernel = 0.0;       // mimic's GEMM tiles (gemm.h), each thread its own L2-sized product
  double eigen = 0.0;        // Eigen's 2048 x 2048 GEMM, B's columns split among the threads
  // Independent FMAs on registers at the active GEMM path's width: 16 lanes for avx512, 8 for
  // avx2 (0: scalar, or not x86-64).
  double fma_ceiling = 0.0;
  double gemm() const { return std::max(kernel, eigen); }
};

PeakRates MeasurePeaks(int threads, double seconds) {
  Team team(threads);
  PeakRates p;
  {
    // 96 x 512 times 512 x 96 per thread: 384 KB of operands, resident in L2, the tile's best shape.
    constexpr int m = 96, k = 512, n = 96;
    std::vector<std::vector<float>> a(threads, std::vector<float>(m * k, 0.5f));
    std::vector<std::vector<float>> b(threads, std::vector<float>(k * n, 0.25f));
    std::vector<std::vector<float>> c(threads, std::vector<float>(m * n));
    auto gemm = [&](int member) {
      gemm::Operands ops;
      ops.m = m;
      ops.n = n;
      ops.k = k;
      ops.a = a[member].data();
      ops.lda = m;
      ops.b = b[member].data();
      ops.b_p = 1;
      ops.b_j = k;
      for (int i = 0; i < 20; ++i) gemm::MultiplyInto(ops, c[member].data(), m);
    };
    p.kernel = TeamRate(team, 20 * 2.0 * m * n * k, seconds, gemm);
  }
  {
    constexpr int n = 2048;
    Eigen::MatrixXf a = Eigen::MatrixXf::Random(n, n), b = Eigen::MatrixXf::Random(n, n);
    Eigen::MatrixXf c(n, n);
    auto gemm = [&](int member) {
      const int begin = n * member / threads, end = n * (member + 1) / threads;
      c.middleCols(begin, end - begin).noalias() = a * b.middleCols(begin, end - begin);
    };
    p.eigen = TeamRate(team, 2.0 * n * n * n / threads, seconds, gemm);
  }
#if defined(__x86_64__)
  const gemm::Path path = gemm::ActivePath();
  if (path != gemm::Path::kScalar) {
    constexpr int kIters = 1 << 20;
    std::vector<float> sink(static_cast<size_t>(threads));
    auto fma = [&](int member) {
      sink[member] = path == gemm::Path::kAvx512 ? FmaChains512(kIters) : FmaChains256(kIters);
    };
    const int lanes = path == gemm::Path::kAvx512 ? 16 : 8;
    p.fma_ceiling = TeamRate(team, 2.0 * lanes * 12 * kIters, seconds, fma);
  }
#endif
  return p;
}

}  // namespace
}  // namespace mimic::net

int main(int argc, char** argv) {
  using namespace mimic::net;
  CLI::App app{"mimic network training benchmark"};
  std::string network = "unified";
  int batch = 32, threads = 2, repeats = 5;
  double seconds = 3.0;
  bool peak = false, inference = false, phases = false;
  app.add_option("--network", network, "unified or separated")
      ->check(CLI::IsMember({"unified", "separated"}));
  app.add_option("--batch", batch, "minibatch size")->check(CLI::Range(1, 65536));
  app.add_option("--threads", threads, "training threads")->check(CLI::Range(1, 64));
  app.add_option("--seconds", seconds, "timed seconds per repeat");
  app.add_option("--repeats", repeats, "repeats (the median is reported)")
      ->check(CLI::Range(1, 99));
  app.add_flag("--peak", peak, "also measure the peak GEMM rate on --threads threads");
  app.add_flag("--inference", inference, "also measure single-state and batch inference");
  app.add_flag("--phases", phases, "also time each phase of a step on one thread");
  CLI11_PARSE(app, argc, argv);

  const NetworkKind kind = network == "unified" ? NetworkKind::kUnified : NetworkKind::kSeparated;
  const NetworkSpec spec = kind == NetworkKind::kUnified
                               ? NetworkSpec::Unified(58, {1000, 512, 200, 64})
                               : NetworkSpec::Separated(58, {1000, 512, 200, 64});
  // The CPU and the kernels measured (MIMIC_GEMM=avx2 measures the AVX2 GEMM on an AVX-512 CPU).
  std::printf("kernels %s %s\n", mimic::DescribeCpu(mimic::ThisCpu()).c_str(),
              DescribeKernels().c_str());
  const std::string load = LoadAverage();
  const TrainFigure f = BenchTraining(kind, batch, threads, seconds, repeats);
  std::printf(
      "mimic network=%s inputs=58 hidden=1000-512-200-64 batch=%d threads=%d "
      "samples_per_s=%.0f train_gflops=%.1f flops_per_sample=%.0f allocs_per_step=%.3f "
      "cpu_share=%.2f team_wait_share=%.3f team_sleeps_per_step=%.3f team_spin_us=%lld load=%s\n",
      network.c_str(), batch, threads, f.samples_per_s, f.gflops, TrainFlopsPerSample(spec),
      f.allocs_per_step, f.cpu_share, f.wait_share, f.sleeps_per_step,
      static_cast<long long>(f.spin_ns / 1000), load.c_str());
  if (peak) {
    const PeakRates p = MeasurePeaks(threads, 1.0);
    std::printf(
        "peak_gemm threads=%d gflops=%.1f kernel_gflops=%.1f eigen_gflops=%.1f share_of_peak=%.3f "
        "fma_ceiling_gflops=%.1f share_of_fma_ceiling=%.3f\n",
        threads, p.gemm(), p.kernel, p.eigen, f.gflops / p.gemm(), p.fma_ceiling,
        p.fma_ceiling > 0.0 ? f.gflops / p.fma_ceiling : 0.0);
  }
  if (inference) BenchInference(kind);
  if (phases) BenchPhases(kind, batch);
  return 0;
}
