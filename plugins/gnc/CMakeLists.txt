rave_add_plugin(gnc SOURCES plugin.cpp gnc.cpp)
target_include_directories(rave_plugin_gnc PRIVATE "${PROJECT_SOURCE_DIR}")
