signcom_test(NAME test_core SOURCES test_core.cpp LIBS signcom::core)
