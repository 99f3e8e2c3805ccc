# Collision benchmarks: a robot's worth of primitives vs a 10k-triangle object mesh.
bigrasp_add_bench(bench_collision SOURCES collision_bench.cc LIBS bigrasp_collision bigrasp_geometry bigrasp_kinematics benchmark::benchmark)
