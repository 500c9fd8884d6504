# hal: device interfaces (hal_interfaces) and one driver target per protocol folder.
# Aravis (GigE Vision) is shared by the camera and scanCONTROL drivers: both link PkgConfig::ARAVIS.
# GLOBAL: static driver libraries carry the target to their consumers (tests/, tools/). Without it
# the drivers are refused at run time with "built without Aravis".
find_package(PkgConfig REQUIRED)
pkg_check_modules(ARAVIS IMPORTED_TARGET GLOBAL aravis-0.8)
option(PELLETCELL_WITH_ARAVIS "Build the Aravis (GigE Vision) drivers" ${ARAVIS_FOUND})
if(PELLETCELL_WITH_ARAVIS AND NOT ARAVIS_FOUND)
  message(FATAL_ERROR "PELLETCELL_WITH_ARAVIS=ON but pkg-config aravis-0.8 was not found (apt install libaravis-dev)")
endif()
message(STATUS "Aravis (GigE Vision) drivers: ${PELLETCELL_WITH_ARAVIS} (aravis-0.8 ${ARAVIS_VERSION})")
pelletcell_add_subdirs(interfaces llt_scanner kuka_rsi gripper_io camera)
