dde_test(adaptation_test SOURCES keyframe_selector_test.cpp dem_adapter_test.cpp MODULES dde_adaptation TIMEOUT 300)
dde_benchmark(dem_adapter_bench SOURCES dem_adapter_bench.cpp MODULES dde_adaptation LINK benchmark::benchmark_main)
