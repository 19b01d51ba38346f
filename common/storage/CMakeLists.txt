# storage: everything the daemons keep on disk, over one file-system seam (FileSystem, with a
# fault-injecting one for tests): framed record files, atomic replace, the learner's dataset log,
# JSON lines, and the CRC32 every file uses.
add_library(mimic_storage
  atomic_file.cc coding.cc dataset_log.cc fault_file_system.cc file_system.cc json_lines.cc
  record_file.cc)
target_link_libraries(mimic_storage PUBLIC mimic_core mimic_proto nlohmann_json::nlohmann_json
                      PRIVATE ZLIB::ZLIB)
