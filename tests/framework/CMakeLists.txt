# Tests of the data-flow framework (framework/) and its built-in nodes (dde_core).
dde_test(framework_tests
  SOURCES packet_test.cpp node_runner_test.cpp validation_test.cpp runtime_test.cpp shared_file_test.cpp progress_test.cpp test_nodes.cpp
  LINK dde_framework
  MODULES dde_core
  LABELS framework tsan
  TIMEOUT 120)

# The `dde` command line as users see it: exit statuses, exact messages, Ctrl-C.
dde_test(dde_cli_tests
  SOURCES cli_test.cpp
  LINK dde_framework
  LABELS framework
  TIMEOUT 120)
add_dependencies(dde_cli_tests dde)

# Runtime overhead per packet per node (run by hand; see the README).
dde_benchmark(framework_bench SOURCES framework_bench.cpp LINK dde_framework MODULES dde_core)
