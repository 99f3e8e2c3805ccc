bigrasp_add_bench(bench_db SOURCES db_bench.cc LIBS bigrasp_db benchmark::benchmark SQLite::SQLite3)
