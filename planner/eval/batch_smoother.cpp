#include "planner/eval/batch_smoother.hpp"

#include <cholmod.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

namespace swath::eval {
namespace {

// One residual row: value, sigma, and up to 8 (variable, derivative) pairs.
struct Row {
  double r = 0.0;
  double sigma = 1.0;
  bool robust = false;
  int n = 0;
  std::array<int, 8> var{};
  std::array<double, 8> d{};
  void add(int v, double dv) {
    var[static_cast<std::size_t>(n)] = v;
    d[static_cast<std::size_t>(n)] = dv;
    ++n;
  }
};

// Normal equations H dx = -g, H accumulated as triplets (upper triangle) for CHOLMOD.
class Normal {
 public:
  Normal(std::size_t n_vars, cholmod_common* c) : n_(n_vars), c_(c), g_(n_vars, 0.0) {}
  // gate > 0: a robust row beyond gate sigmas is an outlier and left out (after the first
  // iterations have brought the estimate near the inliers).
  double add(const Row& row, double robust_c, double gate = 0.0) {
    const double z = row.r / row.sigma;
    double w = 1.0 / (row.sigma * row.sigma);
    double cost = z * z;
    if (row.robust && gate > 0.0 && std::abs(z) > gate) return robust_c * robust_c * std::log1p(gate * gate / (robust_c * robust_c));
    if (row.robust) {
      const double u = z / robust_c;
      w /= 1.0 + u * u;  // Cauchy IRLS weight
      cost = robust_c * robust_c * std::log1p(u * u);
    }
    for (int a = 0; a < row.n; ++a) {
      g_[static_cast<std::size_t>(row.var[a])] += w * row.d[a] * row.r;
      for (int b = 0; b < row.n; ++b) {
        if (row.var[a] > row.var[b]) continue;
        rows_.push_back(row.var[a]);
        cols_.push_back(row.var[b]);
        vals_.push_back(w * row.d[a] * row.d[b]);
      }
    }
    return cost;
  }
  // Solves and returns dx.
  std::vector<double> solve() {
    cholmod_triplet* t = cholmod_allocate_triplet(n_, n_, rows_.size(), 1, CHOLMOD_REAL, c_);
    auto* ti = static_cast<int*>(t->i);
    auto* tj = static_cast<int*>(t->j);
    auto* tx = static_cast<double*>(t->x);
    for (std::size_t k = 0; k < rows_.size(); ++k) {
      ti[k] = rows_[k];
      tj[k] = cols_[k];
      tx[k] = vals_[k];
    }
    t->nnz = rows_.size();
    cholmod_sparse* h = cholmod_triplet_to_sparse(t, rows_.size(), c_);
    cholmod_free_triplet(&t, c_);
    cholmod_factor* f = cholmod_analyze(h, c_);
    cholmod_factorize(h, f, c_);
    const bool ok = c_->status == CHOLMOD_OK;
    cholmod_dense* b = cholmod_zeros(n_, 1, CHOLMOD_REAL, c_);
    auto* bx = static_cast<double*>(b->x);
    for (std::size_t k = 0; k < n_; ++k) bx[k] = -g_[k];
    cholmod_dense* x = ok ? cholmod_solve(CHOLMOD_A, f, b, c_) : nullptr;
    std::vector<double> dx(n_, 0.0);
    if (x != nullptr) {
      std::copy_n(static_cast<double*>(x->x), n_, dx.begin());
      cholmod_free_dense(&x, c_);
    }
    cholmod_free_dense(&b, c_);
    cholmod_free_factor(&f, c_);
    cholmod_free_sparse(&h, c_);
    if (!ok) throw std::runtime_error("smoother: normal equations are not positive definite");
    return dx;
  }

