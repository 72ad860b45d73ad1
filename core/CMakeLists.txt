# core: the library every other folder uses. Depends on no other folder of this project.
add_library(g2p_core
  util/check.h
  tensor/allocator.cc tensor/shape.cc tensor/tensor.cc tensor/broadcast.cc tensor/gemm.cc tensor/sgemm_packed.cc
  parallel/parallel.cc
  random/rng.cc
  autodiff/var.cc autodiff/im2col.cc
  autodiff/ops_elementwise.cc autodiff/ops_linalg.cc autodiff/ops_reduce.cc autodiff/ops_norm.cc
  autodiff/ops_conv.cc autodiff/ops_spatial.cc autodiff/ops_shape.cc autodiff/ops_attention.cc
  testing/gradcheck.cc
  nn/module.cc nn/layers.cc nn/transformer.cc
  optim/optimizer.cc
  io/atomic_file.cc io/safetensors.cc io/hdf5_util.cc io/recording.cc io/demos.cc io/npy.cc
  geometry/rotation6d.cc
  gameplay/finger_curl.cc gameplay/segment.cc gameplay/grasp_intervals.cc gameplay/label_quality.cc gameplay/affordance_labels.cc gameplay/palm_refinement.cc
  analysis/gmm.cc analysis/tracking_quality.cc analysis/diversity.cc
  backbone/embedded.cc backbone/precomputed.cc
)
target_include_directories(g2p_core PUBLIC ${PROJECT_SOURCE_DIR})
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(Ceres REQUIRED)
target_link_libraries(g2p_core PUBLIC TBB::tbb PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json Ceres::ceres ${HDF5_C_LIBRARIES})
# Public so tests (and later formats) can use core/io/hdf5_util.h; only .cc files include it.
target_include_directories(g2p_core PUBLIC ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(g2p_core PRIVATE ${HDF5_C_DEFINITIONS})
# GCC 12 reports false "maybe-uninitialized" warnings inside its own AVX-512 intrinsics when
# inlining Eigen's GEMM kernels and fixed-size reductions (not our code; "uninitialized" in RelWithDebInfo);
# silence just those files.
set_source_files_properties(tensor/gemm.cc analysis/gmm.cc PROPERTIES COMPILE_OPTIONS "-Wno-maybe-uninitialized;-Wno-uninitialized")
