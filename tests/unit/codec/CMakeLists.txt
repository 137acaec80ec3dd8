signcom_test(NAME test_codec SOURCES test_codec.cpp LIBS signcom::packer signcom::pack signcom::core)
