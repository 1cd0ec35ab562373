dde_test(adaptation_test SOURCES keyframe_selector_test.cpp MODULES dde_adaptation TIMEOUT 60)
