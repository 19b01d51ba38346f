// Adam (Kingma & Ba 2015) over one flat parameter buffer, the optimizer PA-DDPG trained its actor
// and critic with (mhauskn/dqn-hfo's defaults: learning rates 1e-5 for the actor and 1e-3 for the
// critic, beta1 0.95, beta2 0.999, gradients clipped at 10; the defaults here are Adam's beta1 0.9
// and no clipping, dqn-hfo's are options):
//   g <- g min(1, clip_norm / |g|)   when clip_norm > 0, |g| the L2 norm of the whole buffer's
//                                    gradient (Caffe's SolverParameter.clip_gradients, which
//                                    dqn-hfo set to 10 for the actor's and the critic's solvers)
//   m  = beta1 m + (1 - beta1) g
//   v  = beta2 v + (1 - beta2) g^2
//   w -= lr (m / (1 - beta1^t)) / (sqrt(v / (1 - beta2^t)) + epsilon)
// In float, element by element (t counts steps from 1). The mimic network's padding floats get
// zero gradient and so stay zero.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mimic::improve {

struct AdamOptions {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
  // The L2 norm the whole gradient is scaled down to when above it (0: no clipping).
  float clip_norm = 0.0f;
};

class Adam {
 public:
  Adam(size_t count, const AdamOptions& options)
      : options_(options), m_(count, 0.0f), v_(count, 0.0f) {}

  const AdamOptions& options() const { return options_; }
  void set_learning_rate(float rate) { options_.learning_rate = rate; }
  uint64_t steps() const { return steps_; }
  size_t size() const { return m_.size(); }
  // The L2 norm of the last step's gradient before any clipping (0 before the first step).
  double last_norm() const { return last_norm_; }

  // The learning state (a checkpoint's): the moments and the step count. SetState refuses
  // (returns false, the state untouched) moments of another size.
  const std::vector<float>& first_moments() const { return m_; }
  const std::vector<float>& second_moments() const { return v_; }
  bool SetState(const std::vector<float>& m, const std::vector<float>& v, uint64_t steps) {
    if (m.size() != m_.size() || v.size() != v_.size()) return false;
    m_ = m;
    v_ = v;
    steps_ = steps;
    return true;
  }

  // One step on params[0, size()) from grads[0, size()).
  void Step(float* params, const float* grads) {
    ++steps_;
    const double t = static_cast<double>(steps_);
    const float c1 = static_cast<float>(1.0 - std::pow(double{options_.beta1}, t));
    const float c2 = static_cast<float>(1.0 - std::pow(double{options_.beta2}, t));
    const float b1 = options_.beta1, b2 = options_.beta2;
    const float lr = options_.learning_rate, eps = options_.epsilon;
    double sum = 0.0;
    for (size_t i = 0; i < m_.size(); ++i) sum += double{grads[i]} * grads[i];
    last_norm_ = std::sqrt(sum);
    const float scale = options_.clip_norm > 0.0f && last_norm_ > options_.clip_norm
                            ? static_cast<float>(options_.clip_norm / last_norm_)
                            : 1.0f;
    for (size_t i = 0; i < m_.size(); ++i) {
      const float g = grads[i] * scale;
      m_[i] = b1 * m_[i] + (1.0f - b1) * g;
      v_[i] = b2 * v_[i] + (1.0f - b2) * (g * g);
      params[i] -= lr * (m_[i] / c1) / (std::sqrt(v_[i] / c2) + eps);
    }
  }

 private:
  AdamOptions options_;
  std::vector<float> m_;
  std::vector<float> v_;
  uint64_t steps_ = 0;
  double last_norm_ = 0.0;
};

}  // namespace mimic::improve
