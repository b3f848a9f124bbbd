# The Python reader (python/hullcap) against files the built hullcap writes. Debian's interpreter is
# preferred (python3-numpy and python3-matplotlib come from Debian: scripts/install-deps.sh).
find_program(HULLCAP_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
find_program(HULLCAP_PYTHON NAMES python3)
if(NOT HULLCAP_PYTHON)
  message(WARNING "python3 not found: the Python reader's tests are not registered")
  return()
endif()

set(HULLCAP_PYTHON_DATA ${CMAKE_CURRENT_BINARY_DIR}/sessions)
# One scan and one short performance through every stage, shared by the reader's tests.
add_test(NAME python_sessions
  COMMAND ${HULLCAP_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/make_sessions.py $<TARGET_FILE:hullcap> ${HULLCAP_PYTHON_DATA})
set_tests_properties(python_sessions PROPERTIES FIXTURES_SETUP hullcap_python_sessions LABELS python TIMEOUT 300)

add_test(NAME python_reader
  COMMAND ${HULLCAP_PYTHON} -m unittest -v test_reader
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_reader PROPERTIES
  FIXTURES_REQUIRED hullcap_python_sessions LABELS python TIMEOUT 120
  ENVIRONMENT "HULLCAP_TEST_DATA=${HULLCAP_PYTHON_DATA};HULLCAP_PYTHON_DIR=${PROJECT_SOURCE_DIR}/python;HULLCAP_SOURCE_DIR=${PROJECT_SOURCE_DIR};PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg;MPLCONFIGDIR=${CMAKE_CURRENT_BINARY_DIR}/mplconfig")

# The skeleton stream's reference client (python/hullcap/stream.py) on what hullcap stream sends.
add_test(NAME python_stream
  COMMAND ${HULLCAP_PYTHON} -m unittest -v test_stream
  WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
set_tests_properties(python_stream PROPERTIES
  FIXTURES_REQUIRED hullcap_python_sessions LABELS python TIMEOUT 120
  ENVIRONMENT "HULLCAP_TEST_DATA=${HULLCAP_PYTHON_DATA};HULLCAP_PYTHON_DIR=${PROJECT_SOURCE_DIR}/python;HULLCAP_EXE=$<TARGET_FILE:hullcap>;PYTHONDONTWRITEBYTECODE=1")
