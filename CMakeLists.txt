cmake_minimum_required(VERSION 3.25)
project(pagoda VERSION 0.1.0 LANGUAGES C)

option(PAGODA_MPI "Build with MPI (ranks take work items dynamically)" ON)
option(PAGODA_OPENMP "Build with OpenMP (threads inside a rank)" ON)
# Full vector width on whatever x86-64 runs the binary, wherever it was built: the engine is
# compiled once per ISA level and the path is chosen at start from the CPU (core/isa.h,
# PAGODA_ISA overrides). OFF: the baseline path alone (the sanitizer and valgrind trees).
option(PAGODA_NATIVE "Build the baseline, AVX2 and AVX-512 paths with runtime dispatch (x86-64)" ON)
# Sanitizers for the test stages (tests/sanitize): e.g. -DPAGODA_SANITIZE=address,undefined.
# Every object and the link get -fsanitize=LIST; UBSan findings abort (no recovery), so a
# finding fails the test that met it.
set(PAGODA_SANITIZE "" CACHE STRING "comma-separated -fsanitize= list (empty: none)")
# libFuzzer harnesses (tests/fuzz), clang only: the library is built with
# -fsanitize=fuzzer-no-link for coverage, the harnesses link libFuzzer's main.
option(PAGODA_FUZZ "Build the libFuzzer harnesses (needs clang)" OFF)

set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_C_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()
set(CMAKE_C_FLAGS_RELEASE "-O3")
add_compile_options(-Wall -Wextra)
# Warnings are errors in every build but the checking trees of tests/sanitize/build-tree,
# whose compilers and optimisation levels (clang -O1, gcc -O2 without -march=native) warn
# about other things than the release build does (false maybe-uninitialized at -O2): there
# a warning must not stop the sanitizer and valgrind stages.
option(PAGODA_WERROR "Treat warnings as errors" ON)
if(PAGODA_WERROR)
  add_compile_options(-Werror)
endif()
# M_PI, open_memstream, clock_gettime: POSIX 2008 on top of strict C11
add_compile_definitions(_DEFAULT_SOURCE _POSIX_C_SOURCE=200809L)
if(PAGODA_SANITIZE)
  add_compile_options(-fsanitize=${PAGODA_SANITIZE} -fno-sanitize-recover=all -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=${PAGODA_SANITIZE})
