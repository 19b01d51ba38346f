// Writes the binary seeds of the envelope and storage fuzzers: one encoded message of each type
// the codec knows, and record files as mimic writes them (a dataset log with commits and an
// torn tail, a recorded stream, a checkpoint file). The committed seeds under corpus/ came
// from it; bench/fuzz/run.sh runs it again so the seeds follow the current formats.
//   fuzz_seeds OUT_DIR      (writes OUT_DIR/envelope/ and OUT_DIR/storage/)
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "common/storage/atomic_file.h"
#include "common/storage/dataset_log.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"

using namespace mimic;

namespace {

proto::Transition MakeTransition(uint64_t actor, uint64_t trial, uint32_t step) {
  proto::Transition t;
  t.set_schema_version(proto::kSchemaVersion);
  for (int f = 0; f < 4; ++f) t.add_features(0.25f * static_cast<float>(f) - 0.5f);
  t.set_profile(proto::FEATURE_PROFILE_PAPER);
  t.set_action(proto::ActionType(step % 4));
  for (int p = 0; p < 6; ++p) t.add_params(10.0f * static_cast<float>(p));
  t.set_actor_id(actor);
  t.set_trial_id(trial);
  t.set_step(step);
  t.set_teacher(proto::TEACHER_STOCHASTIC);
  t.set_task(proto::TASK_EMPTY_GOAL);
  return t;
}

proto::TransitionBatch MakeBatch(uint64_t actor, uint64_t sequence, int n) {
  proto::TransitionBatch b;
  b.set_schema_version(proto::kSchemaVersion);
  b.set_actor_id(actor);
  b.set_sequence(sequence);
  for (int i = 0; i < n; ++i) *b.add_transitions() = MakeTransition(actor, sequence, i);
  proto::TrialEnd* end = b.add_trial_ends();
  end->set_schema_version(proto::kSchemaVersion);
  end->set_actor_id(actor);
  end->set_trial_id(sequence);
  end->set_status(proto::TRIAL_GOAL);
  end->set_steps(n);
  return b;
}

proto::WeightSnapshot MakeSnapshot() {
  proto::WeightSnapshot s;
  s.set_schema_version(proto::kSchemaVersion);
  proto::Architecture* a = s.mutable_architecture();
  a->set_kind(proto::NETWORK_UNIFIED);
  a->set_input_size(4);
  a->add_hidden_sizes(2);
  a->set_leaky_slope(0.01f);
  proto::Tensor* w = s.add_tensors();
  w->set_name("trunk.0.weight");
  w->add_shape(2);
  w->add_shape(4);
  for (int i = 0; i < 8; ++i) w->add_data(0.1f * static_cast<float>(i));
  s.set_version(3);
  s.set_samples_seen(900);
  s.set_epoch(1);
  s.mutable_train()->set_softmax_loss(0.5);
  s.mutable_train()->add_action_accuracy(0.9);
  return s;
}

template <typename Message>
bool WriteEncoded(const std::string& path, const Message& m) {
  std::string bytes;
  if (Status st = proto::Encode(m, &bytes); !st.ok()) {
    std::fprintf(stderr, "fuzz_seeds: %s: %s\n", path.c_str(), st.ToString().c_str());
    return false;
  }
  std::ofstream(path, std::ios::binary) << bytes;
  return true;
}

bool Envelopes(const std::string& dir) {
  proto::ActorToLearner hello;
  proto::Hello* h = hello.mutable_hello();
  h->set_schema_version(proto::kSchemaVersion);
  h->set_actor_id(1);
  h->set_role("actor");
  h->set_host("host");
  h->set_pid(42);
  h->set_feature_size(58);
  proto::ActorToLearner batch;
  *batch.mutable_batch() = MakeBatch(1, 1, 3);
  proto::ActorToLearner heartbeat;
  heartbeat.mutable_heartbeat()->set_schema_version(proto::kSchemaVersion);
  heartbeat.mutable_heartbeat()->set_actor_id(1);
  heartbeat.mutable_heartbeat()->set_unix_ms(1);
  proto::LearnerToActor ack;
  proto::Ack* k = ack.mutable_ack();
  k->set_schema_version(proto::kSchemaVersion);
  k->set_actor_id(1);
  k->set_sequence(1);
  k->set_accepted(false);
  k->set_error("sequence: 0");
  proto::EvalReport report;
  report.set_schema_version(proto::kSchemaVersion);
  report.set_snapshot_version(3);
  report.set_trials(100);
  report.set_goals(90);
  report.set_mean_steps(70.5);
  report.set_evaluator_id("host:1");
  proto::DatasetRecord record;
  record.set_schema_version(proto::kSchemaVersion);
  *record.mutable_transition() = MakeTransition(1, 0, 0);
  record.set_batch_sequence(1);
  proto::Checkpoint checkpoint;
  checkpoint.set_schema_version(proto::kSchemaVersion);
  *checkpoint.mutable_weights() = MakeSnapshot();
  checkpoint.mutable_optimizer()->set_kind("adadelta");
  checkpoint.set_dataset_records(3);
  checkpoint.set_rng_state(std::string("\x01\x02\x03\x04", 4));
  proto::Checkpoint::ActorCursor* cursor = checkpoint.add_actors();
  cursor->set_actor_id(1);
  cursor->set_last_sequence(1);
  return WriteEncoded(dir + "/hello", hello) && WriteEncoded(dir + "/batch", batch) &&
         WriteEncoded(dir + "/heartbeat", heartbeat) && WriteEncoded(dir + "/ack", ack) &&
         WriteEncoded(dir + "/snapshot", MakeSnapshot()) && WriteEncoded(dir + "/report", report) &&
         WriteEncoded(dir + "/stream_batch", MakeBatch(2, 5, 2)) &&
         WriteEncoded(dir + "/record", record) && WriteEncoded(dir + "/checkpoint", checkpoint);
}

bool Check(const Status& st, const std::string& what) {
  if (!st.ok()) std::fprintf(stderr, "fuzz_seeds: %s: %s\n", what.c_str(), st.ToString().c_str());
  return st.ok();
}

bool Files(const std::string& dir) {
  storage::DatasetLogOptions log_options;
  log_options.fsync = false;
  {
    // Two commits of two actors.
    auto log = storage::DatasetLog::Open(dir + "/dataset.log", log_options, {});
    if (!Check(log.status(), "dataset.log")) return false;
    if (!Check((*log)->AppendBatch(MakeBatch(1, 1, 2)), "commit 1")) return false;
    if (!Check((*log)->Stage(MakeBatch(2, 1, 1)), "stage")) return false;
    if (!Check((*log)->Stage(MakeBatch(1, 2, 1)), "stage")) return false;
    if (!Check((*log)->Commit(), "commit 2")) return false;
  }
  {
    // The same cut inside its last frame, as a crash mid-commit leaves it.
    std::filesystem::copy_file(dir + "/dataset.log", dir + "/dataset-torn.log",
                               std::filesystem::copy_options::overwrite_existing);
    std::filesystem::resize_file(dir + "/dataset-torn.log",
                                 std::filesystem::file_size(dir + "/dataset.log") - 7);
  }
  {
    auto log = storage::DatasetLog::Open(dir + "/dataset-empty.log", log_options, {});
    if (!Check(log.status(), "dataset-empty.log")) return false;
  }
  storage::RecordFileOptions stream;
  stream.content = storage::kTransitionStreamContent;
  stream.fsync = false;
  auto writer = storage::RecordWriter::Create(dir + "/stream.tbat", stream);
  if (!Check(writer.status(), "stream.tbat")) return false;
  for (uint64_t s = 1; s <= 2; ++s) {
    if (!Check((*writer)->AddMessage(MakeBatch(3, s, 2)), "stream")) return false;
  }
  if (!Check((*writer)->Sync(), "stream sync")) return false;
  proto::Checkpoint checkpoint;
  checkpoint.set_schema_version(proto::kSchemaVersion);
  checkpoint.set_dataset_records(3);
  storage::AtomicFileOptions atomic;
  atomic.sync = false;
  return Check(storage::WriteMessageFile(dir + "/checkpoint.pb", storage::kCheckpointContent,
                                         checkpoint, atomic),
               "checkpoint.pb");
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds OUT_DIR\n");
    return 2;
  }
  const std::string out = argv[1];
  std::filesystem::create_directories(out + "/envelope");
  std::filesystem::create_directories(out + "/storage");
  // Fresh files: the dataset log would otherwise be continued.
  for (const char* file : {"dataset.log", "dataset-torn.log", "dataset-empty.log", "stream.tbat"}) {
    std::filesystem::remove(out + "/storage/" + file);
  }
  return Envelopes(out + "/envelope") && Files(out + "/storage") ? 0 : 1;
}
