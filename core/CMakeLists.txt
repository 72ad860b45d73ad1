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
  io/atomic_file.cc io/safetensors.cc
  geometry/rotation6d.cc
)
target_include_directories(g2p_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(g2p_core PUBLIC TBB::tbb PRIVATE Eigen3::Eigen nlohmann_json::nlohmann_json)
# GCC 12 reports false "maybe-uninitialized" warnings inside its own AVX-512 intrinsics when
# inlining Eigen's GEMM kernels (not our code); silence just that file.
set_source_files_properties(tensor/gemm.cc tensor/sgemm_packed.cc PROPERTIES COMPILE_OPTIONS -Wno-maybe-uninitialized)
