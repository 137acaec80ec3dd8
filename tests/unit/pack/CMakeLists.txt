# The pack reader: the committed golden pack, damage and truncation of every byte and page.
signcom_test(NAME test_pack_reader SOURCES test_pack_reader.cpp LIBS signcom::pack signcom::core)
