# Google Benchmark programs: bench_<subject>. Run them by hand (docs/benchmarks.md); ctest does not.
