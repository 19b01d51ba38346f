# world: the agent-side view (WorldState in the agent's own frame), actions and trial statuses.
add_library(mimic_world INTERFACE)
target_link_libraries(mimic_world INTERFACE mimic_core mimic_soccer)
