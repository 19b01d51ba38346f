// Adam (Kingma & Ba 2015) over one flat parameter buffer, the optimizer PA-DDPG trained its actor
// and critic with (mhauskn/dqn-hfo's defaults: learning rates 1e-5 for the actor and 1e-3 for the
// critic, beta1 0.95, beta2 0.999, gradients clipped at 10; here beta1 is Adam's 0.9 and nothing
// is clipped):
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
};

class Adam {
 public:
  Adam(size_t count, const AdamOptions& options)
      : options_(options), m_(count, 0.0f), v_(count, 0.0f) {}

  const AdamOptions& options() const { return options_; }
  void set_learning_rate(float rate) { options_.learning_rate = rate; }
  uint64_t steps() const { return steps_; }
  size_t size() const { return m_.size(); }

  // One step on params[0, size()) from grads[0, size()).
  void Step(float* params, const float* grads) {
    ++steps_;
    const double t = static_cast<double>(steps_);
    const float c1 = static_cast<float>(1.0 - std::pow(double{options_.beta1}, t));
    const float c2 = static_cast<float>(1.0 - std::pow(double{options_.beta2}, t));
    const float b1 = options_.beta1, b2 = options_.beta2;
    const float lr = options_.learning_rate, eps = options_.epsilon;
    for (size_t i = 0; i < m_.size(); ++i) {
      const float g = grads[i];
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
};

}  // namespace mimic::improve
