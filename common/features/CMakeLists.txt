# features: HFO low-level feature extraction (paper and current profiles, SPEC.md section 11),
# and the profiles' protobuf form.
add_library(mimic_features feature_extractor.cc profile_proto.cc)
target_link_libraries(mimic_features PUBLIC mimic_world mimic_soccer mimic_proto mimic_core)
