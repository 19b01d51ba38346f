#include "learner/improve_checkpoint.h"

#include <vector>

#include "common/storage/atomic_file.h"
#include "common/storage/record_file.h"
#include "proto/codec.h"

namespace mimic::learner {
namespace {

constexpr uint32_t kImproveCheckpointContent = storage::ContentTag("IMPC");

template <typename Field>
void Put(const std::vector<float>& from, Field* to) {
  to->Assign(from.begin(), from.end());
}

template <typename Field>
std::vector<float> Get(const Field& from) {
  return std::vector<float>(from.begin(), from.end());
}

void PutAdam(const improve::AdamState& from, proto::AdamMoments* to) {
  Put(from.m, to->mutable_m());
  Put(from.v, to->mutable_v());
  to->set_steps(from.steps);
}

improve::AdamState GetAdam(const proto::AdamMoments& from) {
  return improve::AdamState{Get(from.m()), Get(from.v()), from.steps()};
}

template <typename Field>
Result<std::array<uint64_t, 4>> RngOf(const char* what, const Field& words) {
  std::array<uint64_t, 4> s{};
  if (words.size() != 4) {
    return Status::Corruption(std::string("improvement checkpoint: ") + what + " has " +
                              std::to_string(words.size()) + " words, not 4");
  }
  for (int i = 0; i < 4; ++i) s[i] = words.Get(i);
  if (s[0] == 0 && s[1] == 0 && s[2] == 0 && s[3] == 0) {
    return Status::Corruption(std::string("improvement checkpoint: ") + what + " is all zero");
  }
  return s;
}

}  // namespace

proto::ImproveCheckpoint MakeImproveCheckpoint(const improve::PaDdpg& ddpg,
                                               const ImproveLearnerState& learner) {
  const improve::PaDdpgState s = ddpg.SaveState();
  proto::ImproveCheckpoint c;
  c.set_schema_version(kImproveCheckpointSchema);
  c.set_feature_size(static_cast<uint32_t>(ddpg.actor().spec().input_size));
  for (int w : ddpg.options().critic_hidden) c.add_critic_hidden(w);
  c.set_twin_critics(ddpg.options().twin_critics);
  Put(s.actor, c.mutable_actor());
  Put(s.target_actor, c.mutable_target_actor());
  Put(s.critic, c.mutable_critic());
  Put(s.target_critic, c.mutable_target_critic());
  Put(s.critic2, c.mutable_critic2());
  Put(s.target_critic2, c.mutable_target_critic2());
  PutAdam(s.actor_adam, c.mutable_actor_adam());
  PutAdam(s.critic_adam, c.mutable_critic_adam());
  PutAdam(s.critic2_adam, c.mutable_critic2_adam());
  for (uint64_t w : s.noise_rng) c.add_noise_rng(w);
  c.set_update_calls(s.update_calls);
  c.set_actor_updates(s.actor_updates);
  c.set_critic_updates(s.critic_updates);
  for (uint64_t w : learner.sample_rng) c.add_sample_rng(w);
  c.set_updates(learner.updates);
  c.set_snapshot_version(learner.snapshot_version);
  c.set_pretrained(learner.pretrained);
  c.set_rate_base(learner.rate_base);
  c.set_rate_sampled(learner.rate_sampled);
  return c;
}

Status RestoreImproveCheckpoint(const proto::ImproveCheckpoint& c, improve::PaDdpg* ddpg,
                                ImproveLearnerState* learner) {
  if (c.schema_version() != kImproveCheckpointSchema) {
    return Status::InvalidArgument("improvement checkpoint: schema version " +
                                   std::to_string(c.schema_version()) + ", this learner reads " +
                                   std::to_string(kImproveCheckpointSchema));
  }
  const int features = ddpg->actor().spec().input_size;
  if (c.feature_size() != static_cast<uint32_t>(features)) {
    return Status::InvalidArgument("improvement checkpoint: feature size " +
                                   std::to_string(c.feature_size()) + ", this learner's is " +
                                   std::to_string(features));
  }
  const std::vector<int> hidden(c.critic_hidden().begin(), c.critic_hidden().end());
  if (hidden != ddpg->options().critic_hidden) {
    std::string got, want;
    for (int w : hidden) got += (got.empty() ? "" : ",") + std::to_string(w);
    for (int w : ddpg->options().critic_hidden)
      want += (want.empty() ? "" : ",") + std::to_string(w);
    return Status::InvalidArgument("improvement checkpoint: critic hidden layers [" + got +
                                   "], this learner's are [" + want + "]");
  }
  if (c.twin_critics() != ddpg->options().twin_critics) {
    return Status::InvalidArgument(std::string("improvement checkpoint: twin critics ") +
                                   (c.twin_critics() ? "on" : "off") + ", this learner's " +
                                   (ddpg->options().twin_critics ? "on" : "off"));
  }
  auto noise = RngOf("the noise Rng", c.noise_rng());
  if (!noise.ok()) return noise.status();
  auto sample = RngOf("the sample Rng", c.sample_rng());
  if (!sample.ok()) return sample.status();
  improve::PaDdpgState s;
  s.actor = Get(c.actor());
  s.target_actor = Get(c.target_actor());
  s.critic = Get(c.critic());
  s.target_critic = Get(c.target_critic());
  s.critic2 = Get(c.critic2());
  s.target_critic2 = Get(c.target_critic2());
  s.actor_adam = GetAdam(c.actor_adam());
  s.critic_adam = GetAdam(c.critic_adam());
  s.critic2_adam = GetAdam(c.critic2_adam());
  s.noise_rng = *noise;
  s.update_calls = c.update_calls();
  s.actor_updates = c.actor_updates();
  s.critic_updates = c.critic_updates();
  MIMIC_RETURN_IF_ERROR(ddpg->RestoreState(s));
  learner->sample_rng = *sample;
  learner->updates = c.updates();
  learner->snapshot_version = c.snapshot_version();
  learner->pretrained = c.pretrained();
  learner->rate_base = c.rate_base();
  learner->rate_sampled = c.rate_sampled();
  return Status::Ok();
}

std::string ImproveCheckpointPath(const StateFolder& folder) {
  return folder.dir() + "/improve_checkpoint.pb";
}

Result<std::optional<proto::ImproveCheckpoint>> ReadImproveCheckpoint(const StateFolder& folder) {
  const std::string path = ImproveCheckpointPath(folder);
  auto bytes =
      storage::ReadFramedFile(path, kImproveCheckpointContent,
                              static_cast<uint32_t>(proto::kMaxCheckpointBytes), folder.fs());
  if (bytes.status().code() == Status::Code::kNotFound) {
    return std::optional<proto::ImproveCheckpoint>();
  }
  if (!bytes.ok()) {
    const std::string& m = bytes.status().message();  // names the file already, as a rule
    return Status::Corruption(m.find(path) == std::string::npos ? path + ": " + m : m);
  }
  proto::ImproveCheckpoint c;
  if (!c.ParseFromString(*bytes)) {
    return Status::Corruption(path + ": not an ImproveCheckpoint");
  }
  return std::optional<proto::ImproveCheckpoint>(std::move(c));
}

Status WriteImproveCheckpoint(const StateFolder& folder, const proto::ImproveCheckpoint& c) {
  std::string bytes;
  if (!c.SerializeToString(&bytes) || bytes.size() > proto::kMaxCheckpointBytes) {
    return Status::InvalidArgument("improvement checkpoint: cannot encode (" +
                                   std::to_string(bytes.size()) + " bytes)");
  }
  storage::AtomicFileOptions o;
  o.sync = folder.fsync();
  return storage::WriteFramedFile(ImproveCheckpointPath(folder), kImproveCheckpointContent, bytes,
                                  o, folder.fs());
}

}  // namespace mimic::learner
