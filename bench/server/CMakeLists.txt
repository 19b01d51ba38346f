add_executable(synch_client synch_client.cc)
