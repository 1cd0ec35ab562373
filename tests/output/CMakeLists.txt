find_package(PkgConfig REQUIRED)
pkg_check_modules(LIBLO REQUIRED IMPORTED_TARGET liblo)
dde_test(output_test SOURCES output_test.cpp MODULES dde_output LINK dde_framework PkgConfig::LIBLO TIMEOUT 60)
dde_benchmark(output_bench SOURCES output_bench.cpp MODULES dde_output LINK dde_framework PkgConfig::LIBLO benchmark::benchmark_main)
