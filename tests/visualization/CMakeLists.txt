# Visualisation: rasteriser depth test, avatar renders, overlay drawing, MP4 output.
dde_test(visualization_test SOURCES visualization_test.cpp MODULES dde_visualization LINK dde_framework TIMEOUT 120)
dde_benchmark(visualization_bench SOURCES visualization_bench.cpp MODULES dde_visualization LINK dde_framework benchmark::benchmark_main)
