// A diagnostic policy: the mimic chooses every action, but whenever it kicks on a cycle where the
// teacher would kick too, the teacher's kick power and direction are played. It answers "how much
// of the mimic's gap to its teacher is its kick parameters?" (docs/RESULTS.md, issue 12: against
// the keeper this policy scores as the teacher does, where the mimic alone scores a third of it).
// `--policy kick-oracle:PATH` in the evaluator, with the stochastic teacher.
//
// Two narrower scopes split the answer by the teacher's kind of kick: `kick-oracle-shots:PATH`
// corrects only the kicks the teacher plays at full power (99 or more: its shots, which it
// accelerates as much as it can), `kick-oracle-touches:PATH` only the softer ones (dribble
// touches, below about 60). `kick-oracle-shot-power:PATH` and `kick-oracle-shot-direction:PATH`
// split the shots further: only the teacher's power, or only its direction, is played there.
//
// The teacher is asked on every cycle, whatever is played, so its random draws follow the same
// sequence as when it plays alone. Not for training: its labels are the teacher's anyway.
#pragma once

#include <memory>

#include "common/policies/mimic_policy.h"
#include "common/world/policy.h"

namespace mimic::policies {

enum class KickOracleScope { kAll, kShots, kTouches };
// Which of the teacher's kick parameters a corrected kick takes.
enum class KickOracleParams { kBoth, kPower, kDirection };

class KickOracle final : public world::Policy {
 public:
  KickOracle(std::unique_ptr<world::Policy> mimic, std::unique_ptr<world::Policy> teacher,
             KickOracleScope scope = KickOracleScope::kAll,
             KickOracleParams params = KickOracleParams::kBoth)
      : mimic_(std::move(mimic)), teacher_(std::move(teacher)), scope_(scope), params_(params) {}

  void BeginTrial() override;
  world::Action Act(const world::WorldState& state) override;
  std::string_view name() const override;

  // Cycles on which the mimic kicked, and of those, the ones given the teacher's parameters.
  uint64_t mimic_kicks() const { return mimic_kicks_; }
  uint64_t corrected_kicks() const { return corrected_kicks_; }

 private:
  std::unique_ptr<world::Policy> mimic_;
  std::unique_ptr<world::Policy> teacher_;
  KickOracleScope scope_;
  KickOracleParams params_;
  uint64_t mimic_kicks_ = 0;
  uint64_t corrected_kicks_ = 0;
};

}  // namespace mimic::policies
