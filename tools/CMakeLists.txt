# The CLI: build/bigrasp. Each command family is compiled in when its file and layer exist, so the
# binary always builds; the families are listed here with the library they need.
set(BIGRASP_CLI_SOURCES main.cc commands.cc)
set(BIGRASP_CLI_LIBS bigrasp_core)
set(BIGRASP_CLI_DEFS)
# bigrasp_cli_family(NAME file.cc lib1 [lib2 ...]): compiled in when the file and all libs exist.
function(bigrasp_cli_family name file)
  set(ok TRUE)
  foreach(lib ${ARGN})
    if(NOT TARGET ${lib})
      set(ok FALSE)
    endif()
  endforeach()
  if(ok AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${file})
    set(BIGRASP_CLI_SOURCES ${BIGRASP_CLI_SOURCES} ${file} PARENT_SCOPE)
    set(BIGRASP_CLI_LIBS ${BIGRASP_CLI_LIBS} ${ARGN} PARENT_SCOPE)
    set(BIGRASP_CLI_DEFS ${BIGRASP_CLI_DEFS} BIGRASP_HAVE_${name}_COMMANDS PARENT_SCOPE)
  endif()
endfunction()
bigrasp_cli_family(ROBOT cmd_robot.cc bigrasp_kinematics bigrasp_robot_setup)
bigrasp_cli_family(OBJECT cmd_object.cc bigrasp_medial bigrasp_render bigrasp_planner)  # planner: ObjectCenterOfMass
bigrasp_cli_family(REACH cmd_reach.cc bigrasp_reach bigrasp_render)
bigrasp_cli_family(ROBOT_CHECK cmd_robot_check.cc bigrasp_robot_setup bigrasp_planner bigrasp_grasp bigrasp_render)
bigrasp_cli_family(GRASP cmd_grasp.cc bigrasp_planner bigrasp_grasp bigrasp_medial bigrasp_render)
bigrasp_cli_family(PLAN cmd_plan.cc bigrasp_pipeline bigrasp_planner bigrasp_db bigrasp_render)
bigrasp_cli_family(DB cmd_db.cc bigrasp_db bigrasp_interop bigrasp_kinematics)
bigrasp_cli_family(DB_RECHECK cmd_db_recheck.cc bigrasp_query bigrasp_db bigrasp_geometry)
bigrasp_cli_family(DB_MERGE cmd_db_merge.cc bigrasp_db)
bigrasp_cli_family(DB_REPORT cmd_db_report.cc bigrasp_db bigrasp_render bigrasp_planner nlohmann_json::nlohmann_json)
bigrasp_cli_family(QUERY cmd_query.cc bigrasp_query bigrasp_db bigrasp_render)
# validate: always compiled (a build without MuJoCo says so); the physics layer when BIGRASP_MUJOCO.
if(TARGET bigrasp_physics)
  bigrasp_cli_family(VALIDATE cmd_validate.cc bigrasp_query bigrasp_db bigrasp_physics bigrasp_render bigrasp_grasp)
else()
  bigrasp_cli_family(VALIDATE cmd_validate.cc bigrasp_query bigrasp_db)
endif()

if(BIGRASP_HAVE_PLAN_COMMANDS IN_LIST BIGRASP_CLI_DEFS)
  list(APPEND BIGRASP_CLI_SOURCES render_grasps.cc grasp_gltf.cc)  # pictures and glTF scenes of planned grasps (plan, render, db report)
  list(APPEND BIGRASP_CLI_LIBS bigrasp_interop)
endif()
if(BIGRASP_HAVE_QUERY_COMMANDS IN_LIST BIGRASP_CLI_DEFS)
  list(APPEND BIGRASP_CLI_SOURCES placement_png.cc)  # query --base-placement --png (the query library draws nothing)
endif()
if(BIGRASP_HAVE_DB_REPORT_COMMANDS IN_LIST BIGRASP_CLI_DEFS)
  list(APPEND BIGRASP_CLI_SOURCES db_report.cc)  # db report: the numbers, text and HTML
  if(NOT render_grasps.cc IN_LIST BIGRASP_CLI_SOURCES)
    list(APPEND BIGRASP_CLI_SOURCES render_grasps.cc grasp_gltf.cc)  # its pictures and 3D scenes
    list(APPEND BIGRASP_CLI_LIBS bigrasp_interop)
  endif()
  # db report --html's 3D view: three.js r111 from Debian's libjs-three (three.min.js, the GLTFLoader
  # and OrbitControls of its examples/js), copied into the binary at build time with the viewer's own
  # script (tools/report_viewer.js), so the report folder needs no network and no installed package.
  set(THREE_DIR /usr/share/javascript/three)
  set(BIGRASP_VIEWER_FILES ${THREE_DIR}/build/three.min.js ${THREE_DIR}/examples/js/loaders/GLTFLoader.js
                           ${THREE_DIR}/examples/js/controls/OrbitControls.js ${CMAKE_CURRENT_SOURCE_DIR}/report_viewer.js)
  set(have_three TRUE)
  foreach(f ${BIGRASP_VIEWER_FILES})
    if(NOT EXISTS ${f})
      set(have_three FALSE)
    endif()
  endforeach()
  if(have_three)
    set(gen ${CMAKE_BINARY_DIR}/generated/tools/report_viewer_js.h)
    string(REPLACE ";" "|" files_arg "${BIGRASP_VIEWER_FILES}")
    add_custom_command(OUTPUT ${gen}
      COMMAND ${CMAKE_COMMAND} -DOUT=${gen} "-DFILES=${files_arg}" -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake
      DEPENDS ${BIGRASP_VIEWER_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_files.cmake VERBATIM)
    list(APPEND BIGRASP_CLI_SOURCES ${gen})
    list(APPEND BIGRASP_CLI_DEFS BIGRASP_HAVE_THREE_JS)
  else()
    message(STATUS "db report --html: no 3D view (install libjs-three: scripts/setup.sh)")
  endif()
endif()
if(BIGRASP_SANITIZE)
  # A dlclose that keeps modules loaded, so LeakSanitizer can name Open MPI's components
  # (tests/sanitizers/keep_modules_loaded.cc, lsan.supp).
  list(APPEND BIGRASP_CLI_SOURCES ${CMAKE_SOURCE_DIR}/tests/sanitizers/keep_modules_loaded.cc)
endif()
add_executable(bigrasp ${BIGRASP_CLI_SOURCES})
target_include_directories(bigrasp PRIVATE ${CMAKE_SOURCE_DIR} ${CMAKE_BINARY_DIR}/generated)
target_compile_definitions(bigrasp PRIVATE ${BIGRASP_CLI_DEFS})
target_link_libraries(bigrasp PRIVATE ${BIGRASP_CLI_LIBS} CLI11::CLI11 bigrasp_warnings)
set_target_properties(bigrasp PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})
