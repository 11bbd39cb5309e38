rave_add_plugin(mlesac SOURCES plugin.cpp mlesac.cpp)
target_include_directories(rave_plugin_mlesac PRIVATE "${PROJECT_SOURCE_DIR}")
