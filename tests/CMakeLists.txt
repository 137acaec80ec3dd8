# Unit tests mirror the libraries: tests/unit/<library>/.
signcom_add_subdirectories(unit/core unit/codec unit/import unit/pack unit/index unit/corpus unit/packer
                           unit/synth unit/anim unit/stream unit/face unit/facetrain unit/tool unit/ipc unit/render unit/platform)
