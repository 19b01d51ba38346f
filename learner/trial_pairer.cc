#include "learner/trial_pairer.h"

#include <algorithm>

#include "common/improve/action_codec.h"
#include "common/net/loss.h"
#include "common/world/action.h"

namespace mimic::learner {

TrialPairer::TrialPairer(float gamma, const net::OutputLayout& layout, size_t max_pending_trials)
    : gamma_(gamma), layout_(layout), max_pending_(std::max<size_t>(1, max_pending_trials)) {}

size_t TrialPairer::Add(const proto::Transition& t, improve::Replay* replay) {
  if (!t.has_played()) {
    ++counters_.unplayed;
    return 0;
  }
  max_acting_version_ = std::max(max_acting_version_, t.acting_version());
  const proto::PlayedStep& p = t.played();
  Step s;
  s.step = t.step();
  s.features.assign(t.features().begin(), t.features().end());
  for (int k = 0; k < improve::kActionWeights; ++k) s.action[k] = p.weights(k);
  for (int k = 0; k < net::kNumParams; ++k) {
    s.action[improve::kActionWeights + k] = improve::NormalizeParam(k, p.params(k));
  }
  s.reward = p.reward();
  s.terminal = p.terminal();
  s.teacher_action = static_cast<uint8_t>(t.action());
  for (int k = 0; k < net::kNumParams; ++k) s.teacher_params[k] = t.params(k);
  s.teacher_params[world::kKickDirection] =
      net::KickDirectionLabel(s.teacher_params[world::kKickDirection], s.features.data(), layout_);
  s.version = t.acting_version();
  const auto key = std::make_pair(t.actor_id(), t.trial_id());
  auto it = pending_.find(key);
  if (it == pending_.end()) {
    if (pending_.size() >= max_pending_) {
      pending_.erase(pending_.begin());
      ++counters_.evicted_trials;
    }
    it = pending_.emplace(key, std::vector<Step>{}).first;
  }
  const bool terminal = s.terminal;
  it->second.push_back(std::move(s));
  size_t inserted = 0;
  if (terminal) {
    inserted = Flush(it->second, replay);
    pending_.erase(it);
  }
  counters_.pending_trials = pending_.size();
  return inserted;
}

size_t TrialPairer::Flush(std::vector<Step>& steps, improve::Replay* replay) {
  std::stable_sort(steps.begin(), steps.end(),
                   [](const Step& a, const Step& b) { return a.step < b.step; });
  // One of each step, the first seen.
  const auto last = std::unique(steps.begin(), steps.end(),
                                [](const Step& a, const Step& b) { return a.step == b.step; });
  counters_.duplicates += static_cast<uint64_t>(steps.end() - last);
  steps.erase(last, steps.end());
  // The trial ends at its first terminal step; anything recorded after it is not part of it.
  const auto end =
      std::find_if(steps.begin(), steps.end(), [](const Step& s) { return s.terminal; });
  const int n = static_cast<int>(end - steps.begin()) + 1;
  rewards_.resize(static_cast<size_t>(n));
  returns_.resize(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) rewards_[i] = steps[i].reward;
  improve::MonteCarloReturns(rewards_.data(), n, gamma_, returns_.data());
  size_t inserted = 0;
  for (int i = 0; i < n; ++i) {
    const Step& s = steps[i];
    const bool terminal = i == n - 1;
    if (!terminal && steps[i + 1].step != s.step + 1) {
      ++counters_.unpaired;
      continue;
    }
    improve::Transition tr;
    tr.state = s.features.data();
    tr.next_state = terminal ? s.features.data() : steps[i + 1].features.data();
    std::copy(s.action.begin(), s.action.end(), tr.action);
    tr.reward = s.reward;
    tr.terminal = terminal;
    tr.mc_return = returns_[i];
    tr.teacher_action = s.teacher_action;
    std::copy(s.teacher_params.begin(), s.teacher_params.end(), tr.teacher_params);
    tr.policy_version = s.version;
    replay->Insert(tr);
    ++inserted;
  }
  counters_.inserted += inserted;
  ++counters_.trials;
  return inserted;
}

}  // namespace mimic::learner
