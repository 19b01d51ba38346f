# policies: the teachers, the keeper and the mimic policy (all world::Policy).
add_library(mimic_policies deterministic_teacher.cc factory.cc helios_teacher.cc keeper.cc
            kick_oracle.cc mimic_policy.cc motion.cc stochastic_teacher.cc)
target_link_libraries(mimic_policies PUBLIC mimic_world mimic_soccer mimic_core mimic_features
                      mimic_net mimic_storage mimic_proto)
