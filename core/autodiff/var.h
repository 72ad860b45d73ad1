// VarT<T>: a tensor that remembers how it was computed, for reverse-mode autodiff.
//
// A Var is a shared handle to a graph node (value, grad, op tag, inputs, backward closure).
// Backward() on a one-element Var walks the graph in reverse topological order and accumulates
// gradients into every node that requires them; leaf gradients add up across calls until
// ZeroGrad(). Interior nodes drop their gradient, inputs and closure once used, so the graph is
// freed as it is differentiated (like PyTorch without retain_graph).
#pragma once

#include <functional>
#include <memory>
#include <vector>

#include "core/autodiff/op.h"
#include "core/tensor/tensor.h"

namespace g2p {

template <typename T>
class VarT;
template <typename T>
struct Node;

// Collects the gradients a node's backward closure hands to its inputs.
template <typename T>
class GradSink {
 public:
  explicit GradSink(Node<T>* node) : node_(node) {}
  bool needs(int i) const;
  void Add(int i, const TensorT<T>& g);  // copies g the first time
  void Take(int i, TensorT<T>&& g);      // g must be freshly computed (not aliased elsewhere)
  // Adds g into the slice [start, end) by step along axis of input i's gradient, in place:
  // what a slice's backward needs, without a zero tensor of the full shape per slice.
  void AddToSlice(int i, int axis, int64_t start, int64_t end, int64_t step, const TensorT<T>& g);

 private:
  Node<T>* node_;
};

template <typename T>
using BackwardFn = std::function<void(const TensorT<T>& grad, const std::vector<VarT<T>>& in, GradSink<T>& out)>;

template <typename T>
struct Node {
  TensorT<T> value;
  TensorT<T> grad;  // undefined until something flows in
  Op op = Op::kLeaf;
  bool requires_grad = false;
  std::vector<VarT<T>> inputs;
  BackwardFn<T> backward;
};

template <typename T>
class VarT {
 public:
  VarT() = default;
  explicit VarT(TensorT<T> value, bool requires_grad = false);

  bool defined() const { return node_ != nullptr; }
  const TensorT<T>& value() const { return node_->value; }
  TensorT<T>& mutable_value() { return node_->value; }  // for optimisers: in-place on leaves
  const TensorT<T>& grad() const { return node_->grad; }
  TensorT<T>& mutable_grad() { return node_->grad; }  // for clipping and optimisers
  const Shape& shape() const { return node_->value.shape(); }
  int64_t size(int axis) const { return node_->value.size(axis); }
  int dim() const { return node_->value.dim(); }
  bool requires_grad() const { return node_->requires_grad; }
  Op op() const { return node_->op; }
  const std::vector<VarT>& inputs() const { return node_->inputs; }
  const Node<T>* node() const { return node_.get(); }

  void set_requires_grad(bool r) { node_->requires_grad = r; }
  void ZeroGrad() { node_->grad = TensorT<T>(); }
  void Backward() const;  // this must hold one element
  VarT Detach() const { return VarT(node_->value, false); }

 private:
  template <typename U>
  friend VarT<U> MakeVar(Op, TensorT<U>, std::vector<VarT<U>>, BackwardFn<U>);
  std::shared_ptr<Node<T>> node_;
};

using Var = VarT<float>;
using Var64 = VarT<double>;

// Records an op result. Without grad mode or without an input that requires grad, the result
// is a constant with no history, so inference builds no graph.
template <typename T>
VarT<T> MakeVar(Op op, TensorT<T> value, std::vector<VarT<T>> inputs, BackwardFn<T> backward);

// Grad mode is per thread: each worker of a parallel sweep decides for itself.
bool GradEnabled();
class NoGradGuard {
 public:
  NoGradGuard();
  ~NoGradGuard();
  NoGradGuard(const NoGradGuard&) = delete;
  NoGradGuard& operator=(const NoGradGuard&) = delete;

 private:
  bool previous_;
};

// Calls f on every node of the graph below root once, inputs before the nodes that use them.
template <typename T>
void VisitGraph(const VarT<T>& root, const std::function<void(const VarT<T>&)>& f);

extern template class VarT<float>;
extern template class VarT<double>;

}  // namespace g2p
