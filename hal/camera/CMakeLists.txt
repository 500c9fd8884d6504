# hal_camera: CameraSource (sim stream client, replay of PGM/PNG files, "aravis" GigE Vision
# cameras when built with Aravis, else refused), the camera stream wire format, picture files.
# docs/camera.md.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
add_library(hal_camera STATIC camera_stream.cpp pgm_format.cpp image_files.cpp camera_source.cpp sim_camera_source.cpp
  replay_camera_source.cpp)
pelletcell_module(hal_camera)
# hal_llt_scanner for its socket helpers (UniqueFd, non-blocking connect, WakeEvent, monotonic_ns).
target_link_libraries(hal_camera PUBLIC core_config core_common PRIVATE hal_llt_scanner Threads::Threads ${OpenCV_LIBS})
target_include_directories(hal_camera SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
if(PELLETCELL_WITH_ARAVIS)
  # glib/Aravis stay inside aravis_camera_source.cpp; PRIVATE keeps their headers off consumers.
  target_sources(hal_camera PRIVATE aravis_camera_source.cpp)
  target_link_libraries(hal_camera PRIVATE PkgConfig::ARAVIS)
  target_compile_definitions(hal_camera PRIVATE PELLETCELL_WITH_ARAVIS=1)
endif()
add_subdirectory(fuzz)
