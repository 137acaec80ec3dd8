# The Director driven frame by frame, without sockets, GL or real time (sample pack by the real
# dbtool, its planner).
signcom_test(NAME test_director SOURCES test_director.cpp LIBS signcom::director signcom::plan)
target_compile_definitions(test_director PRIVATE SIGNCOM_DBTOOL="$<TARGET_FILE:signcom-dbtool>"
                                                 SIGNCOM_SAMPLE_PACK_NAME="director_sample.scpk")
add_dependencies(test_director signcom-dbtool)
