signcom_test(NAME test_gloss_index SOURCES test_gloss_index.cpp LIBS signcom::index)
