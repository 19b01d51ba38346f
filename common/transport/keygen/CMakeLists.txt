# mimic-keygen: writes the CURVE key files the daemons' --curve-key, --learner-key and allow-list
# flags read (common/transport/curve.h). A thin tool over the transport, as mimic-server is over sim.
add_executable(mimic-keygen main.cc)
target_link_libraries(mimic-keygen PRIVATE mimic_transport mimic_storage mimic_core CLI11::CLI11)
mimic_executable_version(mimic-keygen)
