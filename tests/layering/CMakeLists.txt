# The layers of docs/ARCHITECTURE.md against the code's includes and the simulator's link line.
add_test(NAME layering.check_layers
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/check_layers.sh ${PROJECT_SOURCE_DIR})
