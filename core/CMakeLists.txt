# The C ABI: plain C11 headers, the contract with plugin libraries.
add_library(rave_abi INTERFACE)
add_library(rave::abi ALIAS rave_abi)
set_target_properties(rave_abi PROPERTIES EXPORT_NAME abi)
target_include_directories(rave_abi INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(rave_abi INTERFACE c_std_11)

# The plugin SDK: header-only C++ over the ABI, compiled into each plugin.
add_library(rave_sdk INTERFACE)
add_library(rave::sdk ALIAS rave_sdk)
set_target_properties(rave_sdk PROPERTIES EXPORT_NAME sdk)
target_link_libraries(rave_sdk INTERFACE rave::abi Eigen3::Eigen)
target_compile_features(rave_sdk INTERFACE cxx_std_20)
# The SDK's compile flags (-fopenmp-simd -fno-math-errno) are not part of this interface: they
# are given to each plugin privately by rave_plugin_properties() (cmake/RavePluginProperties.cmake,
# installed, so outside plugins get them too), never to the host through a link.

# Synthetic scans, shared by tests and benchmarks.
add_library(rave_synthetic STATIC src/synthetic.cpp)
add_library(rave::synthetic ALIAS rave_synthetic)
target_link_libraries(rave_synthetic PUBLIC rave::sdk)
target_compile_features(rave_synthetic PUBLIC cxx_std_20)
rave_set_warnings(rave_synthetic)
set_target_properties(rave_synthetic PROPERTIES POSITION_INDEPENDENT_CODE ON)

if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/core.cmake")
  include(core.cmake)
endif()
