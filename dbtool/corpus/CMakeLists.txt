# signcom::corpus: the corpus.toml manifest and loading a whole corpus through the importers.
signcom_library(NAME corpus
  SOURCES src/manifest.cpp src/corpus.cpp src/annotations.cpp src/lexicon.cpp
  PUBLIC_DEPS signcom::import signcom::posesolve signcom::index signcom::core
  PRIVATE_DEPS signcom::synth tomlplusplus::tomlplusplus)
