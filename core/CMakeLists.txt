# core: the library every other folder uses, as two targets with the direction enforced below.
#
#   g2p_core  the tensor/autodiff/nn/optim core: tensors, autodiff ops, modules, optimisers,
#             checkpoints (safetensors, NPY), geometry, RNG, parallel loops. Eigen and oneTBB only,
#             so a program that trains a network links no HDF5, Ceres, OpenCV or Bullet.
#   g2p_data  the data library on top of it, everything under core/data/: HDF5 recordings, labels and demos, the gameplay
#             pipeline (grasp intervals, Eq. 1/2 labels, Ceres refinement), Table V analysis and
#             the frozen backbones.
add_library(g2p_core
  util/check.h util/registry.cc util/config.cc util/identity.cc
  tensor/allocator.cc tensor/shape.cc tensor/tensor.cc tensor/broadcast.cc tensor/gemm.cc tensor/sgemm_packed.cc
  parallel/parallel.cc
  random/rng.cc random/bootstrap.cc
  autodiff/var.cc autodiff/im2col.cc
  autodiff/ops_elementwise.cc autodiff/ops_linalg.cc autodiff/ops_reduce.cc autodiff/ops_norm.cc
  autodiff/ops_conv.cc autodiff/ops_spatial.cc autodiff/ops_shape.cc autodiff/ops_attention.cc
  testing/gradcheck.cc
  nn/module.cc nn/layers.cc nn/transformer.cc nn/checkpoint.cc
  optim/optimizer.cc
  io/atomic_file.cc io/termination.cc io/output_lock.cc io/safetensors.cc io/npy.cc io/file_hash.cc io/step_log.cc
  geometry/rotation6d.cc
)
target_include_directories(g2p_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(g2p_core PUBLIC TBB::tbb nlohmann_json::nlohmann_json PRIVATE Eigen3::Eigen)

add_library(g2p_data
  data/io/hdf5_util.cc data/io/recording.cc data/io/demos.cc data/io/demos_layout.cc
  data/gameplay/finger_curl.cc data/gameplay/segment.cc data/gameplay/grasp_intervals.cc data/gameplay/label_quality.cc
  data/gameplay/affordance_labels.cc data/gameplay/palm_refinement.cc
  data/analysis/gmm.cc data/analysis/tracking_quality.cc data/analysis/diversity.cc data/analysis/first_close.cc
  data/backbone/resample.cc data/backbone/embedded.cc data/backbone/scene_cnn.cc data/backbone/precomputed.cc
  data/backbone/registry.cc
)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Ceres REQUIRED)
target_link_libraries(g2p_data PUBLIC g2p_core PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres ${HDF5_C_LIBRARIES})
# Public so tests (and later formats) can use core/data/io/hdf5_util.h; only .cc files include it.
target_include_directories(g2p_data PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(g2p_data PRIVATE ${HDF5_C_DEFINITIONS})
# `learned` alone loads the backbone weights the repository ships (core/data/backbone/weights/README.md).
set_source_files_properties(data/backbone/scene_cnn.cc PROPERTIES COMPILE_DEFINITIONS
  "G2P_BACKBONE_WEIGHTS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/data/backbone/weights\"")

# A folder shows a file's library: the data library's sources are under data/, the core's are not.
foreach(lib g2p_core g2p_data)
  get_target_property(sources ${lib} SOURCES)
  foreach(src IN LISTS sources)
    string(REGEX MATCH "^data/" in_data "${src}")
    if(lib STREQUAL "g2p_data" AND NOT in_data OR NOT lib STREQUAL "g2p_data" AND in_data)
      message(FATAL_ERROR "${lib}: ${src} — g2p_data's sources live under core/data/, g2p_core's outside it")
    endif()
  endforeach()
endforeach()

# The direction, enforced: the tensor core links nothing of the data stack or the simulators.
get_target_property(core_links g2p_core LINK_LIBRARIES)
foreach(lib IN LISTS core_links)
  if(lib MATCHES "(hdf5|HDF5|ceres|Ceres|opencv|OpenCV|Bullet|bullet|g2p_)")
    message(FATAL_ERROR "g2p_core must link only Eigen, oneTBB and nlohmann_json, not ${lib}")
  endif()
endforeach()

# GCC 12 reports false "maybe-uninitialized" warnings inside its own AVX-512 intrinsics when
# inlining Eigen's GEMM kernels and fixed-size reductions (not our code; "uninitialized" in RelWithDebInfo);
# silence just those files.
set_source_files_properties(tensor/gemm.cc data/analysis/gmm.cc PROPERTIES COMPILE_OPTIONS "${G2P_QUIET_UNINITIALIZED}")
