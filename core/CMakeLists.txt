# core: the library every other folder uses, as two targets with the direction enforced below.
#
#   g2p_core  the tensor/autodiff/nn/optim core: tensors, autodiff ops, modules, optimisers,
#             checkpoints (safetensors, NPY), geometry, RNG, parallel loops. Eigen and oneTBB only,
#             so a program that trains a network links no HDF5, Ceres, OpenCV or Bullet.
#   g2p_data  the data library on top of it: HDF5 recordings, labels and demos, the gameplay
#             pipeline (grasp intervals, Eq. 1/2 labels, Ceres refinement), Table V analysis and
#             the frozen backbones.
add_library(g2p_core
  util/check.h util/registry.cc util/config.cc
  tensor/allocator.cc tensor/shape.cc tensor/tensor.cc tensor/broadcast.cc tensor/gemm.cc tensor/sgemm_packed.cc
  parallel/parallel.cc
  random/rng.cc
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
target_link_libraries(g2p_core PUBLIC TBB::tbb PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)

add_library(g2p_data
  io/hdf5_util.cc io/recording.cc io/demos.cc io/demos_layout.cc
  gameplay/finger_curl.cc gameplay/segment.cc gameplay/grasp_intervals.cc gameplay/label_quality.cc gameplay/affordance_labels.cc gameplay/palm_refinement.cc
  analysis/gmm.cc analysis/tracking_quality.cc analysis/diversity.cc
  backbone/resample.cc backbone/embedded.cc backbone/scene_cnn.cc backbone/precomputed.cc backbone/registry.cc
)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Ceres REQUIRED)
target_link_libraries(g2p_data PUBLIC g2p_core PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres ${HDF5_C_LIBRARIES})
# Public so tests (and later formats) can use core/io/hdf5_util.h; only .cc files include it.
target_include_directories(g2p_data PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(g2p_data PRIVATE ${HDF5_C_DEFINITIONS})
# `learned` alone loads the backbone weights the repository ships (core/backbone/weights/README.md).
set_source_files_properties(backbone/scene_cnn.cc PROPERTIES COMPILE_DEFINITIONS
  "G2P_BACKBONE_WEIGHTS_DIR=\"${CMAKE_CURRENT_SOURCE_DIR}/backbone/weights\"")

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
set_source_files_properties(tensor/gemm.cc analysis/gmm.cc PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-uninitialized")
