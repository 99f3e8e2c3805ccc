# Grasp-layer benchmarks. Wrench space part (collision benchmarks live in bench/collision).
bigrasp_add_bench(bench_wrench_space SOURCES wrench_space_bench.cc LIBS bigrasp_grasp benchmark::benchmark)
bigrasp_add_bench(bench_hand SOURCES bench_hand.cc LIBS bigrasp_grasp)
bigrasp_add_bench(bench_wrench_check SOURCES wrench_space_check.cc LIBS bigrasp_grasp)
