# One build for the taskgrasp C++ core, its tests, benchmarks and the Python extension.
# Plain `cmake -S . -B build` builds the libraries, tests and benchmarks; pyproject.toml drives
# the same file through scikit-build-core with TASKGRASP_BUILD_PYTHON=ON to build taskgrasp._core.
cmake_minimum_required(VERSION 3.18)
# C is enabled because PCL's VTK dependency looks for MPI::MPI_C.
project(taskgrasp VERSION 0.1.0 LANGUAGES C CXX)

option(TASKGRASP_BUILD_TESTS "Build the GoogleTest suites" ON)
option(TASKGRASP_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(TASKGRASP_BUILD_PYTHON "Build the pybind11 extension taskgrasp._core" OFF)
option(TASKGRASP_WERROR "Treat warnings as errors on the project's own targets" ON)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER "${CCACHE_PROGRAM}")
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(embree 3 REQUIRED)
# PCL's CMake config also looks for Boost, FLANN, VTK; only the components listed here are linked.
find_package(Qhull 8 CONFIG REQUIRED)
# COIN-OR Clp (Debian coinor-libclp-dev) ships only a pkg-config file.
find_package(PkgConfig REQUIRED)
pkg_check_modules(CLP REQUIRED IMPORTED_TARGET clp)
# FFTW 3 ships pkg-config files but no CMake config on Debian.
find_path(FFTW3_INCLUDE_DIR fftw3.h REQUIRED)
find_library(FFTW3_LIBRARY fftw3 REQUIRED)
# OctoMap (world octree W) and FCL built with OctoMap support (collision against W).
# Debian's octomap config sets OCTOMAP_INCLUDE_DIRS / OCTOMAP_LIBRARIES; fcl's config gives
# the imported target `fcl` (which links ccd, Eigen and octomap).
find_package(octomap REQUIRED)
find_package(fcl 0.7 REQUIRED)
# urdfdom (robot: the URDF) sets urdfdom_INCLUDE_DIRS / urdfdom_LIBRARIES; OMPL (planning:
# RRT-Connect) sets OMPL_INCLUDE_DIRS / OMPL_LIBRARIES. Both stay private to the .cpp files.
find_package(urdfdom REQUIRED)
find_package(ompl REQUIRED)
# libpcap (drivers: Velodyne capture replay) ships no CMake config on Debian.
find_path(PCAP_INCLUDE_DIR pcap/pcap.h REQUIRED)
find_library(PCAP_LIBRARY pcap REQUIRED)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search filters features
             sample_consensus segmentation registration)

# Warnings for the project's own targets only (third-party headers are included as SYSTEM).
function(taskgrasp_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow=local)
  if(TASKGRASP_WERROR)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# One static library per core module (DESIGN.md dependency order); sources are the module's
