// CHOLMOD stays in this file.
#include <cholmod.h>

#include <cmath>
#include <stdexcept>
#include <vector>

#include "planner/perimeter/nmea_perimeter.hpp"

namespace swath::perimeter {
namespace {

class Cholmod {
 public:
  Cholmod() { cholmod_start(&c_); }
  ~Cholmod() { cholmod_finish(&c_); }
  Cholmod(const Cholmod&) = delete;
  Cholmod& operator=(const Cholmod&) = delete;
  cholmod_common* get() { return &c_; }

 private:
  cholmod_common c_;
};

}  // namespace

Ring smooth_closed_ring(const Ring& z, const std::vector<double>& data_weight, double weight,
                        double huber_m, int iterations) {
  const std::size_t n = z.size();
  if (data_weight.size() != n) throw std::invalid_argument("smooth_closed_ring: one weight per point");
  if (n < 5 || weight <= 0) return z;
  Cholmod cm;
  std::vector<double> w(n, 1.0);  // per second-difference Huber weights
  Ring x = z;
  for (int it = 0; it < iterations; ++it) {
    // A = diag(data_weight) + weight * D^T W D, D the cyclic second difference (rows i: x_{i-1} - 2x_i + x_{i+1}).
    // stype 1: symmetric, upper triangle stored; duplicate entries are summed on conversion.
    cholmod_triplet* t = cholmod_allocate_triplet(n, n, 7 * n, 1, CHOLMOD_REAL, cm.get());
    auto add = [&](std::size_t r, std::size_t c, double v) {
      if (r > c) std::swap(r, c);
      auto* ri = static_cast<int*>(t->i);
      auto* ci = static_cast<int*>(t->j);
      auto* vx = static_cast<double*>(t->x);
      ri[t->nnz] = static_cast<int>(r);
      ci[t->nnz] = static_cast<int>(c);
      vx[t->nnz] = v;
      ++t->nnz;
    };
    for (std::size_t i = 0; i < n; ++i) add(i, i, data_weight[i]);
    for (std::size_t i = 0; i < n; ++i) {
      const std::size_t idx[3] = {(i + n - 1) % n, i, (i + 1) % n};
      const double coef[3] = {1.0, -2.0, 1.0};
      for (int a = 0; a < 3; ++a) {
        for (int b = a; b < 3; ++b) {
          add(idx[a], idx[b], weight * w[i] * coef[a] * coef[b]);
        }
      }
    }
    cholmod_sparse* A = cholmod_triplet_to_sparse(t, t->nnz, cm.get());
    cholmod_free_triplet(&t, cm.get());
    cholmod_factor* L = cholmod_analyze(A, cm.get());
    cholmod_factorize(A, L, cm.get());
    if (cm.get()->status != CHOLMOD_OK) {
      cholmod_free_factor(&L, cm.get());
      cholmod_free_sparse(&A, cm.get());
      throw std::runtime_error("perimeter smoothing: CHOLMOD factorisation failed");
    }
    cholmod_dense* b = cholmod_zeros(n, 2, CHOLMOD_REAL, cm.get());
    auto* bx = static_cast<double*>(b->x);
    for (std::size_t i = 0; i < n; ++i) {
      bx[i] = data_weight[i] * z[i].x;
      bx[n + i] = data_weight[i] * z[i].y;
    }
    cholmod_dense* sol = cholmod_solve(CHOLMOD_A, L, b, cm.get());
    const auto* sx = static_cast<const double*>(sol->x);
    for (std::size_t i = 0; i < n; ++i) x[i] = {sx[i], sx[n + i]};
    cholmod_free_dense(&sol, cm.get());
    cholmod_free_dense(&b, cm.get());
    cholmod_free_factor(&L, cm.get());
    cholmod_free_sparse(&A, cm.get());
    // Huber weights from the current second differences.
    for (std::size_t i = 0; i < n; ++i) {
      const Point2 d = x[(i + n - 1) % n] - 2.0 * x[i] + x[(i + 1) % n];
      const double r = norm(d);
      w[i] = r <= huber_m ? 1.0 : huber_m / r;
    }
  }
  return x;
}

}  // namespace swath::perimeter
