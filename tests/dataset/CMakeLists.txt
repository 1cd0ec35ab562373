dde_test(dataset_test SOURCES dataset_test.cpp MODULES dde_dataset LINK dde_framework TIMEOUT 60)
