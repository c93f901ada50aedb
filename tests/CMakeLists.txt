# The test suite as ctest entries: one per C unit test and one per pytest file, labelled by
# suite (unit, physics, cli, mpi, analysis, slurm) so that `ctest -j N` runs them side by side,
# longest first (COST), each with a timeout that only turns a hang into a failure.
# scripts/test runs them all; `scripts/test --quick` runs the `quick` label (the unit tests and
# one fast lane per suite: the pytest tests marked `quick`).

# Measured durations (seconds, native and baseline builds: tests/durations.cmake) give each
# entry its COST and a TIMEOUT of PAGODA_TEST_TIMEOUT_FACTOR x the duration, at least
# PAGODA_TEST_TIMEOUT_FLOOR; entries not measured yet get the floor's cost and timeout.
set(PAGODA_TEST_TIMEOUT_FACTOR 3 CACHE STRING "timeout of a test entry in multiples of its measured duration")
set(PAGODA_TEST_TIMEOUT_FLOOR 300 CACHE STRING "smallest timeout of a test entry (s)")
include(${CMAKE_CURRENT_SOURCE_DIR}/durations.cmake)

function(pagoda_test_timing name)
  set(seconds "${PAGODA_TEST_SECONDS_${name}}")
  if(seconds STREQUAL "")
    set(cost ${PAGODA_TEST_TIMEOUT_FLOOR})
    set(timeout ${PAGODA_TEST_TIMEOUT_FLOOR})
  else()
    set(cost ${seconds})
    math(EXPR timeout "${seconds} * ${PAGODA_TEST_TIMEOUT_FACTOR}")
    if(timeout LESS PAGODA_TEST_TIMEOUT_FLOOR)
      set(timeout ${PAGODA_TEST_TIMEOUT_FLOOR})
    endif()
  endif()
  set_tests_properties(${name} PROPERTIES COST ${cost} TIMEOUT ${timeout})
endfunction()

# C unit tests: one executable per file in unit/ (a new file is a test at the next configure).
file(GLOB PAGODA_UNIT_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/unit/test_*.c)
foreach(file ${PAGODA_UNIT_TESTS})
  get_filename_component(stem ${file} NAME_WE)
  string(REGEX REPLACE "^test_" "" name ${stem})
  add_executable(test_${name} ${file})
  target_link_libraries(test_${name} PRIVATE pagoda_core)
  add_test(NAME unit.${name} COMMAND test_${name})
  set_tests_properties(unit.${name} PROPERTIES LABELS "unit;quick")
  pagoda_test_timing(unit.${name})
