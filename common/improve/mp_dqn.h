// MP-DQN (Bester, James & Konidaris 2019, "Multi-Pass Deep Q-Networks", arXiv 1905.04388; on
// P-DQN, Xiong et al. 2018) over the mimic network, for the comparison with PA-DDPG that issue 17
// asks for (docs/IMPROVEMENT.md, "MP-DQN beside PA-DDPG").
//
// The parameter network x(s) is the mimic network's parameter outputs: the six values it plays
// (net::InferenceNet::Decide, each mapped onto [-1, 1] by action_codec.h). Its four action logits
// are not used by the policy: the discrete choice is argmax_k Q. The Q network is the critic's MLP
// (critic.h) over the same input layout, evaluated once per discrete action k (the multi-pass
// trick) with
//   the action weights   one-hot k
//   the parameters       x(s) in action k's slots (world::ParamBelongsTo), 0 in every other slot
// so Q(s, k, .) depends on x_k alone (P-DQN's single pass lets every Q_k see every action's
// parameters, which MP-DQN showed harms the parameter network's gradient). A stored transition's
// action input (replay.h) is read the same way: k the argmax of its weights (the executed action,
// exploration.h and a teacher's one-hot both guarantee it), its parameters masked to k's slots.
//
// One update on a replay batch:
//   Q        y_j = r_j + gamma (1 - terminal_j) max_k Q'(s'_j, k, x'(s'_j))   (target networks)
//            L_Q = 1/(2N) sum_j (Q(s_j, k_j, x_j) - y_j)^2, one Adam step
//   x        L_x = -1/N sum_j sum_k Q(s_j, k, x(s_j)), through the parameter slots alone: the
//            gradient goes from the Q network's inputs to the network's parameter outputs
//            through the codec (action_codec.h: inverting gradients on the bounded parameters,
//            the binned kick's chosen residual); the logits get none. One Adam step.
//   targets  theta' <- tau theta + (1 - tau) theta' for both networks
// Pretraining: UpdateQ(batch, /*monte_carlo=*/true) regresses Q(s_j, k_j, x_j) on the Monte Carlo
// returns, the parameter network untouched, and sets the target Q to Q (as PaDdpg::UpdateCritic
// does).
//
// The teacher's discrete choices, optionally: DQfD's large-margin loss (Hester et al. 2018) on
// the labelled samples, added to L_Q with a weight w_E on a schedule (as PA-DDPG's BC term):
//   L_E = w_E/N sum_{j labelled} [max_k (Q(s_j, k, x(s_j)) + l 1[k != a_j]) - Q(s_j, a_j, x(s_j))]
// with a_j the teacher's action and x the parameter network's parameters, so argmax_k Q, the
// policy's choice, is pushed to rank the teacher's action first by a margin l. Monte Carlo returns
// alone cannot do that: the data holds almost only the actions the teacher and the mimic took, so
// Q of the others is extrapolation. The margin moves Q alone (x is held).
//
// Deterministic: the same options, networks and batches give the same bits. Thread safety: one
// thread per object.
#pragma once

#include <cstdint>
#include <vector>

#include "common/core/status.h"
#include "common/improve/action_codec.h"
#include "common/improve/adam.h"
#include "common/improve/critic.h"
#include "common/improve/exploration.h"
#include "common/improve/replay.h"
#include "common/net/inference.h"
#include "common/net/network.h"

namespace mimic::improve {

// One pass per discrete action.
inline constexpr int kPasses = net::kNumActions;

// The action part of pass k's input (kCriticActionSize floats): one-hot k, then `params` (the six
// normalised parameters) in action k's slots and 0 elsewhere.
void MaskedAction(int k, const float* params, float* action);
// The first index of the largest of the four action weights (a stored action's discrete choice).
int ChosenAction(const float* weights);
// The Q network's inputs of n states, kPasses rows per state (row kPasses j + k: state j, action
// k), from the states (state_size x n) and their normalised parameters (kNumParams x n).
void MultiPassInputs(const float* states, int state_size, const float* params, int n,
                     std::vector<float>* out);
// The normalised parameters the network plays (kNumParams floats) from one sample's outputs.
void PlayedParams(const float* outputs, const net::OutputLayout& layout, const float* features,
                  float* params);

struct MpDqnOptions {
  std::vector<int> q_hidden = {256, 128, 64};
  uint64_t q_seed = 1;
  // PaDdpgOptions' rates (dqn-hfo's), so the two arms differ in the algorithm alone.
  AdamOptions q_adam{1e-3f};
  AdamOptions param_adam{1e-5f};
  float gamma = 0.99f;
  float tau = 0.001f;
  // Only invert_gradients matters: the policy never reads the action weights' softmax.
  CodecOptions codec;
  // The first K updates train Q by TD with the parameter network frozen (fitted Q on the mimic's
  // parameters, as PaDdpgOptions::actor_start).
  uint64_t param_start = 0;
  // DQfD's margin term (above): w_E by Update() call (UpdateQ alone uses its value at the calls
  // made so far, its start during a pretraining), and l. 0: none.
  LinearSchedule margin_weight{0.0, 0.0, 1};
  float margin = 0.8f;  // DQfD's
};

struct MpDqnStats {
  double q_loss = 0.0;       // L_Q before the step
  double mean_q = 0.0;       // mean Q(s, k, x) of the batch's stored actions
  double mean_target = 0.0;  // mean y
  double margin_loss = 0.0;  // L_E / w_E (0 without the margin term)
  double margin_weight = 0.0;
  // Labelled samples whose argmax_k Q(s, k, x(s)) is the teacher's action (with the margin term).
  int ranked_first = 0;
  int labelled = 0;
  double param_q = 0.0;  // mean over states of sum_k Q(s, k, x(s)) before the x step (0: none)
  double q_grad_norm = 0.0;
  double param_grad_norm = 0.0;
  bool param_stepped = false;
};

class MpDqn {
 public:
  // The parameter network starts as `param_net` (the mimic), its target a copy; Q from q_seed
  // (critic.h's initialisation). REQUIRES: batch_capacity >= 1. InvalidArgument for a bad Q spec.
  static Result<MpDqn> Create(const net::Network& param_net, const MpDqnOptions& options,
                              int batch_capacity);

