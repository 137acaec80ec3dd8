signcom_test(NAME test_manifest SOURCES test_manifest.cpp LIBS signcom::corpus)
signcom_test(NAME test_corpus SOURCES test_corpus.cpp LIBS signcom::corpus)
