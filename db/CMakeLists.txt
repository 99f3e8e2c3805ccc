# db: the grasp database (SQLite). Depends on core only; SQLite and nlohmann-json stay PRIVATE.
# The schema's single source is schemas/grasp_db.sql: it is embedded at configure time into a
# generated header (re-run automatically when the .sql changes).
set(BIGRASP_DB_SCHEMA ${CMAKE_SOURCE_DIR}/schemas/grasp_db.sql)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${BIGRASP_DB_SCHEMA})
file(READ ${BIGRASP_DB_SCHEMA} BIGRASP_DB_SCHEMA_SQL)
string(REGEX MATCH "PRAGMA user_version = ([0-9]+);" _match "${BIGRASP_DB_SCHEMA_SQL}")
if(NOT CMAKE_MATCH_1)
  message(FATAL_ERROR "schemas/grasp_db.sql: no 'PRAGMA user_version = N;' line")
endif()
set(BIGRASP_DB_SCHEMA_VERSION ${CMAKE_MATCH_1})
set(BIGRASP_DB_GENERATED ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(WRITE ${BIGRASP_DB_GENERATED}/db/grasp_db_schema.h.tmp
  "// Generated from schemas/grasp_db.sql by db/CMakeLists.txt. Do not edit.\n"
  "#pragma once\n"
  "namespace bigrasp::db {\n"
  "inline constexpr int kGraspDbSchemaVersion = ${BIGRASP_DB_SCHEMA_VERSION};\n"
  "inline constexpr const char* kGraspDbSchemaSql = R\"bigrasp_sql(${BIGRASP_DB_SCHEMA_SQL})bigrasp_sql\";\n"
  "}  // namespace bigrasp::db\n")
configure_file(${BIGRASP_DB_GENERATED}/db/grasp_db_schema.h.tmp
               ${BIGRASP_DB_GENERATED}/db/grasp_db_schema.h COPYONLY)

add_library(bigrasp_db
  records.cc
  grasp_db.cc
  grasp_db_migrate.cc
  grasp_db_catalog.cc
  grasp_db_coa.cc
  grasp_db_grasps.cc
  grasp_db_summaries.cc
  grasp_db_inspect.cc
  grasp_db_physics.cc
  grasp_db_verify.cc
  grasp_db_export.cc
  grasp_db_columns.cc
  grasp_writer.cc
  digest.cc
  merge.cc
)
target_include_directories(bigrasp_db PUBLIC ${CMAKE_SOURCE_DIR}
                           PRIVATE ${BIGRASP_DB_GENERATED})
target_link_libraries(bigrasp_db
  PUBLIC bigrasp_core Threads::Threads
  PRIVATE SQLite::SQLite3 nlohmann_json::nlohmann_json bigrasp_warnings)
