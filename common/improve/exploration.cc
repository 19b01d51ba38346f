#include "common/improve/exploration.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "common/net/inference.h"
#include "common/net/loss.h"

namespace mimic::improve {

double StandardNormal(Rng& rng) {
  const double u1 = 1.0 - rng.Uniform01();  // (0, 1]: log is finite
  const double u2 = rng.Uniform01();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

Explored Explore(const float* outputs, const net::OutputLayout& layout, const float* features,
                 const CodecOptions& codec, double epsilon, double sigma, Rng& rng) {
  net::Decision d = net::InferenceNet::Decide(outputs, layout, features);
  const double u = rng.Uniform01();
  const int other = static_cast<int>(rng.UniformInt(net::kNumActions));
  double noise[net::kNumParams];
  for (double& z : noise) z = StandardNormal(rng);

  Explored e;
  const int greedy = static_cast<int>(d.action);
  int played = greedy;
  if (u < epsilon) {
    played = other;
    e.random_action = other != greedy;
  }
  if (sigma > 0.0) {
    for (int s = 0; s < net::kNumParams; ++s) {
      const double v = d.params[s] + sigma * HalfRange(s) * noise[s];
      d.params[s] =
          static_cast<float>(net::IsDirectionSlot(s) ? net::WrapDegrees(v)
                                                     : std::clamp(v, world::kParamRanges[s].lo,
                                                                  world::kParamRanges[s].hi));
    }
  }
  e.action.type = static_cast<world::ActionType>(played);
  for (int s = 0; s < net::kNumParams; ++s) {
    e.action.params[s] =
        world::ParamBelongsTo(e.action.type, s) ? static_cast<double>(d.params[s]) : 0.0;
  }
  ActionWeights(outputs, codec.temperature, e.critic_action);
  if (played != greedy) std::swap(e.critic_action[played], e.critic_action[greedy]);
  for (int s = 0; s < net::kNumParams; ++s) {
    e.critic_action[kActionWeights + s] = NormalizeParam(s, d.params[s]);
  }
  return e;
}

}  // namespace mimic::improve
