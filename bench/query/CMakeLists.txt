bigrasp_add_bench(query_bench SOURCES query_bench.cc LIBS bigrasp_query bigrasp_db)
