# The rule engine (rules/README in the headers): lexer -> preprocessor -> parser -> AST ->
# analysis -> plan -> engine (+ provenance), facts I/O, frame sessions.
semloc_library(rules
  SOURCES ast.cc diagnostics.cc lexer.cc preprocessor.cc parser.cc functors.cc analysis.cc plan.cc engine.cc
          provenance.cc facts_io.cc runner.cc frame_session.cc static_index.cc query.cc
          knowledge_base.cc text_constraint.cc
  DEPS semloc_kb semloc_common nlohmann_json::nlohmann_json PkgConfig::RE2)
semloc_test(semloc_rules_test
  SOURCES lexer_test.cc preprocessor_test.cc parser_test.cc analysis_test.cc engine_test.cc frame_session_test.cc
          query_test.cc rules_cli_test.cc knowledge_base_test.cc
          static_index_test.cc text_constraint_test.cc
  DEPS semloc_rules semloc_test_support SQLite::SQLite3)
# Rule authoring tools: semloc rules test | fmt | lint (rules/README.md).
add_subdirectory(authoring)
