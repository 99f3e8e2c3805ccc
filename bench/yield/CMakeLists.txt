# The scan library's damaged copies (bench/yield/scans.sh): inward-wound and hole-punched meshes.
bigrasp_add_bench(scan_variants SOURCES scan_variants.cc LIBS bigrasp_geometry)
