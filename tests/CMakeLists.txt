# Unit tests mirror the module folders: tests/<module>/<subject>_test.cpp. Code they share with the
# benchmarks is in tests/support/ (hullcap_test_support, added by the top-level CMakeLists.txt).
add_subdirectory(common)
add_subdirectory(rigs)
add_subdirectory(session)
add_subdirectory(sim)
add_subdirectory(capture)
add_subdirectory(carve)
add_subdirectory(skeleton)
add_subdirectory(icp)
add_subdirectory(studio_app)
add_subdirectory(stream)
add_subdirectory(calibration)
add_subdirectory(keying)
add_subdirectory(distributed)
add_subdirectory(functional)
add_subdirectory(live)
add_subdirectory(fuzz)
add_subdirectory(package)  # the Debian package, unpacked and run (label "package")
add_subdirectory(python)   # the Python reader, on a session made by hullcap
add_subdirectory(scripts)  # scripts/compare-outputs.py on tiny trees
