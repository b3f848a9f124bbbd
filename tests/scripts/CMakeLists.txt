# The scripts' Python parts on small inputs made by the tests themselves: the output comparison
# (scripts/compare-outputs.py) and the held-out summary (scripts/heldout_summary.py).
find_program(HULLCAP_SCRIPTS_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(HULLCAP_SCRIPTS_PYTHON NAMES python3)
if(NOT HULLCAP_SCRIPTS_PYTHON)
  message(WARNING "python3 not found: the scripts' tests are not registered")
  return()
endif()

add_test(NAME compare_outputs_test
  COMMAND ${HULLCAP_SCRIPTS_PYTHON} -m unittest -v compare_outputs_test
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(compare_outputs_test PROPERTIES LABELS scripts TIMEOUT 60
  ENVIRONMENT "HULLCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")

# The held-out summary (scripts/heldout_summary.py) on small outputs in the benchmarks' formats.
add_test(NAME heldout_summary_test
  COMMAND ${HULLCAP_SCRIPTS_PYTHON} -m unittest -v heldout_summary_test
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(heldout_summary_test PROPERTIES LABELS scripts TIMEOUT 60
  ENVIRONMENT "HULLCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1")
