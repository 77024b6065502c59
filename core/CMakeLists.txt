# avslam::core depends on nothing else of ours (checked below).
avslam_add_library(core DEPS ${AVSLAM_BLAS_LINK} Eigen3::Eigen Ceres::ceres nlohmann_json::nlohmann_json)
# Executables export avslam's GOMP_parallel so that CHOLMOD's calls reach it
# (core/include/avslam/core/openmp_scope.h).
target_link_options(avslam_core INTERFACE "LINKER:--export-dynamic-symbol=GOMP_parallel")
get_target_property(_core_deps avslam_core LINK_LIBRARIES)
foreach(_d ${_core_deps})
  if(_d MATCHES "^avslam")
    message(FATAL_ERROR "avslam::core must not depend on ${_d}")
  endif()
endforeach()
