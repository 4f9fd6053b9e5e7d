# scripts/reproduction.sh: docs/reproduction.md regenerated into a temporary folder must equal the
# committed one (the source study's cases, its open inputs calibrated; about 25 s). The sweep
# inside runs two workers, hence both of the machine's slots.
add_test(NAME reproduction_report
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test_reproduction_report.sh $<TARGET_FILE:busride>
          ${BUSRIDE_SOURCE_DIR})
set_tests_properties(reproduction_report PROPERTIES PROCESSORS 2 TIMEOUT 300)
