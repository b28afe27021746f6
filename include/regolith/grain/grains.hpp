// The grain store (docs/design.md, "Data"): structure of arrays for the DEM state of
// Bajpai et al. 2024 eqs. (1)-(2): position, velocity, angular velocity, radius,
// mass, moment of inertia, temperature, material, plus the force and torque the
// integrators carry between half steps. Spheres: I = (2/5) m R^2.
//
// Columns have spare capacity so that insertion is amortised O(1). A frozen grain (the
// rough base of a chute, a fixed obstacle) has zero inverse mass and inertia: contacts see
// it as infinitely heavy and the integrators leave it where it is. Each grain keeps a
// persistent id across sorting and removal (0, 1, 2, ... in insertion order, never
// reused), with an id -> index map kept through every permutation: find(id) is O(1).
#pragma once

#include <cstdint>
#include <numbers>
#include <span>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/grain/material.hpp"

namespace regolith::grain {

/// One grain to insert.
struct GrainInit {
  Vec3 position = Vec3::Zero();          ///< m
  Vec3 velocity = Vec3::Zero();          ///< m/s
  double radius = 0.5e-3;                ///< m
  Vec3 angular_velocity = Vec3::Zero();  ///< rad/s
  double temperature = 200.0;            ///< K (mean lunar soil temperature, reference II H)
  int material = 0;                      ///< index into the simulation's materials
  bool frozen = false;                   ///< fixed in space, infinite mass for contacts
  /// false: the grain never rotates (infinite moment of inertia; contacts still exert their
  /// friction on it, which then only slows its translation). The reference's grains do not
  /// rotate (Bajpai et al. 2024 section II I, assumption 4).
  bool rotates = true;
};

struct CheckpointAccess;  // grain/checkpoint.hpp

class Grains {
 public:
  Grains() = default;

  [[nodiscard]] Index size() const noexcept { return n_; }
  [[nodiscard]] bool empty() const noexcept { return n_ == 0; }

  void reserve(Index n) {
    require_count("grains to reserve", n, 0, Index{1} << 36);  // before Eigen turns it into bad_alloc
    if (n <= capacity()) return;
    auto grow3 = [&](Array3X& a) { a.conservativeResize(3, n); };
    grow3(x_), grow3(v_), grow3(w_), grow3(f_), grow3(t_);
    radius_.reserve(n), mass_.reserve(n), inv_mass_.reserve(n), inv_inertia_.reserve(n);
    temperature_.reserve(n), material_.reserve(n), id_.reserve(n);
  }

  /// Appends a grain of the given material density [kg/m^3]; returns its index.
  Index add(const GrainInit& g, double density) {
    require_positive("grain radius [m]", g.radius);
    require_positive("grain density [kg/m^3]", density);
    require_positive("grain temperature [K]", g.temperature);
    require(g.material >= 0, "grain material index must be >= 0");
    require_finite_components("grain position [m]", g.position);
    require_finite_components("grain velocity [m/s]", g.velocity);
    require_finite_components("grain angular velocity [rad/s]", g.angular_velocity);
    if (n_ == capacity()) reserve(n_ < 16 ? 16 : 2 * n_);
    const Index i = n_++;
    x_.col(i) = g.position.array();
    v_.col(i) = g.frozen ? Eigen::Array3d::Zero().eval() : g.velocity.array().eval();
    w_.col(i) = g.frozen || !g.rotates ? Eigen::Array3d::Zero().eval() : g.angular_velocity.array().eval();
    f_.col(i).setZero();
    t_.col(i).setZero();
    const double m = density * 4.0 / 3.0 * std::numbers::pi * g.radius * g.radius * g.radius;
    radius_.push_back(g.radius);
    mass_.push_back(m);
    inv_mass_.push_back(g.frozen ? 0.0 : 1.0 / m);
    inv_inertia_.push_back(g.frozen || !g.rotates ? 0.0 : 1.0 / (0.4 * m * g.radius * g.radius));
    temperature_.push_back(g.temperature);
    material_.push_back(g.material);
    index_of_id_.push_back(i);
    id_.push_back(next_id_++);
    return i;
  }

  // Named columns (Cabana-style slices): positions().col(i) is grain i.
  [[nodiscard]] auto positions() noexcept { return x_.leftCols(n_); }
  [[nodiscard]] auto positions() const noexcept { return x_.leftCols(n_); }
  [[nodiscard]] auto velocities() noexcept { return v_.leftCols(n_); }
  [[nodiscard]] auto velocities() const noexcept { return v_.leftCols(n_); }
  [[nodiscard]] auto angular_velocities() noexcept { return w_.leftCols(n_); }
  [[nodiscard]] auto angular_velocities() const noexcept { return w_.leftCols(n_); }
  [[nodiscard]] auto forces() noexcept { return f_.leftCols(n_); }
  [[nodiscard]] auto forces() const noexcept { return f_.leftCols(n_); }
  [[nodiscard]] auto torques() noexcept { return t_.leftCols(n_); }
  [[nodiscard]] auto torques() const noexcept { return t_.leftCols(n_); }