 private:
  std::size_t n_;
  cholmod_common* c_;
  std::vector<double> g_;
  std::vector<int> rows_, cols_;
  std::vector<double> vals_;
};

struct Cholmod {
  cholmod_common c;
  Cholmod() {
    cholmod_start(&c);
    c.print = 0;
  }
  ~Cholmod() { cholmod_finish(&c); }
};

// Index of the record closest in time to t (records sorted by time), or -1 beyond window.
template <typename T>
long nearest(const std::vector<T>& v, double t, double window) {
  auto it = std::lower_bound(v.begin(), v.end(), t, [](const T& a, double x) { return a.t_s < x; });
  long best = -1;
  double best_dt = window;
  for (auto j : {it - v.begin() - 1, it - v.begin()}) {
    if (j < 0 || j >= static_cast<long>(v.size())) continue;
    const double dt = std::abs(v[static_cast<std::size_t>(j)].t_s - t);
    if (dt <= best_dt) {
      best_dt = dt;
      best = j;
    }
  }
  return best;
}

}  // namespace

SmootherResult smooth_trajectory(const MissionLog& log, const SmootherOptions& o) {
  if (log.odom.size() < 2) throw std::invalid_argument("smoother: the log has no /sensors/odom records");
  if (log.gnss.empty()) throw std::invalid_argument("smoother: the log has no /sensors/gnss records");
  const std::size_t n = log.odom.size();
  const int sd = static_cast<int>(3 * n), sr = sd + 1;
  std::vector<double> x(3 * n + 2, 0.0);
  x[static_cast<std::size_t>(sd)] = 1.0;
  x[static_cast<std::size_t>(sr)] = 1.0;

  // Which fix / heading belongs to which pose.
  std::vector<long> fix_of(n, -1), hdg_of(n, -1);
  for (std::size_t k = 0; k < n; ++k) {
    fix_of[k] = nearest(log.gnss, log.odom[k].t_s, o.match_window_s);
    hdg_of[k] = nearest(log.heading, log.odom[k].t_s, o.match_window_s);
  }
  const double fix_interval_s =
      log.gnss.size() > 1 ? (log.gnss.back().t_s - log.gnss.front().t_s) / static_cast<double>(log.gnss.size() - 1)
                          : 1.0;
  const double untrusted_inflation =
      std::sqrt(std::max(1.0, o.untrusted_correlation_s / std::max(fix_interval_s, 1e-3)));
  auto fix_sigma = [&](const GnssObs& g) {
    if (g.quality == 4) return std::max(o.fixed_sigma_floor_m, g.sigma_m);
    if (g.quality == 5) return untrusted_inflation * std::max(o.float_sigma_m, g.sigma_m);
    return untrusted_inflation * std::max(o.single_sigma_m, g.sigma_m);
  };

  // Initial guess: yaw from the dual antenna where present, else dead reckoning; position by
  // dead reckoning re-anchored on every fixed-quality fix.
  {
    double yaw = 0.0;
    for (long h : hdg_of)
      if (h >= 0) {
        yaw = log.heading[static_cast<std::size_t>(h)].yaw_rad;
        break;
      }
    Point2 p = log.gnss.front().p;
    for (std::size_t k = 0; k < n; ++k) {
      if (k > 0) {
        const double dl = log.odom[k].left_m - log.odom[k - 1].left_m;
        const double dr = log.odom[k].right_m - log.odom[k - 1].right_m;
        const double d = 0.5 * (dl + dr), phi = (dr - dl) / o.track_m;
        p = p + d * Point2{std::cos(yaw + 0.5 * phi), std::sin(yaw + 0.5 * phi)};
        yaw += phi;
      }
      if (hdg_of[k] >= 0) {
        const double z = log.heading[static_cast<std::size_t>(hdg_of[k])].yaw_rad;
        yaw += wrap_angle_rad(z - yaw);
      }
      if (fix_of[k] >= 0 && log.gnss[static_cast<std::size_t>(fix_of[k])].quality == 4) {
        const Point2 z = log.gnss[static_cast<std::size_t>(fix_of[k])].p;
        p = z - o.master_x_m * Point2{std::cos(yaw), std::sin(yaw)};
      }
      x[3 * k] = p.x;
      x[3 * k + 1] = p.y;
      x[3 * k + 2] = yaw;
    }
  }

  Cholmod chol;
  SmootherResult result;
  for (int it = 0; it < o.iterations; ++it) {
    Normal ne(x.size(), &chol.c);
    double cost = 0.0;
    const double gate = it >= 3 ? o.outlier_gate : 0.0;
    const double s_d = x[static_cast<std::size_t>(sd)], s_r = x[static_cast<std::size_t>(sr)];
    for (std::size_t k = 0; k + 1 < n; ++k) {
      const int i = static_cast<int>(3 * k), j = i + 3;
      const double dl = log.odom[k + 1].left_m - log.odom[k].left_m;
      const double dr = log.odom[k + 1].right_m - log.odom[k].right_m;
      const double d = 0.5 * (dl + dr), phi = (dr - dl) / o.track_m;
      const double th = x[static_cast<std::size_t>(i + 2)];
      const double a = th + 0.5 * s_r * phi, ca = std::cos(a), sa = std::sin(a);
      // Per-step odometry noise once the two scales are estimated: ~1 % of the distance and of
      // the turn (what the executor's online calibration leaves on the simulated sites:
      // 0.4-0.6 % and 0.8-1.2 %). At 3 % the smoother let the fixes around a float episode or
      // a heading loss pull the trajectory and lost to the EKF (0.068 against 0.061 m RMSE).
      const double sig_p = 0.002 + 0.01 * std::abs(d), sig_t = 0.0005 + 0.01 * std::abs(phi) + 0.003 * std::abs(d);
      Row rx;
      rx.r = x[static_cast<std::size_t>(j)] - x[static_cast<std::size_t>(i)] - s_d * d * ca;
      rx.sigma = sig_p;
      rx.add(j, 1.0);
      rx.add(i, -1.0);
      rx.add(i + 2, s_d * d * sa);
      rx.add(sd, -d * ca);
      rx.add(sr, s_d * d * sa * 0.5 * phi);
      cost += ne.add(rx, o.robust_c);
      Row ry;
      ry.r = x[static_cast<std::size_t>(j + 1)] - x[static_cast<std::size_t>(i + 1)] - s_d * d * sa;
      ry.sigma = sig_p;
      ry.add(j + 1, 1.0);
      ry.add(i + 1, -1.0);
      ry.add(i + 2, -s_d * d * ca);
      ry.add(sd, -d * sa);
      ry.add(sr, -s_d * d * ca * 0.5 * phi);
      cost += ne.add(ry, o.robust_c);
      Row rt;
      rt.r = x[static_cast<std::size_t>(j + 2)] - th - s_r * phi;
      rt.sigma = sig_t;
      rt.add(j + 2, 1.0);
      rt.add(i + 2, -1.0);
      rt.add(sr, -phi);
      cost += ne.add(rt, o.robust_c);
    }
    for (std::size_t k = 0; k < n; ++k) {
      const int i = static_cast<int>(3 * k);
      const double th = x[static_cast<std::size_t>(i + 2)];
      if (fix_of[k] >= 0) {
        const GnssObs& g = log.gnss[static_cast<std::size_t>(fix_of[k])];
        const double sig = fix_sigma(g);
        Row gx;
        gx.r = x[static_cast<std::size_t>(i)] + o.master_x_m * std::cos(th) - g.p.x;
        gx.sigma = sig;
        gx.robust = true;
        gx.add(i, 1.0);
        gx.add(i + 2, -o.master_x_m * std::sin(th));
        cost += ne.add(gx, o.robust_c, gate);
        Row gy;
        gy.r = x[static_cast<std::size_t>(i + 1)] + o.master_x_m * std::sin(th) - g.p.y;
        gy.sigma = sig;
        gy.robust = true;
        gy.add(i + 1, 1.0);
        gy.add(i + 2, o.master_x_m * std::cos(th));
        cost += ne.add(gy, o.robust_c, gate);
      }
      if (hdg_of[k] >= 0) {
        const HeadingObs& h = log.heading[static_cast<std::size_t>(hdg_of[k])];
        Row hr;
        hr.r = wrap_angle_rad(th - h.yaw_rad);
        hr.sigma = std::max(h.sigma_rad, 0.3 * M_PI / 180.0);
        hr.robust = true;
        hr.add(i + 2, 1.0);
        cost += ne.add(hr, o.robust_c, gate);
      }
    }
    for (int v : {sd, sr}) {  // weak priors: calibration within ~10 %
      Row p;
      p.r = x[static_cast<std::size_t>(v)] - 1.0;
      p.sigma = 0.1;
      p.add(v, 1.0);
      cost += ne.add(p, o.robust_c);
    }
    const std::vector<double> dx = ne.solve();
    double step = 0.0;
    for (std::size_t k = 0; k < x.size(); ++k) {
      x[k] += dx[k];
      step = std::max(step, std::abs(dx[k]));
    }
    result.iterations = it + 1;
    result.final_cost = cost;
    if (step < 1e-5 && it >= 4) break;
  }
  result.distance_scale = x[static_cast<std::size_t>(sd)];
  result.rotation_scale = x[static_cast<std::size_t>(sr)];
  result.trajectory.reserve(n);
  for (std::size_t k = 0; k < n; ++k)
    result.trajectory.push_back({log.odom[k].t_s, {x[3 * k], x[3 * k + 1], wrap_angle_rad(x[3 * k + 2])},
                                 log.odom[k].tool_on});
  return result;
}

}  // namespace swath::eval
