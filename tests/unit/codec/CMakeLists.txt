signcom_test(NAME test_codec SOURCES test_codec.cpp LIBS signcom::packer signcom::pack signcom::core)
signcom_test(NAME test_codec_ratio SOURCES test_codec_ratio.cpp
  LIBS signcom::packer signcom::pack signcom::import signcom::synth signcom::core)
signcom_test(NAME test_codec_face SOURCES test_codec_face.cpp
  LIBS signcom::packer signcom::pack signcom::import signcom::core)
signcom_test(NAME test_codec_golden SOURCES test_codec_golden.cpp LIBS signcom::pack signcom::core)
