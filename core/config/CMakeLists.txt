# core_config: the cell description and its strict YAML loader. Reading the config file is the one
# I/O that core allows; yaml-cpp stays private to this target.
add_library(core_config STATIC config_loader.cpp section_readers.cpp scanner_section.cpp config_checks.cpp yaml_map_reader.cpp
  yaml_document.cpp source_map.cpp)
pelletcell_module(core_config)
target_link_libraries(core_config PUBLIC core_geometry core_common Eigen3::Eigen
  PRIVATE yaml-cpp)
target_compile_definitions(core_config PRIVATE
  PELLETCELL_CONFIG_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
