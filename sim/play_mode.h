// Play modes: the simulator uses the protocol's enum (common/rcss/enums.h), so each mode's wire
// string lives in one place. Here: the groups of modes the step and the referees distinguish.
#pragma once

#include "common/rcss/enums.h"

namespace mimic::sim {

using PlayMode = rcss::PlayMode;

// Modes in which the clock stops and objects still move (SPEC.md section 4, step 3).
bool IsStoppageMode(PlayMode mode);
// Modes in which a kick fails ("kick fault").
bool KickForbidden(PlayMode mode);
bool IsPenaltyShootOut(PlayMode mode);

}  // namespace mimic::sim
