# The face model: model file, landmarks with the silhouette contour, Jacobians, ARKit names.
dde_test(face_model_test SOURCES face_model_test.cpp MODULES dde_face_model LINK dde_framework TIMEOUT 120)
dde_benchmark(face_model_bench SOURCES face_model_bench.cpp MODULES dde_face_model LINK dde_framework benchmark::benchmark_main)