  const MpDqnOptions& options() const { return options_; }
  const net::Network& param_net() const { return param_net_; }
  const net::Network& target_param_net() const { return target_param_net_; }
  const Critic& q() const { return q_; }
  Critic& mutable_q() { return q_; }
  const Critic& target_q() const { return target_q_; }
  uint64_t param_updates() const { return param_updates_; }
  uint64_t q_updates() const { return q_updates_; }

  // The TD targets y of a batch (n values), from the target networks.
  void Targets(const ReplayBatch& batch, float* y);
  // dL_Q/d(Q's parameters) of a batch into grads (q().num_parameters() floats), toward the TD
  // targets or the Monte Carlo returns, without a step; fills the Q stats.
  void QGradient(const ReplayBatch& batch, bool monte_carlo, double margin_weight, float* grads,
                 MpDqnStats* stats);
  // A Q step toward the TD targets, or toward the Monte Carlo returns (pretraining).
  MpDqnStats UpdateQ(const ReplayBatch& batch, bool monte_carlo = false);
  // dL_x/d(parameter network's parameters) of a batch into grads (param_net().layout()
  // .total_floats() floats; padding left as it is), without a step.
  void ParamGradient(const ReplayBatch& batch, float* grads, MpDqnStats* stats);
  // A step of the parameter network alone (Q and the targets untouched).
  MpDqnStats UpdateParams(const ReplayBatch& batch);
  // The whole update: Q step, x step (from the param_start-th call on), soft target updates.
  MpDqnStats Update(const ReplayBatch& batch);

 private:
  MpDqn(const net::Network& param_net, const MpDqnOptions& options, Critic q, int capacity);
  // Adds L_E's gradient (weight w_E) to grads; fills the margin's stats.
  void MarginGradient(const ReplayBatch& batch, double weight, float* grads, MpDqnStats* stats);

  MpDqnOptions options_;
  int capacity_;
  net::Network param_net_;
  net::Network target_param_net_;
  Critic q_;
  Critic target_q_;
  Adam q_adam_;
  Adam param_adam_;
  net::Workspace param_ws_;
  net::Workspace target_ws_;
  CriticPass pass_;
  CriticPass target_pass_;
  CriticPass param_pass_;
  CriticPass margin_pass_;
  std::vector<float> margin_grads_;
  std::vector<float> inputs_;
  std::vector<float> params_;
  std::vector<float> q_values_;
  std::vector<float> y_;
  std::vector<float> dq_;
  std::vector<float> q_grads_;
  std::vector<float> d_inputs_;
  std::vector<float> param_grads_;
  uint64_t update_calls_ = 0;
  uint64_t param_updates_ = 0;
  uint64_t q_updates_ = 0;
};

// The acting side: copies of a parameter network and a Q network (a published version).
class MpDqnPolicy {
 public:
  MpDqnPolicy(const net::Network& param_net, const Critic& q);

  const net::OutputLayout& layout() const { return layout_; }
  // Q(s, k, x_k(s)) of one state for the four actions.
  void QValues(const float* features, float* q);
  // The parameter network's outputs for one state (layout().size() floats) with the four action
  // logits replaced by Q(s, k, x_k(s)): Decide, and Explore with epsilon and sigma 0, on them play
  // argmax_k Q (lowest k on ties) with the parameter network's parameters exactly.
  void Outputs(const float* features, float* outputs);
  // The greedy decision: argmax_k Q with the parameter network's parameters.
  net::Decision Act(const float* features);

 private:
  net::InferenceNet param_net_;
  Critic q_;
  net::OutputLayout layout_;
  CriticPass pass_;
  std::vector<float> outputs_;
  std::vector<float> decided_;
  std::vector<float> inputs_;
};

}  // namespace mimic::improve
