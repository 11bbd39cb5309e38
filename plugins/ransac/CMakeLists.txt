rave_add_plugin(ransac SOURCES plugin.cpp ransac.cpp)
# The sources include "plugins/ransac/ransac.hpp" so that tests see the same path.
target_include_directories(rave_plugin_ransac PRIVATE "${PROJECT_SOURCE_DIR}")
