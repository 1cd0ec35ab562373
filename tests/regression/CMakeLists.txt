dde_test(regression_test
  SOURCES landmark_regressor_test.cpp model_file_test.cpp metrics_test.cpp triangle_features_test.cpp config_test.cpp
          dde_regressor_test.cpp synthesis_test.cpp
  MODULES dde_regression dde_training dde_fitting dde_face_model dde_dataset LINK dde_framework TIMEOUT 300)
dde_benchmark(regression_bench SOURCES regression_bench.cpp MODULES dde_regression dde_training dde_fitting dde_face_model dde_dataset LINK dde_framework)
