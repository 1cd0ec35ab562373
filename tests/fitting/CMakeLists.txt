dde_test(fitting_test SOURCES fitting_test.cpp MODULES dde_fitting LINK dde_framework TIMEOUT 300)
dde_test(expression_synthesis_test SOURCES expression_synthesis_test.cpp MODULES dde_fitting LINK dde_framework)
dde_test(pose_synthesis_test SOURCES pose_synthesis_test.cpp MODULES dde_fitting LINK dde_framework)
