# Benchmarks (not tests): run bench/run_bench.py; results in BENCHMARKS.md.
add_executable(bench_baseline_scalar baseline_scalar.c)
target_include_directories(bench_baseline_scalar PRIVATE ${RANDOM123_INCLUDE_DIR})
target_link_libraries(bench_baseline_scalar PRIVATE m)
# the normal generators' cost (bench/run_normals.py builds it for several ISA levels too)
add_executable(bench_normals bench_normals.c)
target_link_libraries(bench_normals PRIVATE pagoda_core)
# The hand-written baseline is tuned for the machine it runs on, as its author would build it
# (the engine instead carries every vector path and picks one at start: core/isa.h).
include(CheckCCompilerFlag)
check_c_compiler_flag(-march=native PAGODA_BENCH_HAS_MARCH_NATIVE)
if(PAGODA_BENCH_HAS_MARCH_NATIVE)
  target_compile_options(bench_baseline_scalar PRIVATE -march=native)
endif()
# MPI's own start-up and tear-down, for bench/parallel_efficiency.py: what a run on K ranks
# costs before pagoda's first line (MPI_Init_thread as pagoda calls it, then MPI_Finalize)
add_executable(bench_mpi_init mpi_init_only.c)
target_link_libraries(bench_mpi_init PRIVATE MPI::MPI_C)
# the hand-fused single-mode step, the floor of the step beyond its normals (bench/fused_floor.py
# builds it for the avx2 and avx512 paths too and compares it with pagoda's step)
add_executable(bench_fused_floor fused_floor.c)
target_link_libraries(bench_fused_floor PRIVATE pagoda_core)
