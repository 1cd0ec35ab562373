dde_test(adaptation_test SOURCES keyframe_selector_test.cpp dem_adapter_test.cpp MODULES dde_adaptation TIMEOUT 300)
