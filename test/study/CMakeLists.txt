# docs/study.md cannot go stale silently: run studies the doc uses with this build and check that
# every table tools/study_tables.py prints for them appears verbatim in the doc.
add_test(NAME study.doc_tables
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_doc_tables.py
          $<TARGET_FILE:omni> ${PROJECT_SOURCE_DIR} ${CMAKE_CURRENT_BINARY_DIR}/out
          paper_matrix rounding mechanism)
set_tests_properties(study.doc_tables PROPERTIES TIMEOUT 120 LABELS study)
