# The Python module auvlab (pybind11, Debian's pybind11-dev): build/python/auvlab/ on PYTHONPATH.
# Debian's interpreter, whatever else is first on PATH (a pyenv shim, a venv): its numpy and pytest
# are the packaged ones, and the module is built for its ABI.
set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the Python the module is built for")
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)
pybind11_add_module(_auvlab MODULE NO_EXTRAS auvlab_module.cpp)  # no LTO: a fast, quiet build
target_link_libraries(_auvlab PRIVATE auvlab::core)  # the core layers only, not the application layer
set(AUVLAB_PYTHON_DIR ${CMAKE_BINARY_DIR}/python)
set_target_properties(_auvlab PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${AUVLAB_PYTHON_DIR}/auvlab)
# Every Python file of the package, copied (configure_file re-runs cmake when one changes).
file(GLOB AUVLAB_PYTHON_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/auvlab/*.py)
foreach(source ${AUVLAB_PYTHON_SOURCES})
  get_filename_component(name ${source} NAME)
  configure_file(${source} ${AUVLAB_PYTHON_DIR}/auvlab/${name} COPYONLY)
endforeach()
auvlab_warnings(_auvlab)
# Where auvlab.gym finds the shipped scenes (the source tree's scenes/; $AUVLAB_SCENE_DIR overrides it).
file(WRITE ${AUVLAB_PYTHON_DIR}/auvlab/_paths.py "SCENE_DIR = r\"${PROJECT_SOURCE_DIR}/scenes\"\n")
