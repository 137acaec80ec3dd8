# signcom::director: the utterance queue, interrupts and replacement, the handover pose, the
# properties and the sign / utterance events (docs/architecture.md "The Director"). No I/O, no GL,
# no threads: parsed requests and the frame clock in; replies, events and timelines out.
signcom_library(NAME director
  SOURCES src/director.cpp src/requests.cpp src/sign_events.cpp
  PUBLIC_DEPS signcom::plan signcom::anim signcom::ipc signcom::core)
