# kernels/: small allocation-free inner loops that benchmarks target; each has a plain reference
# version in the same folder that tests compare it against. Header-only where possible.
add_library(bigrasp_kernels INTERFACE)
target_include_directories(bigrasp_kernels INTERFACE ${CMAKE_SOURCE_DIR})
target_link_libraries(bigrasp_kernels INTERFACE bigrasp_core)
