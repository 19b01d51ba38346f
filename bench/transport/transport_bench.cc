// Dataset log ingest speed (issue 5). 66-float transitions (the paper's 1v0 feature vector with
// T = O = 0 is 58 floats; 66 is the 1v1 keeper task's 58 + 8O).
//
//   BM_DatasetLogCommit/N     AppendBatch of N records: serialize, frame, CRC, write, fdatasync
//   BM_RawWriteSync/N         the peer: pwrite + fdatasync of the same bytes, pre-serialized
//                             (the floor the file system sets; log/raw is the log's overhead)
//   BM_IngestLoopback         4 actor threads -> DEALER/ROUTER over TCP loopback -> decode ->
//                             Stage -> one Commit per drained group -> Ack; actors keep 4 batches
//                             of 512 in flight (what the learner's ingest path costs end to end)
//   BM_OpenLog/damaged:0|1    DatasetLog::Open of an 80 MB log (245,760 records), intact or with
//                             one bit flipped in its middle (the scan, the rewrite of the kept
//                             records, the original kept beside it), as the learner's restart
//
// Files go to $MIMIC_BENCH_DIR (default /tmp), which should be on the disk the learner uses.
// Run: build-tr/bench/transport/transport_bench --benchmark_counters_tabular=true
#include <benchmark/benchmark.h>
#include <fcntl.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include "common/storage/dataset_log.h"
#include "common/transport/zmq_socket.h"
#include "proto/codec.h"

