# Qualitative abstraction (paper II.A, eqs 5-8): metric detections to symbols
# and per-frame context facts.
semloc_library(context
  SOURCES symbol_model.cc context_facts.cc
  DEPS semloc_common semloc_map semloc_log semloc_kb)
semloc_test(semloc_context_test
  SOURCES symbol_model_test.cc context_facts_test.cc
  DEPS semloc_context)
