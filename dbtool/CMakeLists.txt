# Offline tool: importers, corpus assembly and semantic index builder, packer, generators, CLI.
signcom_add_subdirectories(import posesolve corpus packer synth facetrain tool)