  [[nodiscard]] Vec3 position(Index i) const { return x_.col(i).matrix(); }
  [[nodiscard]] Vec3 velocity(Index i) const { return v_.col(i).matrix(); }
  [[nodiscard]] Vec3 angular_velocity(Index i) const { return w_.col(i).matrix(); }
  [[nodiscard]] double radius(Index i) const { return radius_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double mass(Index i) const { return mass_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double inverse_mass(Index i) const { return inv_mass_[static_cast<std::size_t>(i)]; }
  /// Moment of inertia (2/5) m R^2 [kg m^2].
  [[nodiscard]] double inertia(Index i) const { return 0.4 * mass(i) * radius(i) * radius(i); }
  [[nodiscard]] double inverse_inertia(Index i) const { return inv_inertia_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] bool frozen(Index i) const { return inverse_mass(i) == 0.0; }
  /// Whether torques turn the grain (GrainInit::rotates; frozen grains do not).
  [[nodiscard]] bool rotates(Index i) const { return inv_inertia_[static_cast<std::size_t>(i)] != 0.0; }
  [[nodiscard]] int material(Index i) const { return material_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] std::uint64_t id(Index i) const { return id_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double& temperature(Index i) { return temperature_[static_cast<std::size_t>(i)]; }
  [[nodiscard]] double temperature(Index i) const { return temperature_[static_cast<std::size_t>(i)]; }

  void set_position(Index i, const Vec3& x) { x_.col(i) = x.array(); }
  void set_velocity(Index i, const Vec3& v) {
    if (!frozen(i)) v_.col(i) = v.array();
  }
  void set_angular_velocity(Index i, const Vec3& w) {
    if (!frozen(i) && rotates(i)) w_.col(i) = w.array();
  }

  /// Index of the grain with persistent id, or -1 (removed or never inserted); O(1).
  [[nodiscard]] Index find(std::uint64_t id) const noexcept {
    return id < index_of_id_.size() ? index_of_id_[static_cast<std::size_t>(id)] : -1;
  }

  // Raw columns for the hot loops.
  [[nodiscard]] double* x_data() noexcept { return x_.data(); }
  [[nodiscard]] const double* x_data() const noexcept { return x_.data(); }
  [[nodiscard]] double* v_data() noexcept { return v_.data(); }
  [[nodiscard]] const double* v_data() const noexcept { return v_.data(); }
  [[nodiscard]] double* w_data() noexcept { return w_.data(); }
  [[nodiscard]] const double* w_data() const noexcept { return w_.data(); }
  [[nodiscard]] double* f_data() noexcept { return f_.data(); }
  [[nodiscard]] const double* f_data() const noexcept { return f_.data(); }
  [[nodiscard]] double* t_data() noexcept { return t_.data(); }
  [[nodiscard]] const double* t_data() const noexcept { return t_.data(); }
  [[nodiscard]] const double* radius_data() const noexcept { return radius_.data(); }
  [[nodiscard]] const double* mass_data() const noexcept { return mass_.data(); }
  [[nodiscard]] const double* inv_mass_data() const noexcept { return inv_mass_.data(); }
  [[nodiscard]] const double* inv_inertia_data() const noexcept { return inv_inertia_.data(); }
  [[nodiscard]] const int* material_data() const noexcept { return material_.data(); }
  [[nodiscard]] double* temperature_data() noexcept { return temperature_.data(); }

  /// Reorders (and drops) grains: new grain k is old grain new_to_old[k]. Used for the
  /// cell sort and for removal; every column moves together.
  void permute(std::span<const Index> new_to_old) {
    const Index m = static_cast<Index>(new_to_old.size());
    Array3X x(3, m), v(3, m), w(3, m), f(3, m), t(3, m);
    std::vector<double> r(m), ms(m), im(m), ii(m), T(m);
    std::vector<int> mat(m);
    std::vector<std::uint64_t> id(m);
    for (Index k = 0; k < n_; ++k) index_of_id_[static_cast<std::size_t>(id_[static_cast<std::size_t>(k)])] = -1;
    for (Index k = 0; k < m; ++k) {
      const Index o = new_to_old[static_cast<std::size_t>(k)];
      const auto ks = static_cast<std::size_t>(k), os = static_cast<std::size_t>(o);
      x.col(k) = x_.col(o), v.col(k) = v_.col(o), w.col(k) = w_.col(o), f.col(k) = f_.col(o), t.col(k) = t_.col(o);
      r[ks] = radius_[os], ms[ks] = mass_[os], im[ks] = inv_mass_[os], ii[ks] = inv_inertia_[os];
      T[ks] = temperature_[os], mat[ks] = material_[os], id[ks] = id_[os];
      index_of_id_[static_cast<std::size_t>(id_[os])] = k;
    }
    x_.swap(x), v_.swap(v), w_.swap(w), f_.swap(f), t_.swap(t);
    radius_.swap(r), mass_.swap(ms), inv_mass_.swap(im), inv_inertia_.swap(ii);
    temperature_.swap(T), material_.swap(mat), id_.swap(id);
    n_ = m;
  }

  /// Bytes of state per grain (for the performance notes).
  static constexpr std::size_t bytes_per_grain() noexcept {
    return 5 * 3 * sizeof(double) + 5 * sizeof(double) + sizeof(int) + sizeof(std::uint64_t) + sizeof(Index);
  }

 private:
  friend struct CheckpointAccess;
  [[nodiscard]] Index capacity() const noexcept { return x_.cols(); }

  Index n_ = 0;
  std::uint64_t next_id_ = 0;
  Array3X x_, v_, w_, f_, t_;
  std::vector<double> radius_, mass_, inv_mass_, inv_inertia_, temperature_;
  std::vector<int> material_;
  std::vector<std::uint64_t> id_;
  std::vector<Index> index_of_id_;  // by id: current index, -1 once removed
};

}  // namespace regolith::grain
