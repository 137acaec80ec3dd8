# Device seams. Backends are one file each, chosen here (never with #if in core code).
signcom_library(NAME platform SOURCES src/clock.cpp)
