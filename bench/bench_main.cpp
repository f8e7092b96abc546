// The one main() of the benchmark binary; benchmark files only register benchmarks.
#include <benchmark/benchmark.h>

BENCHMARK_MAIN();
