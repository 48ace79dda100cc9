# docs/study.md cannot go stale silently: run studies the doc uses with this build and check that
# every table tools/study_tables.py prints for them appears verbatim in the doc.
add_test(NAME study.doc_tables
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_tables.py
          $<TARGET_FILE:omni> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out
          paper_matrix rounding mechanism)
set_tests_properties(study.doc_tables PROPERTIES TIMEOUT 120 LABELS study)

# Three cells where the paper's law chatters: intelligent_robust meets every envelope criterion
# of docs/study.md section 6 there (tools/envelope_report.py; the full envelope is by hand).
add_test(NAME study.envelope_cells
  COMMAND ${Python3_EXECUTABLE} ${PROJECT_SOURCE_DIR}/tools/envelope_report.py --omni $<TARGET_FILE:omni>
          --study ${CMAKE_CURRENT_SOURCE_DIR}/envelope_cells.yaml --out ${CMAKE_CURRENT_BINARY_DIR}/out
          --expect-all-pass)
set_tests_properties(study.envelope_cells PROPERTIES TIMEOUT 60 LABELS study)
