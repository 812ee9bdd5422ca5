cmake_minimum_required(VERSION 3.20)
project(panoair VERSION 0.1.0 LANGUAGES CXX)

# Release by default: a SLAM system built without optimisation is not the system we measure.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(PANOAIR_WERROR "Treat warnings as errors" OFF)
option(PANOAIR_BUILD_TESTS "Build the unit and end-to-end tests" ON)
option(PANOAIR_BUILD_BENCH "Build the micro-benchmarks" ON)
if(DEFINED ENV{CI})
  set(PANOAIR_WERROR ON)
endif()

add_compile_options(-Wall -Wextra -Wpedantic)
if(PANOAIR_WERROR)
  add_compile_options(-Werror)
endif()
# Release keeps assertions on: the cheap invariant checks of the library must fire in the
# builds we measure too (architecture.md, "Errors"). Eigen's own checks are not cheap: a range
# check on every coefficient access of the small fixed-size products in the residuals and
# matching loops; Release turns those off (EIGEN_NO_DEBUG), our assert()s stay.
set(CMAKE_CXX_FLAGS_RELEASE "-O2")
add_compile_definitions($<$<CONFIG:Release>:EIGEN_NO_DEBUG>)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
find_package(OpenCVModules REQUIRED)
find_package(Ceres 2 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(spdlog REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(Threads REQUIRED)

include(cmake/PanoairModule.cmake)

# Modules, in dependency order (architecture.md, "Modules"). Each links exactly its row.
add_subdirectory(src/core)
add_subdirectory(src/camera)
add_subdirectory(src/imu)
add_subdirectory(src/geometry)
add_subdirectory(src/feature)
add_subdirectory(src/map)
add_subdirectory(src/optimize)
add_subdirectory(src/slam)
add_subdirectory(src/io)
add_subdirectory(src/sim)
add_subdirectory(src/eval)

add_subdirectory(apps/panoair)

if(PANOAIR_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(PANOAIR_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  endif()
endif()
