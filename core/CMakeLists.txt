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
# SIMD reductions in the hot scoring loops (`#pragma omp simd`, no OpenMP runtime): every plugin
# built against the SDK, in the tree or outside it, gets the vectorised loops.
# -fno-math-errno lets std::sqrt in those loops (the unit directions) vectorise too: nothing in
# rave reads errno, and the results are the same IEEE square roots.
target_compile_options(rave_sdk INTERFACE -fopenmp-simd -fno-math-errno)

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
