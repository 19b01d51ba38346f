// Learner ingest throughput (issue 5 item 8): an in-process mimic-learner (learner::Learner, the
// same code as the daemon) and N actor-like senders, each its own thread and DEALER over TCP
// loopback, saying Hello and then delivering TransitionBatches with sequences 1, 2, 3, ... and a
// window of unacknowledged batches, as mimic-actor does. Every batch is validated, deduped,
// group-committed to the dataset log with fdatasync, added to the in-memory dataset and
// acknowledged; the clock runs from the first send to the last Ack. Senders encode their batches
// before the clock starts (encoding is the actor's cost, on the actor's machine).
//
// Training is off (--min-samples above the stream) unless --train, which runs the paper's network
// on the same two cores at the same time.
//
// It also reports what the learner's resident memory grew by per stored tuple (VmRSS after the
// last Ack and the dataset's last copy, minus before the first send): the figure behind the
// default --capacity (learner/capacity.h).
//
//   build-learner/bench/learner/learner_ingest_bench --senders 4 --batches 100 --runs 3
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "learner/huge_pages.h"
#include "learner/learner.h"
#include "proto/codec.h"

using namespace mimic;

namespace {

struct Load {
  int senders = 4;
  int batches = 100;  // per sender
  int batch_size = 512;
  int window = 8;
  bool keeper = true;  // 66 features (the larger input)
};

// Sender `actor`'s encoded ActorToLearner messages: batch s has sequence s + 1.
std::vector<std::string> EncodeStream(uint64_t actor, const Load& load, int features) {
  std::vector<std::string> out;
  proto::ActorToLearner m;
  proto::TransitionBatch& b = *m.mutable_batch();
  b.set_schema_version(proto::kSchemaVersion);
  b.set_actor_id(actor);
  for (int i = 0; i < load.batch_size; ++i) {
    proto::Transition* t = b.add_transitions();
    t->set_schema_version(proto::kSchemaVersion);
    for (int f = 0; f < features; ++f) t->add_features(std::sin(0.37f * (i + 3 * f)));
    t->set_profile(proto::FEATURE_PROFILE_PAPER);
    t->set_action(static_cast<proto::ActionType>(i % 4));
    for (float p : {60.0f, 10.0f, -30.0f, 0.0f, 90.0f, 5.0f}) t->add_params(p);
    t->set_actor_id(actor);
    t->set_step(static_cast<uint32_t>(i % 100));
    t->set_teacher(proto::TEACHER_STOCHASTIC);
    t->set_task(load.keeper ? proto::TASK_KEEPER : proto::TASK_EMPTY_GOAL);
  }
  for (int s = 0; s < load.batches; ++s) {
    b.set_sequence(static_cast<uint64_t>(s) + 1);
    for (auto& t : *b.mutable_transitions()) t.set_trial_id(static_cast<uint64_t>(s));
    std::string bytes;
    if (!proto::Encode(m, &bytes).ok()) std::abort();
    out.push_back(std::move(bytes));
  }
  return out;
}

// One sender: Hello, then the stream with `window` batches in flight. False on any failure.
bool Send(transport::Context& context, const std::string& endpoint, uint64_t actor,
          const std::vector<std::string>& stream, int window, std::atomic<int>* ready,
          const std::atomic<bool>& go) {
  auto dealer = transport::Socket::Create(context, transport::SocketType::kDealer);
  if (!dealer.ok() || !dealer->Connect(endpoint).ok()) return false;
  proto::ActorToLearner hello;
  hello.mutable_hello()->set_schema_version(proto::kSchemaVersion);
  hello.mutable_hello()->set_actor_id(actor);
  hello.mutable_hello()->set_role("bench");
  std::string bytes;
  if (!proto::Encode(hello, &bytes).ok()) return false;
  if (!dealer->Send({bytes}, transport::Wait::kBlock).ok()) return false;
  proto::LearnerToActor ack;
  auto recv_ack = [&] {
    auto in = dealer->Recv(std::chrono::milliseconds(10000));
    return in.ok() && in->has_value() && proto::DecodeInto((**in).frame(0), &ack).ok() &&
           ack.ack().accepted();
  };
  if (!recv_ack()) return false;
  ready->fetch_add(1);
  while (!go.load()) std::this_thread::yield();
  size_t sent = 0, acked = 0;
  while (acked < stream.size()) {
    while (sent < stream.size() && sent - acked < static_cast<size_t>(window)) {
      auto ok = dealer->Send({stream[sent]}, transport::Wait::kBlock);
      if (!ok.ok() || !*ok) return false;
      ++sent;
    }
    if (!recv_ack()) return false;
    ++acked;
  }
  return true;
}

struct RunResult {
  uint64_t tuples = 0;
  double seconds = 0;
  learner::IngestCounters counters;
  int64_t rss_growth = 0;  // bytes
};

// This process's resident set (VmRSS), in bytes; 0 when /proc does not say.
int64_t ResidentBytes() {
  std::ifstream status("/proc/self/status");
  for (std::string key; status >> key;) {
    if (key == "VmRSS:") {
      int64_t kib = 0;
      status >> kib;
      return kib * 1024;
    }
    status.ignore(1 << 20, '\n');
  }
  return 0;
}

Result<RunResult> RunOnce(const std::string& dir, const Load& load, bool train) {
  std::filesystem::remove_all(dir);
  learner::LearnerOptions o;
  o.dir = dir;
  o.ingest_endpoint = "tcp://127.0.0.1:*";
  o.publish_endpoint = "tcp://127.0.0.1:*";
  o.reports_endpoint = "";
  o.task = load.keeper ? env::Task::kKeeper : env::Task::kEmptyGoal;
  o.min_samples = train ? 10000 : UINT64_MAX;
  o.epochs = 0;
  o.threads = 1;
  o.capacity = 20'000'000;
  o.stats_every_s = 0;
  auto l = learner::Learner::Open(o);
  if (!l.ok()) return l.status();
  learner::Learner& learner = **l;
  const int features = o.Features().Size();
  std::vector<std::vector<std::string>> streams;
  for (int a = 1; a <= load.senders; ++a) streams.push_back(EncodeStream(a, load, features));
  learner.Start();

  transport::Context context;
  std::atomic<int> ready{0};
  std::atomic<bool> go{false};
  std::atomic<int> failures{0};
  std::vector<std::thread> senders;
  for (int a = 1; a <= load.senders; ++a) {
    senders.emplace_back([&, a] {
      if (!Send(context, learner.ingest_endpoint(), static_cast<uint64_t>(a), streams[a - 1],
                load.window, &ready, go)) {
        failures.fetch_add(1);
        ready.fetch_add(1);
      }
    });
  }
  while (ready.load() < load.senders) std::this_thread::yield();
  const int64_t rss_before = ResidentBytes();
  const auto start = std::chrono::steady_clock::now();
  go.store(true);
  for (auto& t : senders) t.join();
  const auto end = std::chrono::steady_clock::now();
  RunResult r;
  r.seconds = std::chrono::duration<double>(end - start).count();
  r.counters = learner.counters();
  r.tuples = r.counters.tuples;
  MIMIC_RETURN_IF_ERROR(learner.Stop());  // the dataset holds every stored tuple now
  r.rss_growth = ResidentBytes() - rss_before;
  if (failures.load() > 0) return Status::Unavailable("a sender failed");
  std::filesystem::remove_all(dir);
  return r;
}

}  // namespace

