// A feature profile's protobuf form (proto::FeatureProfile), to and from: transitions carry it,
// and a snapshot's architecture says which profile its network reads.
#pragma once

#include "common/core/status.h"
#include "common/features/feature_extractor.h"
#include "proto/mimic.pb.h"

namespace mimic::features {

proto::FeatureProfile ToProto(FeatureProfile profile);
// FEATURE_PROFILE_UNSPECIFIED reads as the paper's profile (snapshots written before profiles
// were recorded); kInvalidArgument for values this build does not know.
Result<FeatureProfile> ProfileFromProto(int profile);

}  // namespace mimic::features
