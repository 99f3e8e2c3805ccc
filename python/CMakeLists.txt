# The Python module `bigrasp` (docs/python.md): pybind11 bindings of the C++ layers (db, kinematics,
# query, pipeline), not of the CLI. Built into ${CMAKE_BINARY_DIR}/python/bigrasp/ (a package: the
# compiled _bigrasp extension and the pure-Python __init__.py with the record classes), so
#   PYTHONPATH=build/python python3 -c "import bigrasp"
# works from the source tree. Debian's python3 (python3-dev headers, python3-numpy) is the target
# interpreter; see the top-level CMakeLists.txt for how it is chosen.
pybind11_add_module(_bigrasp
  src/module.cc
  src/errors.cc
  src/database.cc
  src/robot.cc
  src/online.cc
  src/plan.cc
)
target_include_directories(_bigrasp PRIVATE ${CMAKE_SOURCE_DIR})
target_link_libraries(_bigrasp PRIVATE bigrasp_pipeline bigrasp_query bigrasp_db bigrasp_reach bigrasp_kinematics
                      bigrasp_collision bigrasp_geometry bigrasp_core bigrasp_warnings)
set(BIGRASP_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/bigrasp)
set_target_properties(_bigrasp PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${BIGRASP_PYTHON_DIR})
# The pure-Python part is copied next to the extension at build time (edits are picked up by a build).
add_custom_command(OUTPUT ${BIGRASP_PYTHON_DIR}/__init__.py
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/bigrasp/__init__.py
                           ${BIGRASP_PYTHON_DIR}/__init__.py
                   DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bigrasp/__init__.py)
add_custom_target(bigrasp_python_files ALL DEPENDS ${BIGRASP_PYTHON_DIR}/__init__.py)
add_dependencies(_bigrasp bigrasp_python_files)
add_custom_target(bigrasp_python DEPENDS _bigrasp bigrasp_python_files)
