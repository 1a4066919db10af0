#include "coordinator/linear.hpp"

#include <stdexcept>

namespace privflock::nn {

template <class T>
Linear<T>::Linear(int in_features, int out_features)
    : in_(in_features),
      out_(out_features),
      weight_("weight", {out_features, in_features}),
      bias_("bias", {out_features}) {
  if (in_features < 1 || out_features < 1) throw std::invalid_argument("Linear: sizes must be >= 1");
}

template <class T>
void Linear<T>::forward(const T* x, int batch, T* y) {
  x_ = x;
  batch_ = batch;
  // Row-major W (out × in) is column-major Wᵀ (in × out).
  ConstMatrixMap<T> Wt(weight_.value.data(), in_, out_);
  ConstMatrixMap<T> X(x, in_, batch);
  MatrixMap<T> Y(y, out_, batch);
  ConstVectorMap<T> b(bias_.value.data(), out_);
  Y.noalias() = Wt.transpose() * X;
  Y.colwise() += b;
}

template <class T>
void Linear<T>::backward(const T* dy, T* dx) {
  ConstMatrixMap<T> X(x_, in_, batch_);
  ConstMatrixMap<T> dY(dy, out_, batch_);
  MatrixMap<T> dWt(weight_.grad.data(), in_, out_);
  dWt.noalias() = X * dY.transpose();
  VectorMap<T> db(bias_.grad.data(), out_);
  db.noalias() = dY.rowwise().sum();
  if (dx != nullptr) {
    ConstMatrixMap<T> Wt(weight_.value.data(), in_, out_);
    MatrixMap<T> dX(dx, in_, batch_);
    dX.noalias() = Wt * dY;
  }
}

template class Linear<float>;
template class Linear<double>;

}  // namespace privflock::nn
