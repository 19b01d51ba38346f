#include "common/features/profile_proto.h"

#include <string>

namespace mimic::features {

proto::FeatureProfile ToProto(FeatureProfile profile) {
  return profile == FeatureProfile::kCurrent ? proto::FEATURE_PROFILE_CURRENT
                                             : proto::FEATURE_PROFILE_PAPER;
}

Result<FeatureProfile> ProfileFromProto(int profile) {
  switch (profile) {
    case proto::FEATURE_PROFILE_UNSPECIFIED:
    case proto::FEATURE_PROFILE_PAPER:
      return FeatureProfile::kPaper;
    case proto::FEATURE_PROFILE_CURRENT:
      return FeatureProfile::kCurrent;
    default:
      return Status::InvalidArgument("unknown feature profile " + std::to_string(profile));
  }
}

}  // namespace mimic::features
