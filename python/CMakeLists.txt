# python: the mimic_hfo module, LARG/HFO's Python API over mimic's environments (pybind11).
# Built when pybind11 and the Python 3 headers are there (Debian: pybind11-dev, python3-dev).
set(PYBIND11_FINDPYTHON ON)
if(EXISTS /usr/bin/python3 AND NOT Python_EXECUTABLE)
  # Debian's interpreter, the one python3-numpy belongs to (a pyenv python3 may come first).
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG)
if(NOT pybind11_FOUND)
  message(WARNING "pybind11 not found: the mimic_hfo Python module is not built")
  return()
endif()
# The module's C++ side: HFO's agent API (hfo_agent.h) and the dataset reader (dataset_arrays.h).
add_library(mimic_python STATIC hfo_agent.cc dataset_arrays.cc)
target_link_libraries(mimic_python PUBLIC mimic_env mimic_features mimic_storage mimic_proto)
pybind11_add_module(mimic_hfo mimic_hfo.cc)
target_link_libraries(mimic_hfo PRIVATE mimic_python)
# Importable from the build tree: PYTHONPATH=build/python.
set_target_properties(mimic_hfo PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
