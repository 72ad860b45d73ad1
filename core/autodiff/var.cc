// Reverse-mode autodiff: graph recording, topological traversal and gradient accumulation.
#include "core/autodiff/var.h"

#include <unordered_set>

#include "core/util/check.h"

namespace g2p {
namespace {
thread_local bool grad_enabled = true;
}  // namespace

bool GradEnabled() {
  return grad_enabled;
}
NoGradGuard::NoGradGuard() : previous_(grad_enabled) {
  grad_enabled = false;
}
NoGradGuard::~NoGradGuard() {
  grad_enabled = previous_;
}

template <typename T>
bool GradSink<T>::needs(int i) const {
  return node_->inputs[i].requires_grad();
}

template <typename T>
void GradSink<T>::Add(int i, const TensorT<T>& g) {
  if (!needs(i)) return;
  Node<T>& in = *const_cast<Node<T>*>(node_->inputs[i].node());
  G2P_CHECK(g.shape() == in.value.shape(), OpName(node_->op), i, ToString(g.shape()), ToString(in.value.shape()));
  if (!in.grad.defined()) {
    in.grad = g.Clone();
  } else {
    in.grad.AddInPlace(g);
  }
}

template <typename T>
void GradSink<T>::Take(int i, TensorT<T>&& g) {
  if (!needs(i)) return;
  Node<T>& in = *const_cast<Node<T>*>(node_->inputs[i].node());
  G2P_CHECK(g.shape() == in.value.shape(), OpName(node_->op), i, ToString(g.shape()), ToString(in.value.shape()));
  if (!in.grad.defined() && g.is_contiguous()) {
    in.grad = std::move(g);
  } else if (!in.grad.defined()) {
    in.grad = g.Contiguous().Clone();
  } else {
    in.grad.AddInPlace(g);
  }
}

template <typename T>
void GradSink<T>::AddToSlice(int i, int axis, int64_t start, int64_t end, int64_t step, const TensorT<T>& g) {
  if (!needs(i)) return;
  Node<T>& in = *const_cast<Node<T>*>(node_->inputs[i].node());
  if (!in.grad.defined()) in.grad = TensorT<T>::Zeros(in.value.shape());
  in.grad.Slice(axis, start, end, step).AddFrom(g);
}

template <typename T>
VarT<T>::VarT(TensorT<T> value, bool requires_grad) : node_(std::make_shared<Node<T>>()) {
  node_->value = std::move(value);
  node_->requires_grad = requires_grad;
}

template <typename T>
VarT<T> MakeVar(Op op, TensorT<T> value, std::vector<VarT<T>> inputs, BackwardFn<T> backward) {
  VarT<T> out(std::move(value), false);
  out.node_->op = op;
  if (!grad_enabled) return out;
  bool any = false;
  for (const auto& in : inputs) any = any || in.requires_grad();
  if (!any) return out;
  out.node_->requires_grad = true;
  out.node_->inputs = std::move(inputs);
  out.node_->backward = std::move(backward);
  return out;
}

template <typename T>
void VisitGraph(const VarT<T>& root, const std::function<void(const VarT<T>&)>& f) {
  // Iterative post-order DFS: graphs of deep transformers would overflow a recursive one.
  std::unordered_set<const Node<T>*> seen;
  std::vector<std::pair<VarT<T>, size_t>> stack = {{root, 0}};
  seen.insert(root.node());
  while (!stack.empty()) {
    auto& [v, next] = stack.back();
    if (next < v.inputs().size()) {
      const VarT<T>& child = v.inputs()[next++];
      if (seen.insert(child.node()).second) stack.push_back({child, 0});
    } else {
      f(v);
      stack.pop_back();
    }
  }
}

template <typename T>
void VarT<T>::Backward() const {
  G2P_CHECK(node_ && node_->value.numel() == 1, ToString(shape()));
  G2P_CHECK(node_->requires_grad, "Backward() on a Var that does not require grad");
  std::vector<VarT<T>> order;
  VisitGraph<T>(*this, [&](const VarT<T>& v) {
    if (v.requires_grad()) order.push_back(v);
  });
  TensorT<T> seed = TensorT<T>::Full(shape(), T(1));
  if (node_->grad.defined()) {
    node_->grad.AddInPlace(seed);
  } else {
    node_->grad = seed;
  }
  for (auto it = order.rbegin(); it != order.rend(); ++it) {
    Node<T>& n = *it->node_;
    if (!n.backward) continue;  // a leaf
    if (n.grad.defined()) {
      GradSink<T> sink(&n);
      n.backward(n.grad, n.inputs, sink);
    }
    n.grad = TensorT<T>();
    n.inputs.clear();
    n.backward = nullptr;
  }
}

template class VarT<float>;
template class VarT<double>;
template class GradSink<float>;
template class GradSink<double>;
template Var MakeVar(Op, Tensor, std::vector<Var>, BackwardFn<float>);
template Var64 MakeVar(Op, Tensor64, std::vector<Var64>, BackwardFn<double>);
template void VisitGraph(const Var&, const std::function<void(const Var&)>&);
template void VisitGraph(const Var64&, const std::function<void(const Var64&)>&);

}  // namespace g2p
