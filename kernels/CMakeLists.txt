# kernels/: small allocation-free inner loops that benchmarks target; each has a plain reference
# version in the same folder that tests compare it against. Header-only where possible; the SIMD
# batch kernels are compiled here (function multi-versioning: AVX2 and plain x86-64 clones).
add_library(bigrasp_kernels STATIC chain_fk_batch.cc)
target_include_directories(bigrasp_kernels PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(bigrasp_kernels PUBLIC bigrasp_core)
