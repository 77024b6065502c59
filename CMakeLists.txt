cmake_minimum_required(VERSION 3.16)
project(avslam VERSION 0.1.0 LANGUAGES CXX)

option(AVSLAM_BUILD_TESTS "Build the GoogleTest suite" ON)
option(AVSLAM_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(AVSLAM_BUILD_TOOLS "Build the avslam command line" ON)
option(AVSLAM_WERROR "Treat warnings as errors (on in CI)" OFF)
option(AVSLAM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(AVSLAM_FUZZ "Build libFuzzer targets (needs clang)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)

find_program(AVSLAM_CCACHE ccache)
if(AVSLAM_CCACHE)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${AVSLAM_CCACHE})
endif()

include(AvslamDefaults)
include(GNUInstallDirs)

# Debian's PCL config pulls in VTK (and MPI through it); avslam uses no VTK.
set(CMAKE_DISABLE_FIND_PACKAGE_VTK ON CACHE BOOL "" FORCE)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc imgcodecs video calib3d features2d)
find_package(PCL 1.12 REQUIRED COMPONENTS common kdtree search)
find_package(BZip2 REQUIRED)
find_package(Threads REQUIRED)

# BLAS for CHOLMOD's supernodal factorisation (every SPARSE_NORMAL_CHOLESKY
# solve: pose graphs, batch smoothing). Debian's Ceres links ATLAS's
# libf77blas directly, so switching the libblas.so.3 alternative changes
# nothing: the executables must name OpenBLAS ahead of Ceres on their link
# line for its dgemm/dsyrk/dpotrf to be the ones bound. The serial build
# keeps solves single-threaded and deterministic. Measured in
# docs/pose-graphs.md (3-D pose graphs and city10000 1.1-1.6x faster).
option(AVSLAM_OPENBLAS "Bind BLAS/LAPACK to OpenBLAS (serial) when installed" ON)
set(AVSLAM_BLAS_LINK "")
if(AVSLAM_OPENBLAS)
  # libopenblas.so.0 in the default library folder is the Debian alternative
  # (a folder of its own would put OpenBLAS's libblas.so.3 on every RPATH).
  find_library(AVSLAM_OPENBLAS_LIBRARY NAMES libopenblas.so.0)
  if(AVSLAM_OPENBLAS_LIBRARY)
    set(AVSLAM_BLAS_LINK "-Wl,--push-state,--no-as-needed" ${AVSLAM_OPENBLAS_LIBRARY} "-Wl,--pop-state")
    message(STATUS "avslam: BLAS/LAPACK from ${AVSLAM_OPENBLAS_LIBRARY}")
  else()
    message(STATUS "avslam: OpenBLAS (libopenblas0-serial) not found; BLAS/LAPACK as Ceres links them")
  endif()
endif()

add_subdirectory(core)
add_subdirectory(factors)
add_subdirectory(frontends)
add_subdirectory(initialization)
add_subdirectory(core/estimator)
add_subdirectory(tools)

if(AVSLAM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(AVSLAM_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(benchmarks)
endif()
if(AVSLAM_FUZZ)  # libFuzzer targets for the parsers (clang; scripts/fuzz.sh)
  add_subdirectory(tests/fuzz)
endif()

# ---- install + export -------------------------------------------------------
include(CMakePackageConfigHelpers)
install(EXPORT avslamTargets NAMESPACE avslam:: FILE avslamTargets.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avslam)
configure_package_config_file(cmake/avslamConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/avslamConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avslam)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/avslamConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/avslamConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/avslamConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/avslam)
