# Kinematics benchmarks: FK/Jacobian (Google Benchmark) and the IK harness (median time, success).
bigrasp_add_bench(bench_kinematics SOURCES fk_jacobian_bench.cc LIBS bigrasp_kinematics benchmark::benchmark)
bigrasp_add_bench(bench_ik SOURCES ik_bench.cc LIBS bigrasp_kinematics)
