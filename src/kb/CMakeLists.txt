# The fact store (kb/README.md): typed relations, interned symbols, indexes,
# SQLite persistence and the facts loaders.

# schema/kb.sql is compiled into the library, so `semloc kb init` needs no
# file at run time; editing it re-runs the configure step.
file(READ ${PROJECT_SOURCE_DIR}/schema/kb.sql SEMLOC_KB_SCHEMA_SQL)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/schema/kb.sql)
configure_file(kb_schema.cc.in ${CMAKE_CURRENT_BINARY_DIR}/kb_schema.cc @ONLY)

semloc_library(kb
  SOURCES value.cc symbol_table.cc relation.cc database.cc sqlite_store.cc fact_loader.cc
          ${CMAKE_CURRENT_BINARY_DIR}/kb_schema.cc
  DEPS semloc_common SQLite::SQLite3 nlohmann_json::nlohmann_json)
semloc_test(semloc_kb_test
  SOURCES relation_test.cc hash_test.cc large_array_test.cc symbol_table_test.cc
          database_test.cc sqlite_store_test.cc fact_loader_test.cc
  DEPS semloc_kb semloc_test_support SQLite::SQLite3)
