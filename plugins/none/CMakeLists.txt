rave_add_plugin(none SOURCES plugin.cpp none.cpp)
target_include_directories(rave_plugin_none PRIVATE "${PROJECT_SOURCE_DIR}")