endif()
if(PAGODA_FUZZ)
  if(NOT CMAKE_C_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "PAGODA_FUZZ needs clang (cmake -DCMAKE_C_COMPILER=clang-14)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

find_package(MPI REQUIRED COMPONENTS C)
set(HDF5_PREFER_PARALLEL ON)
find_package(HDF5 REQUIRED COMPONENTS C)
if(NOT HDF5_IS_PARALLEL)
  message(FATAL_ERROR "pagoda needs parallel HDF5 (Debian: libhdf5-openmpi-dev)")
endif()
find_package(GSL REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBCONFIG REQUIRED IMPORTED_TARGET libconfig)
pkg_check_modules(NLOPT REQUIRED IMPORTED_TARGET nlopt)
find_path(RANDOM123_INCLUDE_DIR Random123/philox.h REQUIRED)
if(PAGODA_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS C)
endif()

execute_process(COMMAND git rev-parse --short=12 HEAD
  WORKING_DIRECTORY ${CMAKE_SOURCE_DIR} OUTPUT_VARIABLE PAGODA_GIT_COMMIT
  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT PAGODA_GIT_COMMIT)
  set(PAGODA_GIT_COMMIT unknown)
endif()

# Components register themselves in their folder's registry.def; their sources are found
# here, so a new model is one file plus one registry line.
file(GLOB PAGODA_MODEL_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/models/*.c)
file(GLOB PAGODA_EXCITE_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/src/excite/*.c)
set(PAGODA_CORE_SOURCES
  src/core/error.c
  src/core/isa.c
  src/core/mpi_check.c
  src/core/rng.c
  src/core/philox_lanes.c
  src/core/normal_box_muller.c
  src/core/normal_inverse_cdf.c
  src/core/normal_ziggurat.c
  src/core/schema.c
  src/core/srk.c
  src/core/srk_exp.c
  src/core/srk_tables.c
  src/core/stats.c
  src/core/binomial.c
  src/core/paired.c
  src/core/roots.c
  ${PAGODA_EXCITE_SOURCES}
  src/modal/cantilever.c
  src/modal/timoshenko.c
  src/modal/complex_modes.c
  src/modal/generalized_eigen.c
  ${PAGODA_MODEL_SOURCES}
  src/job/job.c
  src/job/job_sections.c
  src/job/section.c
  src/job/literals.c
  src/job/settings.c
  src/job/settings_doc.c
  src/job/sweep.c
  src/job/exceedance.c
  src/job/excitation_parts.c
  src/run/system.c
  src/run/plan.c
  src/run/white_input.c
  src/run/block.c
  src/run/fused.c
  src/run/scheduler.c
  src/run/progress.c
  src/run/budget.c
  src/run/estimate.c
  src/run/records.c
  src/io/h5attr.c
  src/io/h5out.c
  src/io/h5batch.c
  src/io/h5info.c
  src/io/h5info_file.c
  src/io/h5records.c
  src/io/h5rank.c
  src/io/h5rank_file.c
  src/io/h5rank_print.c
  src/io/h5resume.c
  src/io/h5merge.c
  src/io/h5fail.c
  src/io/h5verify.c
  src/io/output_lock.c
  src/cli/cli.c
  src/cli/check_estimate.c
  src/cli/run_command.c
  src/opt/opt_spec.c
  src/opt/opt_eval.c
  src/opt/opt_search.c
  src/opt/opt_output.c
  src/cli/merge_command.c
  src/cli/optimize_command.c)
add_library(pagoda_core STATIC ${PAGODA_CORE_SOURCES})
# The build a result file records (root attribute `build`): merge and --resume refuse to mix
# files of different builds unless --allow-mixed-builds (issue 15, item 4).
string(TOUPPER "${CMAKE_BUILD_TYPE}" PAGODA_BUILD_TYPE_UPPER)
set(PAGODA_BUILD "${CMAKE_BUILD_TYPE} ${CMAKE_C_COMPILER_ID} ${CMAKE_C_COMPILER_VERSION} ${CMAKE_C_FLAGS} ${CMAKE_C_FLAGS_${PAGODA_BUILD_TYPE_UPPER}}")
string(STRIP "${PAGODA_BUILD}" PAGODA_BUILD)
string(REPLACE "\"" "'" PAGODA_BUILD "${PAGODA_BUILD}")
find_package(ZLIB REQUIRED)
target_include_directories(pagoda_core PUBLIC src ${HDF5_INCLUDE_DIRS} ${RANDOM123_INCLUDE_DIR})
target_compile_definitions(pagoda_core PUBLIC
  PAGODA_VERSION="${PROJECT_VERSION}" PAGODA_GIT_COMMIT="${PAGODA_GIT_COMMIT}"
  PAGODA_BUILD="${PAGODA_BUILD}"
  PAGODA_SOURCE_COST_FILE="${CMAKE_SOURCE_DIR}/bench/costs.txt"
  ${HDF5_DEFINITIONS})
target_link_libraries(pagoda_core PUBLIC MPI::MPI_C ${HDF5_C_LIBRARIES} GSL::gsl
  PkgConfig::LIBCONFIG PkgConfig::NLOPT ZLIB::ZLIB m)
if(PAGODA_OPENMP)
  target_link_libraries(pagoda_core PUBLIC OpenMP::OpenMP_C)
endif()
# The normal transform is the hot spot of a stochastic step; letting GCC use
# glibc's vector log/sin/cos (libmvec) needs -ffast-math, which is confined to
# these files so that the NaN checks elsewhere keep their meaning.
set_source_files_properties(src/core/rng.c src/core/normal_box_muller.c src/core/normal_inverse_cdf.c
  src/core/normal_ziggurat.c PROPERTIES COMPILE_OPTIONS "-ffast-math;-fopenmp-simd")

# Vector paths (issue 20): besides the baseline (the compiler's default target, pagoda_core
# above), the whole engine -- its lane loops are spread over srk, the models, the
# excitations, rng and the reducers, reached through function tables -- is compiled for
# x86-64-v3 at 256 bits and x86-64-v4 at 512 bits. The width is given explicitly
# (-mprefer-vector-width): the default tuning of some CPUs (znver1) or of the generic model
# with AVX-512 would otherwise choose narrower vectors. Each copy is linked into one
# relocatable object whose only global symbol is its entry, renamed
# pg_program_main_<path>; everything else is made local, so the copies cannot clash, and
# src/pagoda_main.c (baseline) picks one at start.
set(PAGODA_ISA_BUILT 1)
set(PAGODA_ISA_OBJECTS)
set(PAGODA_ISA_DEFINITIONS)
if(PAGODA_NATIVE AND CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
  find_program(PAGODA_OBJCOPY NAMES objcopy REQUIRED)
  set(PAGODA_ISA_avx2_INDEX 1)
  set(PAGODA_ISA_avx2_FLAGS -march=x86-64-v3 -mprefer-vector-width=256)
  set(PAGODA_ISA_avx512_INDEX 2)
  set(PAGODA_ISA_avx512_FLAGS -march=x86-64-v4 -mprefer-vector-width=512)
  foreach(isa avx2 avx512)
    add_library(pagoda_core_${isa} OBJECT ${PAGODA_CORE_SOURCES} src/pagoda.c src/cli/commands.c)
    target_link_libraries(pagoda_core_${isa} PRIVATE pagoda_core)
    target_compile_options(pagoda_core_${isa} PRIVATE ${PAGODA_ISA_${isa}_FLAGS})
    target_compile_definitions(pagoda_core_${isa} PRIVATE PAGODA_ISA_PATH=${PAGODA_ISA_${isa}_INDEX})
    set(object ${CMAKE_CURRENT_BINARY_DIR}/pagoda_isa_${isa}.o)
    add_custom_command(OUTPUT ${object}
      COMMAND ${CMAKE_LINKER} -r -o ${object}.whole $<TARGET_OBJECTS:pagoda_core_${isa}>
      COMMAND ${PAGODA_OBJCOPY} --keep-global-symbol=pg_program_main_${isa}
              --redefine-sym pg_program_main=pg_program_main_${isa} ${object}.whole ${object}
      DEPENDS pagoda_core_${isa} $<TARGET_OBJECTS:pagoda_core_${isa}> COMMAND_EXPAND_LISTS VERBATIM
      COMMENT "Linking the ${isa} path of the engine")
    list(APPEND PAGODA_ISA_OBJECTS ${object})
    list(APPEND PAGODA_ISA_DEFINITIONS PAGODA_ISA_HAVE_${isa}=1)
    math(EXPR PAGODA_ISA_BUILT "${PAGODA_ISA_BUILT} | (1 << ${PAGODA_ISA_${isa}_INDEX})")
  endforeach()
  string(TOUPPER "${PAGODA_ISA_DEFINITIONS}" PAGODA_ISA_DEFINITIONS)
endif()
target_compile_definitions(pagoda_core PRIVATE PAGODA_ISA_BUILT=${PAGODA_ISA_BUILT}u)
foreach(isa avx2 avx512)
  if(TARGET pagoda_core_${isa})
    target_compile_definitions(pagoda_core_${isa} PRIVATE PAGODA_ISA_BUILT=${PAGODA_ISA_BUILT}u)
  endif()
endforeach()

add_executable(pagoda src/pagoda_main.c src/pagoda.c src/cli/commands.c ${PAGODA_ISA_OBJECTS})
target_compile_definitions(pagoda PRIVATE ${PAGODA_ISA_DEFINITIONS})
target_link_libraries(pagoda PRIVATE pagoda_core)

# Installing (cmake --install build [--prefix P]): the engine, the analysis package with
# its `pagoda-analysis` command, the job files and the docs. The package goes to
# <prefix>/lib/pagoda/python rather than a site-packages directory, whose name depends on
# the interpreter's version and the distribution; the launcher finds it relative to itself.
include(GNUInstallDirs)
set(PAGODA_PYTHON "/usr/bin/python3" CACHE FILEPATH
    "interpreter of the installed pagoda-analysis (one that has h5py, numpy, matplotlib)")
set(PAGODA_PYTHON_DIR "${CMAKE_INSTALL_LIBDIR}/pagoda/python")
file(RELATIVE_PATH PAGODA_BIN_TO_PYTHON "/prefix/${CMAKE_INSTALL_BINDIR}"
     "/prefix/${PAGODA_PYTHON_DIR}")
configure_file(analysis/pagoda-analysis.in ${CMAKE_CURRENT_BINARY_DIR}/pagoda-analysis @ONLY)
# keep the run path to the MPI and parallel-HDF5 libraries, which are outside the default
# search path (Debian puts libhdf5_openmpi in /usr/lib/<arch>/hdf5/openmpi)
set_target_properties(pagoda PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
install(TARGETS pagoda RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/pagoda-analysis DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY analysis/pagoda_analysis DESTINATION ${PAGODA_PYTHON_DIR}
        FILES_MATCHING PATTERN "*.py" PATTERN "__pycache__" EXCLUDE)
install(DIRECTORY jobs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pagoda/jobs)
# the measured costs `pagoda check` estimates wall time from (scripts/calibrate-costs)
install(FILES bench/costs.txt DESTINATION ${CMAKE_INSTALL_DATADIR}/pagoda)
install(DIRECTORY docs/ DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES README.md DESTINATION ${CMAKE_INSTALL_DOCDIR})
install(FILES analysis/README.md DESTINATION ${CMAKE_INSTALL_DOCDIR} RENAME analysis.md)

enable_testing()
add_subdirectory(tests)
add_subdirectory(bench)
if(PAGODA_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
