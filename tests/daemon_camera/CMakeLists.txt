# The daemon's camera link (daemon/devices/camera_link) against the real CameraStreamServer on
# loopback, the run artifacts' camera picture per scan (daemon/artifacts), and the camera in
# `status` (daemon/operator/devices_json, pelletctl's status printer).
if(TARGET daemon_devices AND TARGET sim_camera AND TARGET daemon_artifacts AND TARGET daemon_operator_devices)
  pelletcell_test(NAME test_daemon_camera_link LABEL integration TIMEOUT 120
    SOURCES test_camera_link.cpp test_camera_scan_picture.cpp
    LIBS daemon_devices daemon_artifacts sim_camera hal_camera core_config Threads::Threads)
  pelletcell_test(NAME test_daemon_camera LABEL unit
    SOURCES test_camera_artifacts.cpp test_camera_status.cpp ${PROJECT_SOURCE_DIR}/tools/pelletctl/operator_format.cpp
    LIBS daemon_artifacts daemon_operator_devices daemon_devices hal_camera core_config nlohmann_json::nlohmann_json)
endif()
