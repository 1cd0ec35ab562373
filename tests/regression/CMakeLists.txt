dde_test(regression_test
  SOURCES landmark_regressor_test.cpp model_file_test.cpp metrics_test.cpp triangle_features_test.cpp config_test.cpp
  MODULES dde_regression dde_dataset LINK dde_framework TIMEOUT 240)
dde_benchmark(regression_bench SOURCES regression_bench.cpp MODULES dde_regression dde_dataset LINK dde_framework)
