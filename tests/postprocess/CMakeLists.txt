dde_test(postprocess_test SOURCES postprocess_test.cpp MODULES dde_postprocess LINK dde_framework TIMEOUT 120)
