// The critic of the improvement mode: Q(s, a, x), an MLP over the state's features, the actor's
// four action weights and its six parameters (PA-DDPG's critic input, Hausknecht & Stone 2016),
// with leaky ReLU after every hidden layer and one linear output. Its own forward and backward
// passes, the backward one down to the inputs (the policy gradient needs dQ/d(action inputs)).
//
// Input layout, per sample (column-major: a sample's inputs contiguous):
//   [0, state_size)                      the state's features (the mimic network's input)
//   [state_size, state_size + 4)         the action weights (action_codec.h: the mimic's
//                                        softmax probabilities, or a stored transition's)
//   [state_size + 4, state_size + 10)    the six parameters, each mapped from its legal range
//                                        onto [-1, 1] (action_codec.h)
//
// Parameters: one flat buffer, per layer the weights (out x in, column-major) then the biases;
// gradients share the layout, so Adam and the soft target update are loops over one array.
//
// A plain implementation with Eigen's products (not common/net's GEMM: the critic is small, and
// its backward pass needs the input gradient common/net never computes); bit-identical for the
// same inputs and parameters on one machine (Eigen runs single-threaded here).
//
// Thread safety: concurrent Forward calls need their own CriticPass; Backward writes only the
// caller's buffers.
#pragma once

#include <cstddef>
#include <vector>

#include "common/core/rng.h"
#include "common/core/status.h"
#include "common/net/spec.h"

namespace mimic::improve {

// The action part of the critic's input: 4 action weights then 6 parameters.
inline constexpr int kActionWeights = net::kNumActions;                       // 4
inline constexpr int kCriticActionSize = net::kNumActions + net::kNumParams;  // 10

struct CriticSpec {
  int state_size = 58;
  // PA-DDPG's critic had 1024-512-256-128; a smaller default keeps an update cheap on 2 cores.
  std::vector<int> hidden_sizes = {256, 128, 64};
  float leaky_slope = 0.01f;

  int input_size() const { return state_size + kCriticActionSize; }
};

// Refused (InvalidArgument) when a size is not positive, a width above net::kMaxLayerWidth or
// the slope outside [0, 1].
Status ValidateCriticSpec(const CriticSpec& spec);

// What a forward pass keeps for its backward pass: every layer's pre-activation and activation.
// Allocated on first use for a batch size, then reused.
struct CriticPass {
  int n = 0;
  std::vector<std::vector<float>> pre;  // per layer: out x n, column-major
  std::vector<std::vector<float>> act;  // per hidden layer: out x n (the last layer's act = q)
  std::vector<float> input;             // input_size x n, a copy
  std::vector<float> grad_a;            // scratch for the backward pass
  std::vector<float> grad_b;
};

class Critic {
 public:
  static Result<Critic> Create(const CriticSpec& spec);

  const CriticSpec& spec() const { return spec_; }
  size_t num_parameters() const { return params_.size(); }
  float* parameters() { return params_.data(); }
  const float* parameters() const { return params_.data(); }

  // DDPG's initialisation (Lillicrap et al. 2016): hidden weights uniform in +-1/sqrt(fan in),
  // the output layer's in +-3e-3, biases 0; drawn from `rng` in buffer order.
  void InitUniform(Rng& rng);

  // Q of n samples: inputs is input_size() x n column-major; q gets n values. Keeps what
  // Backward needs in *pass. REQUIRES: n >= 1.
  void Forward(const float* inputs, int n, float* q, CriticPass* pass) const;

  // From dL/dq (n values) of the pass's samples: writes dL/d(parameters) to grads
  // (num_parameters() floats, overwritten) unless null, and dL/d(inputs) (input_size() x n) to
  // d_inputs unless null. REQUIRES: pass from Forward on these parameters.
  void Backward(CriticPass& pass, const float* dq, float* grads, float* d_inputs) const;

  // Layer l's weight (out x in, column-major) and bias offsets in the flat buffer.
  struct Layer {
    int in = 0;
    int out = 0;
    size_t weight_offset = 0;
    size_t bias_offset = 0;
  };
  const std::vector<Layer>& layers() const { return layers_; }

 private:
  explicit Critic(CriticSpec spec);
  CriticSpec spec_;
  std::vector<Layer> layers_;
  std::vector<float> params_;
};

// The regression loss L = 1/(2n) sum_j (q_j - y_j)^2 of n values toward targets y: dL/dq_j =
// (q_j - y_j) / n into dq, and what the logs report (each sum in double, in sample order).
struct RegressionLoss {
  double loss = 0.0;
  double mean_q = 0.0;
  double mean_target = 0.0;
};
RegressionLoss SquaredErrorGradient(const float* q, const float* y, int n, float* dq);

// target <- tau source + (1 - tau) target, element by element (DDPG's soft target update).
// REQUIRES: both count floats; tau in [0, 1].
void SoftUpdate(const float* source, float* target, size_t count, float tau);

}  // namespace mimic::improve
