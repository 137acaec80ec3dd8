signcom_test(NAME test_posesolve SOURCES test_solver.cpp LIBS signcom::posesolve signcom::import)
