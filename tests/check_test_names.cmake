# Fails when a Catch test name holds a semicolon: catch_discover_tests cuts the CTest command
# there, the truncated name matches no test case, and the "test" passes without running (three
# did, found 2026-12-20). Run by the suite as meta.test_names_run_under_ctest.
# (Catch 2 exits with the number of tests listed, so only an empty list is an error.)
execute_process(COMMAND ${TESTS} --list-test-names-only OUTPUT_VARIABLE names)
if(names STREQUAL "")
  message(FATAL_ERROR "${TESTS} --list-test-names-only listed no test")
endif()
string(FIND "${names}" ";" at)
if(NOT at EQUAL -1)
  string(SUBSTRING "${names}" 0 ${at} before)
  string(FIND "${before}" "\n" line_start REVERSE)
  math(EXPR line_start "${line_start} + 1")
  string(SUBSTRING "${names}" ${line_start} 120 name)
  message(FATAL_ERROR "a test name holds a semicolon, so CTest would never run it: ${name}")
endif()
