# Tests of the CLI as a user runs it (subprocesses of build/bigrasp).
bigrasp_add_test(test_tools
  THREADED "PlanBudget.SameSeedOneAndTwoThreadsGiveTheSameRowsAndTheSameExhaustedDecision:PlanLibrary.NeverLeavesAnObjectRunning"  # the CLI: pool, progress thread
  SOURCES plan_resume_test.cc plan_budget_test.cc db_migrate_test.cc
  LIBS bigrasp_db bigrasp_geometry bigrasp_core nlohmann_json::nlohmann_json SQLite::SQLite3)
add_dependencies(test_tools bigrasp)
bigrasp_add_test(test_tools_grasp SOURCES grasp_try_test.cc LIBS bigrasp_db bigrasp_core)
add_dependencies(test_tools_grasp bigrasp)
# A successful query --solve end to end (plan, reach build, query --solve; the printed configuration
# checked by tree FK). query/query.h only for SolveOptions' tolerances.
bigrasp_add_test(test_tools_query SOURCES query_solve_cli_test.cc
  LIBS bigrasp_db bigrasp_kinematics bigrasp_core nlohmann_json::nlohmann_json)
add_dependencies(test_tools_query bigrasp)
# db merge / db digest: the refused merge's error line and exit code, a missing input, digests.
bigrasp_add_test(test_tools_merge SOURCES db_merge_cli_test.cc LIBS bigrasp_db bigrasp_core)
add_dependencies(test_tools_merge bigrasp)
# db report: the numbers against the database, HTML escaping, and a headless Chromium screenshot.
if(TARGET bigrasp_render)
  bigrasp_add_test(test_tools_report SOURCES db_report_test.cc ${CMAKE_SOURCE_DIR}/tools/db_report.cc
    LIBS bigrasp_db bigrasp_interop bigrasp_render bigrasp_geometry bigrasp_core nlohmann_json::nlohmann_json)
  add_dependencies(test_tools_report bigrasp)
endif()
# Library runs across processes: mpirun (when built with MPI), shards + db merge, a killed worker.
bigrasp_add_test(test_tools_distributed SOURCES distributed_test.cc LIBS bigrasp_core nlohmann_json::nlohmann_json)
add_dependencies(test_tools_distributed bigrasp)
if(BIGRASP_MPI)
  target_compile_definitions(test_tools_distributed PRIVATE BIGRASP_TEST_MPI)
endif()
# Hostile inputs (issue 15, part 6): huge meshes, wrong units, NaN/inf grasps, URDF loops and 10,000
# links, profile paths outside their folder, damaged reach maps, a newer schema: one error line each,
# bounded memory (the child's peak RSS), files left as they are.
bigrasp_add_test(test_tools_hostile SOURCES hostile_inputs_test.cc
  LIBS bigrasp_core nlohmann_json::nlohmann_json SQLite::SQLite3)
add_dependencies(test_tools_hostile bigrasp)
# Storage (issue 15, parts 4 and 5): plan under a file size limit (disk full) resumes to the
# uninterrupted rows; db info / report / query / render as readers while plan writes.
bigrasp_add_test(test_tools_storage SOURCES plan_disk_full_test.cc db_readers_test.cc
  LIBS bigrasp_db bigrasp_core nlohmann_json::nlohmann_json SQLite::SQLite3)
add_dependencies(test_tools_storage bigrasp)

# Sanitizer instrumentation makes gcc's -Wmaybe-uninitialized report false positives (gcc's manual
# says so for -fsanitize): under -Werror the ASan build stopped on one inside libstdc++'s std::regex,
# which these three files use. Only there, only in sanitizer builds; Release keeps the warning.
if(BIGRASP_SANITIZE OR BIGRASP_TSAN)
  set_source_files_properties(grasp_try_test.cc db_report_test.cc db_readers_test.cc
                              PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
endif()
# The planner revision tripwire (issue 26): three fixed small plans whose db digests are pinned next
# to kPlannerRevision.
bigrasp_add_test(test_tools_tripwire SOURCES planner_tripwire_test.cc LIBS bigrasp_pipeline bigrasp_db bigrasp_core)
add_dependencies(test_tools_tripwire bigrasp)
# Scan meshes as they come (issue 27): inward-wound copies plan the outward mesh's grasps (db digest),
# punched meshes are repaired, a mesh left open says why and its object ends exhausted with that reason.
bigrasp_add_test(test_tools_scans SOURCES scan_repair_cli_test.cc LIBS bigrasp_geometry bigrasp_core)
add_dependencies(test_tools_scans bigrasp)
# bigrasp validate (MuJoCo physics check, issue 28): built when the physics layer is.
if(TARGET bigrasp_physics)
  bigrasp_add_test(test_tools_physics SOURCES validate_cli_test.cc LIBS bigrasp_db bigrasp_core)
  add_dependencies(test_tools_physics bigrasp)
endif()
