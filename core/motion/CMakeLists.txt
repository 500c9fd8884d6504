add_library(core_motion STATIC limits.cpp correction.cpp jerk_profile.cpp trajectory.cpp streamer.cpp
            bin_sweep.cpp)
pelletcell_module(core_motion)
target_link_libraries(core_motion PUBLIC core_geometry core_config core_common)