endforeach()
# test_run_points starts MPI as a singleton, which OpenMPI refuses to root without these
set_tests_properties(unit.run_points PROPERTIES
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

# The helper of tests/physics/test_normals.py: the normal generators' statistics in C, the
# exact references in Python; found next to the binary, in build/tests.
add_executable(normal_stats physics/normal_stats.c)
target_link_libraries(normal_stats PRIVATE pagoda_core)
# The same helper for the AVX2 and AVX-512 paths (normal_stats_avx2, normal_stats_avx512):
# the generators compiled with that path's flags and, as in ../CMakeLists.txt, -ffast-math
# for the transforms, so that the test sees the bits each path's engine draws (FMA
# contraction, libmvec's variant of each width).
foreach(isa avx2 avx512)
  if(DEFINED PAGODA_ISA_${isa}_FLAGS)
    set(rng_sources ${PROJECT_SOURCE_DIR}/src/core/rng.c ${PROJECT_SOURCE_DIR}/src/core/normal_box_muller.c
      ${PROJECT_SOURCE_DIR}/src/core/normal_inverse_cdf.c ${PROJECT_SOURCE_DIR}/src/core/normal_ziggurat.c)
    set_source_files_properties(${rng_sources} PROPERTIES COMPILE_OPTIONS "-ffast-math;-fopenmp-simd")
    add_library(normal_stats_${isa}_rng OBJECT ${rng_sources} ${PROJECT_SOURCE_DIR}/src/core/philox_lanes.c)
    target_include_directories(normal_stats_${isa}_rng PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_options(normal_stats_${isa}_rng PRIVATE ${PAGODA_ISA_${isa}_FLAGS})
    add_executable(normal_stats_${isa} physics/normal_stats.c $<TARGET_OBJECTS:normal_stats_${isa}_rng>)
    target_include_directories(normal_stats_${isa} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_link_libraries(normal_stats_${isa} PRIVATE m)
  endif()
endforeach()

# The LD_PRELOAD shim of tests/fault (fails the N-th write/fsync/close/rename of the
# output); the tests find it next to the binary, in build/tests.
add_library(pagoda_fault_shim SHARED fault/fault_shim.c)
target_link_libraries(pagoda_fault_shim PRIVATE ${CMAKE_DL_LIBS})
set_target_properties(pagoda_fault_shim PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})

# Python suites run against the built binary with Debian's interpreter (it has h5py,
# numpy, scipy, pytest; a pyenv python3 on PATH may not).
find_program(PAGODA_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT PAGODA_PYTHON)
  find_program(PAGODA_PYTHON NAMES python3 REQUIRED)
endif()
set(PAGODA_TEST_ENV
  PAGODA_BIN=$<TARGET_FILE:pagoda>
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
  OMPI_MCA_rmaps_base_oversubscribe=1
  PYTHONDONTWRITEBYTECODE=1)
set(PAGODA_PYTEST ${PAGODA_PYTHON} -m pytest -q -p no:cacheprovider)

# One entry per test file: suite.file (tests/physics/test_sdof.py -> physics.sdof). A new
# file is an entry of its own at the next configure (the glob is CONFIGURE_DEPENDS).
# PROCESSORS tells `ctest -j` how many cores an entry keeps busy (MPI tests use two).
function(pagoda_pytest_suite suite processors)
  file(GLOB files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${suite}/test_*.py)
  foreach(file ${files})
    get_filename_component(stem ${file} NAME_WE)
    string(REGEX REPLACE "^test_" "" short ${stem})
    set(name ${suite}.${short})
    add_test(NAME ${name} COMMAND ${PAGODA_PYTEST} ${file}
      WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(${name} PROPERTIES LABELS "${suite}" ENVIRONMENT "${PAGODA_TEST_ENV}"
      PROCESSORS ${processors})
    pagoda_test_timing(${name})
  endforeach()
  # the suite's fast lane: its tests marked quick (tests/pytest.ini declares the marker)
  add_test(NAME ${suite}.quick COMMAND ${PAGODA_PYTEST} -m quick ${CMAKE_CURRENT_SOURCE_DIR}/${suite}
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(${suite}.quick PROPERTIES LABELS "${suite};quick;quick-lane"
    ENVIRONMENT "${PAGODA_TEST_ENV}" PROCESSORS ${processors} TIMEOUT ${PAGODA_TEST_TIMEOUT_FLOOR})
endfunction()

# the source itself (its include graph): no binary needed
pagoda_pytest_suite(source 1)
pagoda_pytest_suite(physics 1)
pagoda_pytest_suite(cli 1)
pagoda_pytest_suite(analysis 1)
pagoda_pytest_suite(mpi 2)
# write faults (LD_PRELOAD shim above), crafted files, the output lock (issue 15)
pagoda_pytest_suite(fault 1)
# The slurm/ templates on a one-node Slurm that each entry starts and stops itself
# (scripts/slurm-local; needs root, skipped otherwise); its jobs use both cores, and two
# one-node Slurms at once would compete for the same ports and munged.
pagoda_pytest_suite(slurm 2)
set_tests_properties(slurm.slurm slurm.quick PROPERTIES RESOURCE_LOCK slurm)

# Sanitizers, valgrind and fuzzing (issue 15): checking builds of the same source inside this
# build tree (tests/sanitize/build-tree), each made once by a setup entry that the entries
# using it require (ctest fixtures). Not registered inside those trees themselves.
#   sanitize: clang-14 -fsanitize=address,undefined: the unit tests, a subset of the CLI
#             tests with one case of every bad-input class, and the MPI decomposition test
#   fuzz:     the libFuzzer harnesses of tests/fuzz, 60 s each after their regression inputs
#   valgrind: memcheck of one short run of every model
if(NOT PAGODA_SANITIZE AND NOT PAGODA_FUZZ)
  set(PAGODA_SANITIZE_DIR ${CMAKE_BINARY_DIR}/sanitize)
  set(PAGODA_VALGRIND_DIR ${CMAKE_BINARY_DIR}/valgrind)
  # exit code 86 for any sanitizer finding (1 would read as "bad input"); LSan reports leaks
  # of pagoda's, not OpenMPI's (tests/sanitize/lsan-openmpi.supp); full unwinding, so that
  # the stacks reach the MPI frames the suppressions name
  # the suppressions name libconfig's and OpenMPI's functions, which only a symbolized stack
  # shows: llvm-symbolizer (Debian's llvm-14; a fresh machine has it only under /usr/lib/llvm-14)
  find_program(PAGODA_LLVM_SYMBOLIZER NAMES llvm-symbolizer-14 llvm-symbolizer PATHS /usr/lib/llvm-14/bin)
  if(NOT PAGODA_LLVM_SYMBOLIZER)
    message(WARNING "no llvm-symbolizer (Debian: llvm-14): the sanitize and fuzz entries cannot apply their suppressions")
    set(PAGODA_LLVM_SYMBOLIZER "")
  endif()
  # intercept_tls_get_addr=0: the runtime of clang 14 (up to LLVM 16 and GCC 13) takes a
  # dynamic TLS block that malloc happens to place at tls_beg % 4096 == 16 for one with a
  # pre-2.25 glibc header and reads the words before it, and LeakSanitizer's tracer then
  # dies at exit ("Tracer caught signal 11 ... LeakSanitizer has encountered a fatal error",
  # exit 86, no leak reported). The placement follows the process's layout, so a run that
  # hits it hits it again (sanitize.mpi's coupled 2 x 1 run did, twice in a row, on a clean
  # clone of af5f028). Without the interceptor LSan does not track dynamic TLS blocks, so a
  # pointer kept only there would read as a leak: a false report, which fails an entry, not
  # a missed one; the sanitize and fuzz entries report none.
  set(PAGODA_SANITIZER_ENV
    ASAN_SYMBOLIZER_PATH=${PAGODA_LLVM_SYMBOLIZER}
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
    OMPI_MCA_mca_base_component_disable_dlclose=1
    ASAN_OPTIONS=detect_leaks=1:fast_unwind_on_malloc=0:abort_on_error=0:exitcode=86:intercept_tls_get_addr=0
    UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:exitcode=86
    LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/sanitize/lsan-openmpi.supp:print_suppressions=0:exitcode=86
    PYTHONDONTWRITEBYTECODE=1)

  add_test(NAME sanitize.build
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sanitize/build-tree sanitize ${CMAKE_SOURCE_DIR} ${PAGODA_SANITIZE_DIR})
  set_tests_properties(sanitize.build PROPERTIES FIXTURES_SETUP sanitized_tree LABELS "sanitize;fuzz"
    PROCESSORS 2 COST 1000 TIMEOUT 1200)

  add_test(NAME sanitize.unit COMMAND ${CMAKE_CTEST_COMMAND} --test-dir ${PAGODA_SANITIZE_DIR} -L unit
    --output-on-failure)
  # every bad-input class once (tests/cli/test_bad_input.py has 350 cases; these are one of
  # each kind of path through the loader, --set, the command line and the output checks),
  # and the integer and resource-budget checks whole
  set(PAGODA_SANITIZE_CLI_CASES)
  foreach(case syntax-error-run unknown-key-model-check unknown-key-sweep-range-check position-list-1.2-run
      n_outriggers-mismatch-position-check realizations-above-int32-check too-many-steps-run missing-seed-check
      type-realizations-float-check type-omega_g-array-check unknown-form-run model-L-0.0-check
      beta2-0.0075-not-above-beta1-check sweep-mode-6-check samples-above-R-run exceedance-unknown-observable-check
      output_every-beyond-steps-check rk4-with-noise-check step-guard-SI-dt-run initial-wrong-length-check)
    list(APPEND PAGODA_SANITIZE_CLI_CASES "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bad_input.py::test_bad_job_file[${case}]")
  endforeach()
  foreach(case set-unparsable-value-run set-unknown-key-model-check set-into-non-group-check set-dt-string-check
      set-position-range-check set-samples-above-R-check)
    list(APPEND PAGODA_SANITIZE_CLI_CASES "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bad_input.py::test_bad_set[${case}]")
  endforeach()
  foreach(test test_bad_command_line test_info_on_bad_files test_missing_job_file test_output_into_missing_directory
      test_output_under_a_regular_file test_set_error_does_not_blame_file_line)
    list(APPEND PAGODA_SANITIZE_CLI_CASES "${CMAKE_CURRENT_SOURCE_DIR}/cli/test_bad_input.py::${test}")
  endforeach()
  add_test(NAME sanitize.cli COMMAND ${PAGODA_PYTEST} ${PAGODA_SANITIZE_CLI_CASES}
    ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_integer_literals.py ${CMAKE_CURRENT_SOURCE_DIR}/cli/test_resource_budget.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  # the 2-rank decomposition (1x1 against 2x1, both jobs) and the MPI input/output refusals
  add_test(NAME sanitize.mpi COMMAND ${PAGODA_PYTEST} ${CMAKE_CURRENT_SOURCE_DIR}/mpi/test_decomposition.py
    -k "reference_run or decomposition_is_bitwise or ranks_and_threads or partial_cannot or output_in_the_way or bad_input_under_mpi"
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(sanitize.unit sanitize.cli sanitize.mpi PROPERTIES FIXTURES_REQUIRED sanitized_tree
    LABELS sanitize ENVIRONMENT "PAGODA_BIN=${PAGODA_SANITIZE_DIR}/pagoda;${PAGODA_SANITIZER_ENV}" TIMEOUT 900)
  set_tests_properties(sanitize.mpi PROPERTIES PROCESSORS 2 COST 300
    ENVIRONMENT "PAGODA_BIN=${PAGODA_SANITIZE_DIR}/pagoda;PAGODA_DECOMPOSITION_LAYOUTS=2x1;${PAGODA_SANITIZER_ENV}")

  foreach(harness job_load set h5_readers)
    add_test(NAME fuzz.${harness} COMMAND ${PAGODA_PYTEST} -k ${harness}
      ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/test_harnesses.py WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
    set_tests_properties(fuzz.${harness} PROPERTIES FIXTURES_REQUIRED sanitized_tree LABELS fuzz COST 70 TIMEOUT 600
      ENVIRONMENT "PAGODA_BIN=$<TARGET_FILE:pagoda>;PAGODA_FUZZ_DIR=${PAGODA_SANITIZE_DIR}/tests/fuzz;PAGODA_FUZZ_SECONDS=60;${PAGODA_SANITIZER_ENV}")
  endforeach()

  add_test(NAME valgrind.build
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/sanitize/build-tree valgrind ${CMAKE_SOURCE_DIR} ${PAGODA_VALGRIND_DIR})
  set_tests_properties(valgrind.build PROPERTIES FIXTURES_SETUP valgrind_tree LABELS valgrind PROCESSORS 2
    COST 900 TIMEOUT 1200)
  add_test(NAME valgrind.models COMMAND ${PAGODA_PYTEST} ${CMAKE_CURRENT_SOURCE_DIR}/valgrind/test_models.py
    WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  set_tests_properties(valgrind.models PROPERTIES FIXTURES_REQUIRED valgrind_tree LABELS valgrind COST 200
    TIMEOUT 900 ENVIRONMENT
    "PAGODA_VALGRIND_BIN=${PAGODA_VALGRIND_DIR}/pagoda;OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;PYTHONDONTWRITEBYTECODE=1")
endif()
