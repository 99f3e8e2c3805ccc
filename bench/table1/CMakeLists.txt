bigrasp_add_bench(bench_table1 SOURCES table1.cc
  LIBS bigrasp_planner bigrasp_reach bigrasp_render bigrasp_geometry)
