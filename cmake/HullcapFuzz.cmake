# HULLCAP_FUZZ: tests/fuzz as libFuzzer binaries (docs/reliability.md, "Fuzzing"). Needs clang. The
# whole build is compiled with coverage instrumentation and AddressSanitizer/UBSan, so the fuzzer sees
# the readers' branches and a memory error or undefined behaviour stops it at the faulty input.
option(HULLCAP_FUZZ "Build tests/fuzz as libFuzzer binaries (clang; instruments the whole build)" OFF)
if(HULLCAP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "HULLCAP_FUZZ needs clang: configure with CC=clang CXX=clang++")
  endif()
  set(HULLCAP_SANITIZERS address,undefined)
  add_compile_options(-fsanitize=fuzzer-no-link,${HULLCAP_SANITIZERS} -fno-sanitize-recover=undefined
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${HULLCAP_SANITIZERS})
endif()
