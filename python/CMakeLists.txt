# The Python module auvlab (pybind11, Debian's pybind11-dev): build/python/auvlab/ on PYTHONPATH.
# Debian's interpreter, whatever else is first on PATH (a pyenv shim, a venv): its numpy and pytest
# are the packaged ones, and the module is built for its ABI.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_auvlab MODULE NO_EXTRAS auvlab_module.cpp)  # no LTO: a fast, quiet build
target_link_libraries(_auvlab PRIVATE auvlab::core)
set(AUVLAB_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set_target_properties(_auvlab PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_PYTHON_DIR}/auvlab)
configure_file(auvlab/__init__.py ${AUVLAB_PYTHON_DIR}/auvlab/__init__.py COPYONLY)
auvlab_warnings(_auvlab)