# folder under cpp/src.
function(taskgrasp_module name)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cpp/src/${name}/*.cpp)
  add_library(taskgrasp_${name} STATIC ${sources})
  add_library(taskgrasp::${name} ALIAS taskgrasp_${name})
  target_include_directories(taskgrasp_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/cpp/include)
  taskgrasp_warnings(taskgrasp_${name})
endfunction()

taskgrasp_module(core)
target_link_libraries(taskgrasp_core PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX)
# PCL is private: only point_cloud_io.cpp includes it, so no public header drags it in.
target_include_directories(taskgrasp_core SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_link_libraries(taskgrasp_core PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_IO_LIBRARIES})

taskgrasp_module(perception)
target_link_libraries(taskgrasp_perception PUBLIC taskgrasp_core)
target_include_directories(taskgrasp_perception SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(taskgrasp_perception PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(taskgrasp_perception PRIVATE
  ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES} ${PCL_SEARCH_LIBRARIES}
  ${PCL_FILTERS_LIBRARIES} ${PCL_FEATURES_LIBRARIES} ${PCL_SAMPLE_CONSENSUS_LIBRARIES}
  ${PCL_SEGMENTATION_LIBRARIES})

taskgrasp_module(sim)
target_link_libraries(taskgrasp_sim PUBLIC taskgrasp_core PRIVATE embree)

taskgrasp_module(grasp)
target_link_libraries(taskgrasp_grasp PUBLIC taskgrasp_perception PRIVATE ${FFTW3_LIBRARY} Qhull::qhull_r PkgConfig::CLP)
target_include_directories(taskgrasp_grasp SYSTEM PRIVATE ${FFTW3_INCLUDE_DIR})

taskgrasp_module(mapping)
# OctoMap stays behind the pimpl of world_octree.cpp; FCL is public because
# world_octree_fcl.hpp (for the planners) includes it.
target_link_libraries(taskgrasp_mapping PUBLIC taskgrasp_core fcl PRIVATE ${OCTOMAP_LIBRARIES})
target_include_directories(taskgrasp_mapping SYSTEM PRIVATE ${OCTOMAP_INCLUDE_DIRS})

taskgrasp_module(nbv)
target_link_libraries(taskgrasp_nbv PUBLIC taskgrasp_mapping)

taskgrasp_module(registration)
target_link_libraries(taskgrasp_registration PUBLIC taskgrasp_perception)
# nanoflann (Debian libnanoflann-dev, header-only): GICP's k-d trees (docs/registration.md).
find_path(NANOFLANN_INCLUDE_DIR nanoflann.hpp REQUIRED)
target_include_directories(taskgrasp_registration SYSTEM PRIVATE ${NANOFLANN_INCLUDE_DIR})
target_include_directories(taskgrasp_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
target_compile_definitions(taskgrasp_registration PRIVATE ${PCL_DEFINITIONS})
target_link_libraries(taskgrasp_registration PRIVATE ${PCL_COMMON_LIBRARIES} ${PCL_KDTREE_LIBRARIES})
# scan_to_map.cpp (base localisation): PCL's ICP, normal estimation and voxel filter.
target_link_libraries(taskgrasp_registration PRIVATE ${PCL_REGISTRATION_LIBRARIES} ${PCL_FEATURES_LIBRARIES}
  ${PCL_FILTERS_LIBRARIES})
# GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as PCL's ICP instantiates them.
set_source_files_properties(cpp/src/registration/scan_to_map.cpp PROPERTIES COMPILE_OPTIONS -Wno-array-bounds)

taskgrasp_module(robot)
# urdfdom only in urdf_loader.cpp; FCL behind the pimpl of robot_collision.cpp.
target_link_libraries(taskgrasp_robot PUBLIC taskgrasp_core PRIVATE fcl ${urdfdom_LIBRARIES})
target_include_directories(taskgrasp_robot SYSTEM PRIVATE ${urdfdom_INCLUDE_DIRS})

taskgrasp_module(planning)
# OMPL only in arm_planner.cpp.
target_link_libraries(taskgrasp_planning PUBLIC taskgrasp_robot taskgrasp_mapping PRIVATE ${OMPL_LIBRARIES})
target_include_directories(taskgrasp_planning SYSTEM PRIVATE ${OMPL_INCLUDE_DIRS})

set(TASKGRASP_ALL_MODULES taskgrasp_core taskgrasp_perception taskgrasp_sim taskgrasp_grasp
    taskgrasp_mapping taskgrasp_nbv taskgrasp_registration taskgrasp_robot taskgrasp_planning)

taskgrasp_module(drivers)
# The device drivers need only core; libpcap stays private to pcap_reader.cpp.
target_link_libraries(taskgrasp_drivers PUBLIC taskgrasp_core PRIVATE ${PCAP_LIBRARY})
target_include_directories(taskgrasp_drivers SYSTEM PRIVATE ${PCAP_INCLUDE_DIR})
list(APPEND TASKGRASP_ALL_MODULES taskgrasp_drivers)

if(TASKGRASP_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/cpp/test_*.cpp)
  foreach(src ${test_sources})
    get_filename_component(test_name ${src} NAME_WE)
    add_executable(${test_name} ${src})
    target_link_libraries(${test_name} PRIVATE ${TASKGRASP_ALL_MODULES} GTest::gtest_main)
    target_compile_definitions(${test_name} PRIVATE TASKGRASP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    taskgrasp_warnings(${test_name})
    gtest_discover_tests(${test_name} DISCOVERY_TIMEOUT 60
                         WORKING_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR})
  endforeach()
endif()

if(TASKGRASP_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  file(GLOB bench_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/benchmarks/bench_*.cpp)
  foreach(src ${bench_sources})
    get_filename_component(bench_name ${src} NAME_WE)
    add_executable(${bench_name} ${src})
    target_link_libraries(${bench_name} PRIVATE ${TASKGRASP_ALL_MODULES} benchmark::benchmark)
    target_compile_definitions(${bench_name} PRIVATE TASKGRASP_SOURCE_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
    taskgrasp_warnings(${bench_name})
  endforeach()
  # The registration benchmark runs PCL's own GICP side by side with taskgrasp's.
  if(TARGET bench_registration)
    target_include_directories(bench_registration SYSTEM PRIVATE ${PCL_INCLUDE_DIRS})
    target_compile_definitions(bench_registration PRIVATE ${PCL_DEFINITIONS})
    target_link_libraries(bench_registration PRIVATE ${PCL_REGISTRATION_LIBRARIES})
    # GCC 12 reports a false -Warray-bounds inside Eigen's SSE loads as PCL's GICP instantiates them.
    target_compile_options(bench_registration PRIVATE -Wno-array-bounds)
  endif()
endif()

if(TASKGRASP_BUILD_PYTHON)
  find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 3.0 CONFIG REQUIRED)  # py::native_enum: status enums are enum.Enum
  file(GLOB binding_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.cpp)
  pybind11_add_module(_core ${binding_sources})
  target_link_libraries(_core PRIVATE ${TASKGRASP_ALL_MODULES})
  taskgrasp_warnings(_core)
  install(TARGETS _core LIBRARY DESTINATION taskgrasp)
  # The robot description ships in the wheel as taskgrasp/hardware/ (taskgrasp.robot finds it).
  install(DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/hardware/urdf DESTINATION taskgrasp/hardware)
endif()
