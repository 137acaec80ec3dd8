# Offline tool: importers, corpus assembly and semantic index builder, packer, generators, CLI.
signcom_add_subdirectories(import corpus packer synth facetrain tool)
