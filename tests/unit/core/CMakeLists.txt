signcom_test(NAME test_core SOURCES test_core.cpp LIBS signcom::core)
signcom_test(NAME test_strfmt SOURCES test_strfmt.cpp LIBS signcom::core)