namespace mimic::transport {
namespace {

constexpr int kFeatures = 66;

std::string BenchDir() {
  const char* dir = std::getenv("MIMIC_BENCH_DIR");
  std::string base = dir != nullptr ? dir : "/tmp";
  std::string path = base + "/mimic-transport-bench-" + std::to_string(getpid());
  std::filesystem::create_directories(path);
  return path;
}

proto::TransitionBatch MakeBatch(uint64_t actor, uint64_t sequence, int n) {
  proto::TransitionBatch b;
  b.set_schema_version(proto::kSchemaVersion);
  b.set_actor_id(actor);
  b.set_sequence(sequence);
  for (int i = 0; i < n; ++i) {
    proto::Transition* t = b.add_transitions();
    t->set_schema_version(proto::kSchemaVersion);
    for (int f = 0; f < kFeatures; ++f)
      t->add_features(static_cast<float>((i * 7 + f) % 200) / 100 - 1);
    t->set_profile(proto::FEATURE_PROFILE_PAPER);
    t->set_action(static_cast<proto::ActionType>(i % 4));
    for (int p = 0; p < 6; ++p) t->add_params(static_cast<float>(i + p));
    t->set_actor_id(actor);
    t->set_trial_id(sequence * 10 + static_cast<uint64_t>(i) / 100);
    t->set_step(static_cast<uint32_t>(i % 100));
    t->set_teacher(proto::TEACHER_DETERMINISTIC);
    t->set_task(proto::TASK_KEEPER);
  }
  return b;
}

void BM_DatasetLogCommit(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string dir = BenchDir();
  const std::string path = dir + "/dataset.log";
  std::filesystem::remove(path);
  auto log = storage::DatasetLog::Open(path, {}, nullptr);
  if (!log.ok()) {
    state.SkipWithError(log.status().ToString().c_str());
    return;
  }
  proto::TransitionBatch batch = MakeBatch(1, 1, n);
  uint64_t sequence = 0;
  const uint64_t start_bytes = (*log)->size_bytes();
  for (auto _ : state) {
    batch.set_sequence(++sequence);
    Status s = (*log)->AppendBatch(batch);
    if (!s.ok()) {
      state.SkipWithError(s.ToString().c_str());
      break;
    }
  }
  const double bytes = static_cast<double>((*log)->size_bytes() - start_bytes);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * n);
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
  state.counters["bytes_per_record"] = bytes / static_cast<double>(state.iterations() * n);
  state.counters["records_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate);
  log->reset();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DatasetLogCommit)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096)->UseRealTime();

void BM_RawWriteSync(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const std::string dir = BenchDir();
  const std::string path = dir + "/raw.bin";
  // The same bytes the log writes for one commit, serialized once up front.
  proto::TransitionBatch batch = MakeBatch(1, 1, n);
  std::string bytes;
  proto::DatasetRecord r;
  r.set_schema_version(proto::kSchemaVersion);
  for (const auto& t : batch.transitions()) {
    *r.mutable_transition() = t;
    r.set_index(1000000);
    std::string one = r.SerializeAsString();
    bytes += std::string(8, '\0') + one;
  }
  int fd = open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  off_t offset = 0;
  for (auto _ : state) {
    if (pwrite(fd, bytes.data(), bytes.size(), offset) != static_cast<ssize_t>(bytes.size()) ||
        fdatasync(fd) != 0) {
      state.SkipWithError("write failed");
      break;
    }
    offset += static_cast<off_t>(bytes.size());
  }
  close(fd);
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * n);
  state.SetBytesProcessed(static_cast<int64_t>(offset));
  state.counters["records_per_s"] =
      benchmark::Counter(static_cast<double>(state.iterations() * n), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_RawWriteSync)->Arg(64)->Arg(256)->Arg(1024)->Arg(4096)->UseRealTime();

// One actor: keeps `window` batches in flight and resends nothing (the loopback does not lose).
void RunActor(Context& ctx, const std::string& endpoint, uint64_t actor, int batches,
              int batch_size, int window, std::atomic<bool>* failed) {
  SocketOptions o;
  o.routing_id = "actor-" + std::to_string(actor);
  auto dealer = Socket::Create(ctx, SocketType::kDealer, o);
  if (!dealer.ok() || !dealer->Connect(endpoint).ok()) {
    failed->store(true);
    return;
  }
  proto::ActorToLearner msg;
  *msg.mutable_batch() = MakeBatch(actor, 1, batch_size);
  proto::LearnerToActor ack;
  int sent = 0;
  int acked = 0;
  while (acked < batches && !failed->load()) {
    while (sent < batches && sent - acked < window) {
      msg.mutable_batch()->set_sequence(static_cast<uint64_t>(++sent));
      std::string bytes;
      if (!Encode(msg, &bytes).ok()) failed->store(true);
      Message m;
      m.Add(std::move(bytes));
      auto ok = dealer->Send(m, Wait::kBlock);
      if (!ok.ok() || !*ok) failed->store(true);
    }
    auto in = dealer->Recv(std::chrono::milliseconds(5000));
    if (!in.ok() || !in->has_value() || !DecodeInto((**in).frame(0), &ack).ok() ||
        !ack.ack().accepted()) {
      failed->store(true);
      return;
    }
    ++acked;
  }
}

constexpr int kActors = 4;
constexpr int kBatchSize = 512;
constexpr int kBatchesPerActor = 100;
constexpr int kWindow = 4;

// One run of the learner's ingest loop against kActors actor threads; the log's record count.
Result<uint64_t> IngestOnce(const std::string& path) {
  std::filesystem::remove(path);
  auto log = storage::DatasetLog::Open(path, {}, nullptr);
  if (!log.ok()) return log.status();
  Context ctx;
  auto router = Socket::Create(ctx, SocketType::kRouter);
  if (!router.ok()) return router.status();
  MIMIC_RETURN_IF_ERROR(router->Bind("tcp://127.0.0.1:*"));
  const std::string endpoint = *router->LastEndpoint();
  std::atomic<bool> failed{false};
  std::vector<std::thread> actors;
  for (int a = 1; a <= kActors; ++a) {
    actors.emplace_back(RunActor, std::ref(ctx), endpoint, static_cast<uint64_t>(a),
                        kBatchesPerActor, kBatchSize, kWindow, &failed);
  }
  proto::ActorToLearner in;
  proto::LearnerToActor ack;
  ack.mutable_ack()->set_schema_version(proto::kSchemaVersion);
  ack.mutable_ack()->set_accepted(true);
  struct Pending {
    std::string routing_id;
    uint64_t actor, sequence;
  };
  std::vector<Pending> pending;
  Status status;
  int acked = 0;
  Poller poller;
  poller.Add(*router);
  while (status.ok() && acked < kActors * kBatchesPerActor && !failed.load()) {
    auto ready = poller.Wait(std::chrono::milliseconds(100));
    if (!ready.ok()) status = ready.status();
    // Drain what has arrived, commit it with one fdatasync, then acknowledge all of it.
    while (status.ok() && pending.size() < 64) {
      auto m = router->Recv(Wait::kDontWait);
      if (!m.ok()) status = m.status();
      if (!m.ok() || !m->has_value()) break;
      const Message& msg = **m;
      status = DecodeInto(msg.frame(1), &in);
      if (status.ok()) status = (*log)->Stage(in.batch());
      pending.push_back({std::string(msg.frame(0)), in.batch().actor_id(), in.batch().sequence()});
    }
    if (status.ok()) status = (*log)->Commit();
    for (const Pending& p : pending) {
      if (!status.ok()) break;
      ack.mutable_ack()->set_actor_id(p.actor);
      ack.mutable_ack()->set_sequence(p.sequence);
      ack.mutable_ack()->set_dataset_size((*log)->record_count());
      std::string bytes;
      status = Encode(ack, &bytes);
      if (status.ok()) status = router->Send({p.routing_id, bytes}, Wait::kBlock).status();
      ++acked;
    }
    pending.clear();
  }
  if (!status.ok()) failed.store(true);
  for (auto& t : actors) t.join();
  MIMIC_RETURN_IF_ERROR(status);
  if (failed.load()) return Status::Unavailable("an actor failed");
  return (*log)->record_count();
}

void BM_IngestLoopback(benchmark::State& state) {
  const std::string dir = BenchDir();
  int64_t transitions = 0;
  for (auto _ : state) {
    auto n = IngestOnce(dir + "/ingest.log");
    if (!n.ok()) {
      state.SkipWithError(n.status().ToString().c_str());
      break;
    }
    transitions += static_cast<int64_t>(*n);
  }
  state.SetItemsProcessed(transitions);
  state.counters["transitions_per_s"] =
      benchmark::Counter(static_cast<double>(transitions), benchmark::Counter::kIsRate);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_IngestLoopback)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

void BM_OpenLog(benchmark::State& state) {
  const bool damaged = state.range(0) != 0;
  const std::string dir = BenchDir();
  const std::string path = dir + "/dataset.log";
  storage::DatasetLogOptions options;
  options.fsync = false;  // writing the 80 MB is not what is measured
  {
    auto log = storage::DatasetLog::Open(path, options, nullptr);
    if (!log.ok()) {
      state.SkipWithError(log.status().ToString().c_str());
      return;
    }
    proto::TransitionBatch batch = MakeBatch(1, 1, 4096);
    for (uint64_t s = 1; s <= 60; ++s) {
      batch.set_sequence(s);
      if (Status st = (*log)->AppendBatch(batch); !st.ok()) {
        state.SkipWithError(st.ToString().c_str());
        return;
      }
    }
  }
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  if (damaged) bytes[bytes.size() / 2] ^= 0x10;
  uint64_t records = 0, lost = 0;
  for (auto _ : state) {
    state.PauseTiming();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    {
      std::ofstream out(path, std::ios::binary);
      out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    }
    state.ResumeTiming();
    auto log = storage::DatasetLog::Open(path, storage::DatasetLogOptions{}, nullptr);
    if (!log.ok()) {
      state.SkipWithError(log.status().ToString().c_str());
      break;
    }
    records = (*log)->recovery().records;
    lost = (*log)->recovery().lost_records;
  }
  state.counters["file_mb"] = static_cast<double>(bytes.size()) / 1e6;
  state.counters["records"] = static_cast<double>(records);
  state.counters["lost_records"] = static_cast<double>(lost);
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_OpenLog)
    ->Arg(0)
    ->Arg(1)
    ->ArgName("damaged")
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(3);

}  // namespace
}  // namespace mimic::transport

int main(int argc, char** argv) {
  spdlog::set_level(spdlog::level::off);  // the log's lines would break the table
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
