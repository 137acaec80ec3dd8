# signcom::anim: controllers, blenders (the paper's Algorithm 1), FK, IK, the Timeline and the scenario
# script. Pure: no platform or GL header.
signcom_library(NAME anim
  SOURCES src/skeleton_mask.cpp src/blend_job.cpp src/marker_blend_job.cpp src/local_to_model_job.cpp
          src/two_bone_ik_job.cpp src/keyframe_job.cpp src/idle_job.cpp src/frame_interpolation_job.cpp src/playback.cpp
          src/timeline.cpp src/timeline_eval.cpp src/timeline_gaze.cpp src/gaze_job.cpp src/memory_motion_source.cpp
          src/script_lexer.cpp src/script_parser.cpp
  PUBLIC_DEPS signcom::core signcom::index glm::glm)
