#include "common/improve/pa_ddpg.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>
#include <string>

namespace mimic::improve {
namespace {

CriticSpec CriticSpecFor(const net::Network& actor, const PaDdpgOptions& options) {
  CriticSpec spec;
  spec.state_size = actor.spec().input_size;
  spec.hidden_sizes = options.critic_hidden;
  return spec;
}

}  // namespace

Result<PaDdpg> PaDdpg::Create(const net::Network& actor, const PaDdpgOptions& options,
                              int batch_capacity) {
  if (batch_capacity < 1) return Status::InvalidArgument("batch capacity must be >= 1");
  if (!(options.codec.temperature > 0.0f)) {
    return Status::InvalidArgument("action temperature must be > 0");
  }
  if (options.actor_every < 1) return Status::InvalidArgument("actor_every must be >= 1");
  if (!(options.target_noise >= 0.0f) || !(options.target_noise_clip >= 0.0f)) {
    return Status::InvalidArgument("target noise and its clip must be >= 0");
  }
  if (!(options.bin_q_weight >= 0.0f) || !(options.bin_q_margin >= 0.0f) ||
      options.bin_q_top_k < 0) {
    return Status::InvalidArgument("bin_q_weight, bin_q_margin and bin_q_top_k must be >= 0");
  }
  Result<Critic> critic = Critic::Create(CriticSpecFor(actor, options));
  if (!critic.ok()) return critic.status();
  Rng rng(options.critic_seed);
  critic->InitUniform(rng);
  Critic critic2 = *critic;
  Rng rng2(Rng::DeriveSeed(options.critic_seed, 2));
  critic2.InitUniform(rng2);
  return PaDdpg(actor, options, std::move(*critic), std::move(critic2), batch_capacity);
}

PaDdpg::PaDdpg(const net::Network& actor, const PaDdpgOptions& options, Critic critic,
               Critic critic2, int capacity)
    : options_(options),
      capacity_(capacity),
      actor_(actor),
      target_actor_(actor),
      critic_(critic),
      target_critic_(critic),
      critic_adam_(critic.num_parameters(), options.critic_adam),
      critic2_(critic2),
      target_critic2_(critic2),
      critic2_adam_(critic2.num_parameters(), options.critic_adam),
      noise_rng_(options.noise_seed),
      actor_adam_(actor.layout().total_floats(), options.actor_adam),
      actor_ws_(actor_, capacity),
      target_ws_(target_actor_, capacity),
      critic_grads_(critic.num_parameters(), 0.0f),
      actor_grads_(actor.layout().total_floats(), 0.0f) {}

namespace {

AdamState AdamStateOf(const Adam& adam) {
  return AdamState{adam.first_moments(), adam.second_moments(), adam.steps()};
}

Status CheckSize(const char* what, size_t got, size_t want) {
  if (got == want) return Status::Ok();
  return Status::InvalidArgument(std::string("improvement state: ") + what + " has " +
                                 std::to_string(got) + " floats, this learner's has " +
                                 std::to_string(want));
}

}  // namespace

PaDdpgState PaDdpg::SaveState() const {
  const size_t na = actor_.layout().total_floats();
  const size_t nc = critic_.num_parameters();
  const size_t nc2 = critic2_.num_parameters();
  PaDdpgState s;
  s.actor.assign(actor_.parameters(), actor_.parameters() + na);
  s.target_actor.assign(target_actor_.parameters(), target_actor_.parameters() + na);
  s.critic.assign(critic_.parameters(), critic_.parameters() + nc);
  s.target_critic.assign(target_critic_.parameters(), target_critic_.parameters() + nc);
  s.critic2.assign(critic2_.parameters(), critic2_.parameters() + nc2);
  s.target_critic2.assign(target_critic2_.parameters(), target_critic2_.parameters() + nc2);
  s.actor_adam = AdamStateOf(actor_adam_);
  s.critic_adam = AdamStateOf(critic_adam_);
  s.critic2_adam = AdamStateOf(critic2_adam_);
  s.noise_rng = noise_rng_.state();
  s.update_calls = update_calls_;
  s.actor_updates = actor_updates_;
  s.critic_updates = critic_updates_;
  return s;
}

Status PaDdpg::RestoreState(const PaDdpgState& s) {
  const size_t na = actor_.layout().total_floats();
  const size_t nc = critic_.num_parameters();
  const size_t nc2 = critic2_.num_parameters();
  const struct {
    const char* what;
    size_t got, want;
  } checks[] = {
      {"the actor", s.actor.size(), na},
      {"the target actor", s.target_actor.size(), na},
      {"the critic", s.critic.size(), nc},
      {"the target critic", s.target_critic.size(), nc},
      {"the second critic", s.critic2.size(), nc2},
      {"the second target critic", s.target_critic2.size(), nc2},
      {"the actor's Adam first moments", s.actor_adam.m.size(), na},
      {"the actor's Adam second moments", s.actor_adam.v.size(), na},
      {"the critic's Adam first moments", s.critic_adam.m.size(), nc},
      {"the critic's Adam second moments", s.critic_adam.v.size(), nc},
      {"the second critic's Adam first moments", s.critic2_adam.m.size(), nc2},
      {"the second critic's Adam second moments", s.critic2_adam.v.size(), nc2},
  };
  for (const auto& c : checks) {
    Status status = CheckSize(c.what, c.got, c.want);
    if (!status.ok()) return status;
  }
  if (s.noise_rng[0] == 0 && s.noise_rng[1] == 0 && s.noise_rng[2] == 0 && s.noise_rng[3] == 0) {
    return Status::InvalidArgument("improvement state: the noise Rng's state is all zero");
  }
  std::copy(s.actor.begin(), s.actor.end(), actor_.parameters());
  std::copy(s.target_actor.begin(), s.target_actor.end(), target_actor_.parameters());
  std::copy(s.critic.begin(), s.critic.end(), critic_.parameters());
  std::copy(s.target_critic.begin(), s.target_critic.end(), target_critic_.parameters());
  std::copy(s.critic2.begin(), s.critic2.end(), critic2_.parameters());
  std::copy(s.target_critic2.begin(), s.target_critic2.end(), target_critic2_.parameters());
  actor_adam_.SetState(s.actor_adam.m, s.actor_adam.v, s.actor_adam.steps);
  critic_adam_.SetState(s.critic_adam.m, s.critic_adam.v, s.critic_adam.steps);
  critic2_adam_.SetState(s.critic2_adam.m, s.critic2_adam.v, s.critic2_adam.steps);
  noise_rng_.SetState(s.noise_rng);
  update_calls_ = s.update_calls;
  actor_updates_ = s.actor_updates;
  critic_updates_ = s.critic_updates;
  return Status::Ok();
}

void PaDdpg::CriticInputs(const float* states, const float* actions, int n,
                          std::vector<float>* out) const {
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  const size_t in = static_cast<size_t>(critic_.spec().input_size());
  out->resize(in * n);
  for (int j = 0; j < n; ++j) {
    float* dst = out->data() + j * in;
    std::copy(states + j * s, states + (j + 1) * s, dst);
    std::copy(actions + j * kCriticActionSize, actions + (j + 1) * kCriticActionSize, dst + s);
  }
}

void PaDdpg::Targets(const ReplayBatch& b, float* y) {
  const int n = b.n;
  assert(n >= 1 && n <= capacity_);
  OwnActions(target_actor_, target_ws_, b.next_states.data(), n, &actions_);
  if (options_.target_noise > 0.0f) {
    const double c = options_.target_noise_clip;
    for (int j = 0; j < n; ++j) {
      float* x = actions_.data() + j * kCriticActionSize + kActionWeights;
      for (int p = 0; p < net::kNumParams; ++p) {
        const double e = std::clamp(options_.target_noise * StandardNormal(noise_rng_), -c, c);
        x[p] = static_cast<float>(std::clamp(x[p] + e, -1.0, 1.0));
      }
    }
  }
  CriticInputs(b.next_states.data(), actions_.data(), n, &inputs_);
  q_.resize(n);
  target_critic_.Forward(inputs_.data(), n, q_.data(), &target_pass_);
  if (options_.twin_critics) {
    q2_.resize(n);
    target_critic2_.Forward(inputs_.data(), n, q2_.data(), &target_pass2_);
    for (int j = 0; j < n; ++j) q_[j] = std::min(q_[j], q2_[j]);
  }
  const float gamma = options_.gamma;
  const float mix = options_.mc_mix;
  for (int j = 0; j < n; ++j) {
    const float bootstrap = b.terminals[j] ? 0.0f : gamma * q_[j];
    float target = b.rewards[j] + bootstrap;
    if (mix > 0.0f) target = mix * b.mc_returns[j] + (1.0f - mix) * target;
    y[j] = target;
  }
}

UpdateStats PaDdpg::UpdateCritic(const ReplayBatch& b, bool monte_carlo) {
  const int n = b.n;
  assert(n >= 1 && n <= capacity_);
  UpdateStats stats;
  y_.resize(n);
  if (monte_carlo) {
    std::copy(b.mc_returns.begin(), b.mc_returns.begin() + n, y_.begin());
  } else {
    Targets(b, y_.data());
  }
  CriticInputs(b.states.data(), b.actions.data(), n, &inputs_);
  q_.resize(n);
  critic_.Forward(inputs_.data(), n, q_.data(), &pass_);
  dq_.resize(n);
  const RegressionLoss regression = SquaredErrorGradient(q_.data(), y_.data(), n, dq_.data());
  stats.critic_loss = regression.loss;
  stats.mean_q = regression.mean_q;
  stats.mean_target = regression.mean_target;
  critic_.Backward(pass_, dq_.data(), critic_grads_.data(), nullptr);
  critic_adam_.Step(critic_.parameters(), critic_grads_.data());
  stats.critic_grad_norm = critic_adam_.last_norm();
  if (options_.twin_critics) {
    q2_.resize(n);
    critic2_.Forward(inputs_.data(), n, q2_.data(), &pass2_);
    for (int j = 0; j < n; ++j) dq_[j] = static_cast<float>((double{q2_[j]} - y_[j]) / n);
    critic2_.Backward(pass2_, dq_.data(), critic_grads_.data(), nullptr);
    critic2_adam_.Step(critic2_.parameters(), critic_grads_.data());
  }
  if (monte_carlo) {
    // The target critics follow the pretraining exactly, so the first TD targets bootstrap from
    // the pretrained values: left at their initial weights (Q about 0) they pulled the critic
    // down to the rewards within a thousand updates, and at tau 0.001 it then took the whole
    // run to climb back (docs/IMPROVEMENT.md, "The target critic was not pretrained").
    std::copy(critic_.parameters(), critic_.parameters() + critic_.num_parameters(),
              target_critic_.parameters());
    if (options_.twin_critics) {
      std::copy(critic2_.parameters(), critic2_.parameters() + critic2_.num_parameters(),
                target_critic2_.parameters());
    }
  }
  ++critic_updates_;
  return stats;
}

void PaDdpg::ActorGradient(const ReplayBatch& b, double bc_weight, float* grads,
                           UpdateStats* stats) {
  const int n = b.n;
  assert(n >= 1 && n <= capacity_);
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  std::memcpy(actor_ws_.input(), b.states.data(), s * n * sizeof(float));
  net::Forward(actor_, actor_ws_, n, net::Worker{});
  const net::OutputLayout layout = actor_.spec().outputs();
  const size_t stride = static_cast<size_t>(actor_ws_.output_size());
  const float* outputs = actor_ws_.outputs();
  actions_.resize(static_cast<size_t>(kCriticActionSize) * n);
  for (int j = 0; j < n; ++j) {
    EncodeOutputs(outputs + j * stride, layout, b.states.data() + j * s, options_.codec,
                  actions_.data() + j * kCriticActionSize);
  }
  CriticInputs(b.states.data(), actions_.data(), n, &inputs_);
  q_.resize(n);
  critic_.Forward(inputs_.data(), n, q_.data(), &actor_pass_);
  double q_sum = 0.0, q_abs = 0.0;
  for (int j = 0; j < n; ++j) {
    q_sum += q_[j];
    q_abs += std::fabs(q_[j]);
  }
  stats->actor_q = q_sum / n;
  float w_q = options_.q_weight;
  if (options_.normalize_q) w_q = static_cast<float>(w_q / std::max(q_abs / n, 1e-6));
  stats->q_scale = w_q;
  // L_mu = -w_Q mean Q: dL/dq = -w_Q / N.
  dq_.assign(n, -w_q / static_cast<float>(n));
  const size_t in = static_cast<size_t>(critic_.spec().input_size());
  d_inputs_.resize(in * n);
  critic_.Backward(actor_pass_, dq_.data(), nullptr, d_inputs_.data());
  if (w_q != 0.0f) {  // d_inputs = -w_Q/N dQ/dx: the mean dQ/dx is -sum / w_Q
    stats->q_push_measured = true;
    for (int j = 0; j < n; ++j) {
      const float* dx = d_inputs_.data() + j * in + s;
      for (int k = 0; k < kCriticActionSize; ++k) stats->q_push[k] += dx[k];
    }
    for (double& p : stats->q_push) p /= -static_cast<double>(w_q);
  }
  bool every_param = options_.q_to_params;
  for (bool to : options_.q_to_param) every_param = every_param && to;
  if (!options_.q_to_weights || !every_param) {
    for (int j = 0; j < n; ++j) {
      float* da = d_inputs_.data() + j * in + s;
      if (!options_.q_to_weights) std::fill(da, da + kActionWeights, 0.0f);
      for (int k = 0; k < net::kNumParams; ++k) {
        if (!options_.q_to_params || !options_.q_to_param[k]) da[kActionWeights + k] = 0.0f;
      }
    }
  }
  float* d_outputs = actor_ws_.d_outputs();
  for (int j = 0; j < n; ++j) {
    OutputGradient(outputs + j * stride, layout, d_inputs_.data() + j * in + s, options_.codec,
                   d_outputs + j * stride);
  }
  if (options_.bin_q_weight > 0.0f || options_.bin_q_stats) BinQ(b, d_outputs, stats);
  if (options_.sil_weight > 0.0f) SelfImitation(b, d_outputs, stats);
  stats->bc_weight = bc_weight;
  int labelled = 0;
  for (int j = 0; j < n; ++j) labelled += b.teacher_actions[j] != kNoTeacherLabel ? 1 : 0;
  stats->labelled = labelled;
  if (bc_weight > 0.0 && labelled > 0) {
    if (options_.q_filter) TeacherQ(b);
    bc_d_.resize(stride);
    double bc_sum = 0.0;
    int kept = 0;
    for (int j = 0; j < n; ++j) {
      const uint8_t a = b.teacher_actions[j];
      if (a == kNoTeacherLabel) continue;
      if (options_.q_filter && !(q_teacher_[j] > q_[j])) continue;
      ++kept;
      const float* o = outputs + j * stride;
      const float* p = b.teacher_params.data() + j * net::kNumParams;
      bc_sum += net::DualLoss(o, layout, &a, p, 1, options_.bc_loss, nullptr, nullptr).total;
      net::DualLossGradient(o, layout, &a, p, 1, labelled, options_.bc_loss, bc_d_.data());
      float* d = d_outputs + j * stride;
      for (size_t k = 0; k < stride; ++k) {
        d[k] += static_cast<float>(bc_weight * bc_d_[k]);
      }
    }
    stats->bc_loss = bc_sum / labelled;
    stats->bc_kept = kept;
  }
  net::Backward(actor_, actor_ws_, n, grads, net::Worker{});
}

void PaDdpg::BinQ(const ReplayBatch& b, float* d_outputs, UpdateStats* stats) {
  const net::OutputLayout layout = actor_.spec().outputs();
  const int direction_bins = layout.kick_direction_bins;
  const int power_bins = layout.kick_power_bins;
  if (direction_bins + power_bins == 0) return;
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  const size_t stride = static_cast<size_t>(actor_ws_.output_size());
  const float* outputs = actor_ws_.outputs();
  std::vector<int> kicks;
  for (int j = 0; j < b.n; ++j) {
    if (net::ArgmaxAction(outputs + j * stride) == static_cast<int>(world::ActionType::kKick)) {
      kicks.push_back(j);
    }
  }
  stats->bin_q_kicks = static_cast<int>(kicks.size());
  if (kicks.empty()) return;
  // The candidates of each kick, its direction bins then its power bins: every bin in order, or
  // (bin_q_top_k) the k the mimic ranks highest, its own bin first (so ties keep it).
  const int k = options_.bin_q_top_k;
  std::vector<int> candidates;
  std::vector<int> order;
  for (int j : kicks) {
    for (int set = 0; set < 2; ++set) {
      const int bins = set == 0 ? direction_bins : power_bins;
      if (bins == 0) continue;
      const float* logits =
          outputs + j * stride + (set == 0 ? layout.bin_logits() : layout.power_bin_logits());
      order.resize(bins);
      for (int c = 0; c < bins; ++c) order[c] = c;
      const int keep = k > 0 ? std::min(k, bins) : bins;
      if (k > 0) {
        std::stable_sort(order.begin(), order.end(),
                         [&](int x, int y) { return logits[x] > logits[y]; });
        // The mimic's own bin first (a NaN logit could have sorted it elsewhere).
        const auto own = std::find(order.begin(), order.end(), net::ChosenBin(logits, bins));
        std::rotate(order.begin(), own, own + 1);
      }
      candidates.insert(candidates.end(), order.begin(), order.begin() + keep);
    }
  }
  const size_t rows = candidates.size();
  bin_states_.resize(rows * s);
  bin_actions_.resize(rows * kCriticActionSize);
  std::vector<float> scratch(layout.size());
  size_t row = 0;
  for (int j : kicks) {
    const float* state = b.states.data() + j * s;
    for (int set = 0; set < 2; ++set) {
      const int bins = set == 0 ? direction_bins : power_bins;
      const int keep = k > 0 ? std::min(k, bins) : bins;
      for (int c = 0; c < keep; ++c, ++row) {
        std::copy(state, state + s, bin_states_.data() + row * s);
        const int bin = candidates[row];
        EncodeOutputsWithBins(outputs + j * stride, layout, state, options_.codec,
                              set == 0 ? bin : -1, set == 0 ? -1 : bin, scratch.data(),
                              bin_actions_.data() + row * kCriticActionSize);
      }
    }
  }
  std::vector<float> inputs;
  CriticInputs(bin_states_.data(), bin_actions_.data(), static_cast<int>(rows), &inputs);
  bin_q_.resize(rows);
  critic_.Forward(inputs.data(), static_cast<int>(rows), bin_q_.data(), &bin_pass_);
  const double scale = double{options_.bin_q_weight} / b.n;
  double loss = 0.0;  // CE's value, unreported: SoftmaxCrossEntropy adds it
  row = 0;
  for (int j : kicks) {
    const float* o = outputs + j * stride;
    float* d = d_outputs + j * stride;
    // The direction bins, then the power bins: b_Q, the counters, the CE past the margin.
    for (int set = 0; set < 2; ++set) {
      const bool direction = set == 0;
      const int bins = direction ? direction_bins : power_bins;
      if (bins == 0) continue;
      const int keep = k > 0 ? std::min(k, bins) : bins;
      const int at = direction ? layout.bin_logits() : layout.power_bin_logits();
      const float* q = bin_q_.data() + row;
      const int* bin = candidates.data() + row;
      row += keep;
      const int mine = net::ChosenBin(o + at, bins);
      int best = 0, at_mine = 0;
      for (int c = 0; c < keep; ++c) {
        if (q[c] > q[best]) best = c;
        if (bin[c] == mine) at_mine = c;
      }
      const double gain = double{q[best]} - q[at_mine];
      (direction ? stats->bin_q_gain : stats->power_q_gain) += gain;
      if (bin[best] != mine) ++(direction ? stats->bin_q_differs : stats->power_q_differs);
      if (!(options_.bin_q_weight > 0.0f) || !(gain > options_.bin_q_margin)) continue;
      ++(direction ? stats->bin_q_applied : stats->power_q_applied);
      net::SoftmaxCrossEntropy(o + at, bins, bin[best], scale, &loss, scratch.data());
      for (int c = 0; c < bins; ++c) d[at + c] += scratch[c];
    }
  }
}

void PaDdpg::TeacherQ(const ReplayBatch& b) {
  const int n = b.n;
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  const net::OutputLayout layout = actor_.spec().outputs();
  std::vector<float>& teacher = bc_d_;  // scratch until the BC loop
  teacher.assign(static_cast<size_t>(kCriticActionSize) * n, 0.0f);
  for (int j = 0; j < n; ++j) {
    const uint8_t a = b.teacher_actions[j];
    if (a == kNoTeacherLabel) continue;
    float* x = teacher.data() + j * kCriticActionSize;
    x[a] = 1.0f;
    const float* p = b.teacher_params.data() + j * net::kNumParams;
    for (int k = 0; k < net::kNumParams; ++k) {
      double v = p[k];
      if (k == world::kKickDirection) {  // the label back in the body's frame
        v = net::WrapDegrees(v + net::KickFrameDirection(b.states.data() + j * s, layout));
      }
      x[kActionWeights + k] = NormalizeParam(k, v);
    }
  }
  std::vector<float> inputs;
  CriticInputs(b.states.data(), teacher.data(), n, &inputs);
  q_teacher_.resize(n);
  critic_.Forward(inputs.data(), n, q_teacher_.data(), &filter_pass_);
}

UpdateStats PaDdpg::UpdateActor(const ReplayBatch& b) {
  UpdateStats stats;
  ActorGradient(b, options_.bc_weight.At(actor_updates_), actor_grads_.data(), &stats);
  actor_adam_.Step(actor_.parameters(), actor_grads_.data());
  stats.actor_grad_norm = actor_adam_.last_norm();
  stats.actor_stepped = true;
  ++actor_updates_;
  return stats;
}

UpdateStats PaDdpg::Update(const ReplayBatch& b) {
  const UpdateStats critic = UpdateCritic(b);
  const uint64_t k = update_calls_++;
  const uint64_t start = options_.actor_start;
  const bool actor_step =
      k >= start && (k - start) % static_cast<uint64_t>(options_.actor_every) == 0;
  // The actor's fields from its step (none without one), the critic's from the critic's.
  UpdateStats stats = actor_step ? UpdateActor(b) : UpdateStats{};
  stats.actor_stepped = actor_step;
  stats.critic_loss = critic.critic_loss;
  stats.mean_q = critic.mean_q;
  stats.mean_target = critic.mean_target;
  stats.critic_grad_norm = critic.critic_grad_norm;
  SoftUpdate(critic_.parameters(), target_critic_.parameters(), critic_.num_parameters(),
             options_.tau);
  if (options_.twin_critics) {
    SoftUpdate(critic2_.parameters(), target_critic2_.parameters(), critic2_.num_parameters(),
               options_.tau);
  }
  SoftUpdate(actor_.parameters(), target_actor_.parameters(), actor_.layout().total_floats(),
             options_.tau);
  return stats;
}

void PaDdpg::SelfImitation(const ReplayBatch& b, float* d_outputs, UpdateStats* stats) {
  const int n = b.n;
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  const net::OutputLayout layout = actor_.spec().outputs();
  const size_t stride = static_cast<size_t>(actor_ws_.output_size());
  const float* outputs = actor_ws_.outputs();
  std::vector<float>& d = bc_d_;  // scratch (the BC term's loop refills it)
  d.resize(stride);
  for (int j = 0; j < n; ++j) {
    const float r = b.mc_returns[j];
    if (std::isnan(r) || !(r > q_[j])) continue;
    const double advantage = std::min(static_cast<double>(r) - q_[j], double{options_.sil_clip});
    const float* played = b.actions.data() + j * kCriticActionSize;
    const uint8_t a =
        static_cast<uint8_t>(std::max_element(played, played + kActionWeights) - played);
    float params[net::kNumParams];
    for (int k = 0; k < net::kNumParams; ++k) {
      double v = DenormalizeParam(k, played[kActionWeights + k]);
      if (k == world::kKickDirection) {  // the body's frame back to the network's
        v = net::WrapDegrees(v - net::KickFrameDirection(b.states.data() + j * s, layout));
      }
      params[k] = static_cast<float>(v);
    }
    net::DualLossGradient(outputs + j * stride, layout, &a, params, 1, n, options_.bc_loss,
                          d.data());
    const double w = options_.sil_weight * advantage;
    float* out = d_outputs + j * stride;
    for (size_t k = 0; k < stride; ++k) out[k] += static_cast<float>(w * d[k]);
    ++stats->sil_kept;
    stats->sil_advantage_sum += advantage;
  }
}

void PaDdpg::OwnActions(const net::Network& actor, net::Workspace& ws, const float* states, int n,
                        std::vector<float>* actions) const {
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  std::memcpy(ws.input(), states, s * n * sizeof(float));
  net::ForwardOutputs(actor, ws, n);
  const net::OutputLayout layout = actor.spec().outputs();
  const size_t stride = static_cast<size_t>(ws.output_size());
  actions->resize(static_cast<size_t>(kCriticActionSize) * n);
  for (int j = 0; j < n; ++j) {
    EncodeOutputs(ws.outputs() + j * stride, layout, states + j * s, options_.codec,
                  actions->data() + j * kCriticActionSize);
  }
}

ValueCheck PaDdpg::CheckValues(const ReplayBatch& b) {
  ValueCheck check;
  const size_t s = static_cast<size_t>(critic_.spec().state_size);
  double played = 0.0, policy = 0.0, returns = 0.0;
  std::vector<float> q_played, q_policy, inputs, own;
  for (int first = 0; first < b.n; first += capacity_) {
    const int n = std::min(capacity_, b.n - first);
    const float* states = b.states.data() + first * s;
    CriticInputs(states, b.actions.data() + first * kCriticActionSize, n, &inputs);
    q_played.resize(n);
    critic_.Forward(inputs.data(), n, q_played.data(), &check_pass_);
    OwnActions(actor_, actor_ws_, states, n, &own);
    CriticInputs(states, own.data(), n, &inputs);
    q_policy.resize(n);
    critic_.Forward(inputs.data(), n, q_policy.data(), &check_pass_);
    for (int j = 0; j < n; ++j) {
      const float r = b.mc_returns[first + j];
      if (std::isnan(r)) continue;
      ++check.n;
      played += q_played[j];
      policy += q_policy[j];
      returns += r;
    }
  }
  if (check.n > 0) {
    check.q_played = played / check.n;
    check.q_policy = policy / check.n;
    check.mc_return = returns / check.n;
  }
  return check;
}

}  // namespace mimic::improve