int main(int argc, char** argv) {
  // The heap as mimic-learner runs with it (learner/huge_pages.h); GLIBC_TUNABLES= (empty)
  // measures ordinary pages.
  learner::ReexecWithHugePageMalloc(argv);
  CLI::App app{"learner ingest throughput: N senders over TCP loopback, fsync, acks"};
  Load load;
  int runs = 3;
  bool train = false;
  const char* env_dir = std::getenv("MIMIC_BENCH_DIR");
  std::string dir = std::string(env_dir != nullptr ? env_dir : "/tmp") + "/mimic-learner-bench-" +
                    std::to_string(getpid());
  app.add_option("--senders", load.senders, "actor-like senders (threads)")->capture_default_str();
  app.add_option("--batches", load.batches, "batches per sender")->capture_default_str();
  app.add_option("--batch-size", load.batch_size, "transitions per batch")->capture_default_str();
  app.add_option("--window", load.window, "unacknowledged batches per sender")->capture_default_str();
  app.add_option("--runs", runs, "repetitions")->capture_default_str();
  app.add_flag("--train", train, "train the paper's network at the same time");
  std::string task = "keeper";
  app.add_option("--task", task, "keeper (66 features) | empty-goal (58)")->capture_default_str();
  app.add_option("--dir", dir, "state folder (on the disk under test)")->capture_default_str();
  CLI11_PARSE(app, argc, argv);
  if (task != "keeper" && task != "empty-goal") {
    std::fprintf(stderr, "--task: keeper or empty-goal\n");
    return 2;
  }
  load.keeper = task == "keeper";
  spdlog::set_level(spdlog::level::warn);

  std::vector<double> rates;
  for (int run = 1; run <= runs; ++run) {
    auto r = RunOnce(dir, load, train);
    if (!r.ok()) {
      std::fprintf(stderr, "run %d: %s\n", run, r.status().ToString().c_str());
      return 1;
    }
    const double rate = static_cast<double>(r->tuples) / r->seconds;
    rates.push_back(rate);
    std::printf(
        "run=%d tuples=%llu seconds=%.3f tuples_per_s=%.0f commits=%llu "
        "batches_per_commit=%.1f rss_growth_bytes_per_tuple=%.0f\n",
        run, static_cast<unsigned long long>(r->tuples), r->seconds, rate,
        static_cast<unsigned long long>(r->counters.commits),
        static_cast<double>(r->counters.batches) /
            static_cast<double>(std::max<uint64_t>(r->counters.commits, 1)),
        static_cast<double>(r->rss_growth) / static_cast<double>(r->tuples));
  }
  std::sort(rates.begin(), rates.end());
  std::printf("senders=%d batch_size=%d window=%d features=%d train=%d median_tuples_per_s=%.0f "
              "best_tuples_per_s=%.0f\n",
              load.senders, load.batch_size, load.window, load.keeper ? 66 : 58, train ? 1 : 0,
              rates[rates.size() / 2], rates.back());
  return 0;
}
