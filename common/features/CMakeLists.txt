# features: HFO low-level feature extraction (paper and current profiles, SPEC.md section 11).
add_library(mimic_features feature_extractor.cc)
target_link_libraries(mimic_features PUBLIC mimic_world mimic_core)
