// Macroscopic fields from DSMC molecules (Bajpai et al. 2024, section II A: "the
// temporal and/or ensemble average of the data is used to derive macroscopic properties";
// Bird 1994, sections 1.4-1.5, 11.1).
//
// Per cell: n = N F_N / V, rho, mass-averaged velocity U, translational temperature per
// axis T_k = (sum m c_k^2 - (sum m c_k)^2 / sum m) / (N k) and T_tr = mean of the three,
// T_rot = 2 E_rot / (k sum zeta_rot), T_vib the temperature whose harmonic-oscillator energy
// of the cell's modes equals E_vib, the overall T = (3 T_tr + zeta_r T_rot + zeta_v T_vib) /
// (3 + zeta_r + zeta_v) with zeta_v = 2 E_vib / (N k T_vib) (Bird 1.31, 5.45), pressure
// p = n k T_tr, dynamic pressure rho |U|^2 / 2, collisions per volume per time and the
// collision frequency per molecule 2 N_coll / (N dt), and the transport moments (Bird 1994,
// eqs. 1.36-1.38 with the peculiar velocity c = v - U): the shear stresses p_xy, p_xz, p_yz =
// sum m c_i c_j / V and the heat-flux vector q = sum (1/2 m c^2 + e_int) c / V, e_int the
// rotational plus vibrational energy. Both are summed in the lab frame and shifted by U
// afterwards: with T_ij = sum m v_i v_j, Q = sum (1/2 m v^2 + e_int) v, E = sum (1/2 m v^2 +
// e_int) and M = sum m, P = M U,
//   sum m c_i c_j = T_ij - M U_i U_j,   q_i V = Q_i - U_i E - U_j T_ij + M U_i |U|^2.
// Time averages shift by the window's mean U, so they include the velocity fluctuations
// (the Reynolds stress), as the momentum and energy balances of a steady flow require.
// The engine samples after the collisions of a step, where the collisions have just relaxed
// p_xy and q and the next free flight has not yet rebuilt them: against the flux that crosses
// a plane during the step they are low by dt / (2 mu/p) and dt / (3 mu/p) (6 % and 4 % at
// dt = 0.2 / nu); the time-centred values are p_xy - (dt/2) p du_y/dx and
// q_x - (dt/2)(5/2)(k_B/m) p dT/dx (docs/gas-boundaries.md, transport verification).
// Time averages use the ratio of summed moments over the window; the standard error of
// each field comes from batch means (batches of `batch_steps`, long enough that batches are
// nearly independent).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <span>
#include <vector>

#include <boost/math/tools/roots.hpp>

#include "regolith/core/constants.hpp"
#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/statistics.hpp"
#include "regolith/gas/particles.hpp"
#include "regolith/gas/species.hpp"

namespace regolith::gas {

/// Raw moments of one cell, summed over molecules (and over steps when averaging).
struct CellMoments {
  double count = 0, mass = 0;
  double momentum[3] = {0, 0, 0};
  double mv2[3] = {0, 0, 0};
  double e_rot = 0, zeta_rot = 0, e_vib = 0;
  double collisions = 0;
  double mv_cross[3] = {0, 0, 0};     // sum m v_x v_y, m v_x v_z, m v_y v_z
  double energy_flux[3] = {0, 0, 0};  // sum (1/2 m v^2 + e_int) v_i
  std::vector<double> species_count;  // per species (for T_vib of a mixture)

  void add(const CellMoments& o) {
    count += o.count;
    mass += o.mass;
    for (int d = 0; d < 3; ++d) {
      momentum[d] += o.momentum[d];
      mv2[d] += o.mv2[d];
    }
    e_rot += o.e_rot;
    zeta_rot += o.zeta_rot;
    e_vib += o.e_vib;
    collisions += o.collisions;
    for (int d = 0; d < 3; ++d) {
      mv_cross[d] += o.mv_cross[d];
      energy_flux[d] += o.energy_flux[d];
    }
    if (species_count.size() < o.species_count.size()) species_count.resize(o.species_count.size(), 0.0);
    for (std::size_t s = 0; s < o.species_count.size(); ++s) species_count[s] += o.species_count[s];
  }
};

/// The fields of one cell.
struct CellFields {
  double number_density = 0, mass_density = 0;
  Vec3 velocity = Vec3::Zero();
  double t_tr = 0;
  Vec3 t_axis = Vec3::Zero();
  double t_rot = 0, t_vib = 0, temperature = 0;
  double pressure = 0, dynamic_pressure = 0;
  double collision_rate = 0;         ///< collisions per volume per time [1/(m^3 s)]
  double collision_frequency = 0;    ///< collisions per molecule per time [1/s]
  Vec3 shear_stress = Vec3::Zero();  ///< p_xy, p_xz, p_yz = sum m c_i c_j / V [Pa]
  Vec3 heat_flux = Vec3::Zero();     ///< q = sum (1/2 m c^2 + e_int) c / V [W/m^2]

  static constexpr int field_count = 22;
  /// The fields as one list (order of names()).
  [[nodiscard]] std::array<double, field_count> values() const noexcept {
    return {number_density,  mass_density,
            velocity[0],     velocity[1],
            velocity[2],     t_tr,
            t_axis[0],       t_axis[1],
            t_axis[2],       t_rot,
            t_vib,           temperature,
            pressure,        dynamic_pressure,
            collision_rate,  collision_frequency,
            shear_stress[0], shear_stress[1],
            shear_stress[2], heat_flux[0],
            heat_flux[1],    heat_flux[2]};
  }
  static CellFields from_values(const std::array<double, field_count>& v) noexcept {
    CellFields f;
    f.number_density = v[0];
    f.mass_density = v[1];
    f.velocity = Vec3(v[2], v[3], v[4]);
    f.t_tr = v[5];
    f.t_axis = Vec3(v[6], v[7], v[8]);
    f.t_rot = v[9];
    f.t_vib = v[10];
    f.temperature = v[11];
    f.pressure = v[12];
    f.dynamic_pressure = v[13];
    f.collision_rate = v[14];
    f.collision_frequency = v[15];
    f.shear_stress = Vec3(v[16], v[17], v[18]);
    f.heat_flux = Vec3(v[19], v[20], v[21]);
    return f;
  }
  static constexpr std::array<const char*, field_count> names() noexcept {
    return {"number_density",
            "mass_density",
            "u",
            "v",
            "w",
            "t_tr",
            "t_x",
            "t_y",
            "t_z",
            "t_rot",
            "t_vib",
            "temperature",
            "pressure",
            "dynamic_pressure",
            "collision_rate",
            "collision_frequency",
            "p_xy",
            "p_xz",
            "p_yz",
            "q_x",
            "q_y",
            "q_z"};
  }
};

/// Species data the fields need (mass, rotational dof, vibrational quanta).
class FieldModel {
 public:
  explicit FieldModel(std::span<const Species> species, bool vibration = true) {
    for (const auto& s : species) {
      mass_.push_back(s.mass);
      zeta_rot_.push_back(s.rotational_dof);
      std::vector<double> q;
      if (vibration)
        for (const double t : s.vib_temperatures) q.push_back(t);
      theta_.push_back(std::move(q));
    }
  }
  [[nodiscard]] std::size_t species_count() const noexcept { return mass_.size(); }
  [[nodiscard]] double mass(int s) const noexcept { return mass_[static_cast<std::size_t>(s)]; }
  [[nodiscard]] int zeta_rot(int s) const noexcept { return zeta_rot_[static_cast<std::size_t>(s)]; }

  /// Moments of molecules [begin, end) of a store (one step, instantaneous).
  [[nodiscard]] CellMoments moments(const ParticleStore& st, Index begin, Index end) const {
    CellMoments m;
    m.species_count.assign(species_count(), 0.0);
    for (Index i = begin; i < end; ++i) {
      const int s = st.species(i);
      const double ms = mass_[static_cast<std::size_t>(s)];
      const double* v = st.velocity(i);
      m.count += 1;
      m.mass += ms;
      for (int d = 0; d < 3; ++d) {
        m.momentum[d] += ms * v[d];
        m.mv2[d] += ms * v[d] * v[d];
      }
      m.mv_cross[0] += ms * v[0] * v[1];
      m.mv_cross[1] += ms * v[0] * v[2];
      m.mv_cross[2] += ms * v[1] * v[2];
      m.species_count[static_cast<std::size_t>(s)] += 1;
      double e_int = 0;
      if (st.has_rotation()) {
        e_int += st.rotational_energy_of(i);
        m.e_rot += st.rotational_energy_of(i);
        m.zeta_rot += zeta_rot_[static_cast<std::size_t>(s)];
      }
      if (const std::uint16_t* lv = st.vibrational_levels(i)) {
        const auto& th = theta_[static_cast<std::size_t>(s)];
        double e_vib = 0;
        for (std::size_t k = 0; k < th.size(); ++k) e_vib += lv[k] * constants::boltzmann * th[k];
        m.e_vib += e_vib;
        e_int += e_vib;
      }
      const double e = 0.5 * ms * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) + e_int;
      for (int d = 0; d < 3; ++d) m.energy_flux[d] += e * v[d];
    }
    return m;
  }

  /// Fields of moments summed over `steps` steps, cell volume [m^3], weight F_N, step [s].
  [[nodiscard]] CellFields fields(const CellMoments& m, double volume, double weight, double steps,
                                  double time_step) const {
    CellFields f;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    const double k = constants::boltzmann;
    f.number_density = m.count * weight / (volume * steps);
    f.mass_density = m.mass * weight / (volume * steps);
    f.collision_rate = m.collisions * weight / (volume * steps * time_step);
    if (m.count == 0) {
      f.velocity.setConstant(nan);
      f.t_tr = f.t_rot = f.t_vib = f.temperature = f.pressure = f.dynamic_pressure = f.collision_frequency = nan;
      f.t_axis.setConstant(nan);
      f.shear_stress.setConstant(nan);
      f.heat_flux.setConstant(nan);
      return f;
    }
    for (int d = 0; d < 3; ++d) {
      f.velocity[d] = m.momentum[d] / m.mass;
      // A sum of squares of peculiar velocities: a negative value is round-off of the
      // difference (one-molecule cells give -1e-13 K), so it is 0.
      f.t_axis[d] = std::max(0.0, (m.mv2[d] - m.momentum[d] * m.momentum[d] / m.mass) / (m.count * k));
    }
    {
      const Vec3& u = f.velocity;
      // T_ij of the lab frame; the peculiar sums follow by the shifts in the header comment.
      const double t_ij[3][3] = {{m.mv2[0], m.mv_cross[0], m.mv_cross[1]},
                                 {m.mv_cross[0], m.mv2[1], m.mv_cross[2]},
                                 {m.mv_cross[1], m.mv_cross[2], m.mv2[2]}};
      const double energy = 0.5 * (m.mv2[0] + m.mv2[1] + m.mv2[2]) + m.e_rot + m.e_vib;
      const double to_density = weight / (volume * steps);
      f.shear_stress = Vec3(t_ij[0][1] - m.mass * u[0] * u[1], t_ij[0][2] - m.mass * u[0] * u[2],
                            t_ij[1][2] - m.mass * u[1] * u[2]) *
                       to_density;
      for (int i = 0; i < 3; ++i) {
        double q = m.energy_flux[i] - u[i] * energy + m.mass * u[i] * u.squaredNorm();
        for (int j = 0; j < 3; ++j) q -= u[j] * t_ij[i][j];
        f.heat_flux[i] = q * to_density;
      }
    }
    f.t_tr = f.t_axis.mean();
    f.collision_frequency = 2.0 * m.collisions / (m.count * time_step);
    f.pressure = f.number_density * k * f.t_tr;
    f.dynamic_pressure = 0.5 * f.mass_density * f.velocity.squaredNorm();
    f.t_rot = m.zeta_rot > 0 ? 2.0 * m.e_rot / (k * m.zeta_rot) : nan;
    const double zeta_r = m.zeta_rot / m.count;
    f.t_vib = vibrational_temperature(m);
    const double zeta_v = std::isfinite(f.t_vib) && f.t_vib > 0 ? 2.0 * m.e_vib / (m.count * k * f.t_vib) : 0.0;
    double num = 3.0 * f.t_tr, den = 3.0;
    if (zeta_r > 0) num += zeta_r * f.t_rot, den += zeta_r;
    if (zeta_v > 0) num += zeta_v * f.t_vib, den += zeta_v;
    f.temperature = num / den;
    return f;
  }

  /// Temperature [K] at which the cell's harmonic modes hold E_vib (NaN without modes).
  [[nodiscard]] double vibrational_temperature(const CellMoments& m) const {
    std::vector<std::pair<double, double>> modes;  // (theta, molecules)
    for (std::size_t s = 0; s < theta_.size() && s < m.species_count.size(); ++s)
      for (const double th : theta_[s])
        if (m.species_count[s] > 0) modes.emplace_back(th, m.species_count[s]);
    if (modes.empty()) return std::numeric_limits<double>::quiet_NaN();
    if (m.e_vib <= 0) return 0.0;
    const double target = m.e_vib / constants::boltzmann;
    // E(T)/k = sum N theta / (exp(theta/T) - 1), increasing in T: solve in log T.
    auto residual = [&](double log_t) {
      const double t = std::exp(log_t);
      double e = 0;
      for (const auto& [th, nmol] : modes) e += nmol * th / std::expm1(th / t);
      return e / target - 1.0;
    };
    std::uintmax_t iters = 200;
    const auto r = boost::math::tools::toms748_solve(residual, std::log(1e-3), std::log(1e7),
                                                     boost::math::tools::eps_tolerance<double>(40), iters);
    return std::exp(0.5 * (r.first + r.second));
  }

 private:
  std::vector<double> mass_;
  std::vector<int> zeta_rot_;
  std::vector<std::vector<double>> theta_;
};

struct CheckpointAccess;  // checkpoint.hpp: saves and restores the accumulators

/// The time a sampling window covers, from the dt of each of its steps. While every step had
/// the same dt the window's time is steps x dt (bitwise what a constant-dt run always gave);
/// once a step of another dt arrives (set_time_step) it keeps the sum of the steps' dt.
struct SampledTime {
  double dt = 0.0;     ///< the dt of every step while !mixed [s]
  double sum = 0.0;    ///< the sum of the steps' dt once mixed [s]
  bool mixed = false;  ///< the window holds steps of different dt

  /// Adds a step of time_step [s] to a window that held steps_before steps.
  void add(double time_step, long long steps_before) noexcept {
    if (steps_before == 0) {
      *this = SampledTime{time_step};
    } else if (mixed) {
      sum += time_step;
    } else if (time_step != dt) {
      sum = static_cast<double>(steps_before) * dt + time_step;
      mixed = true;
    }
  }
  /// Appends window b (steps_b steps) to this one (steps steps).
  void append(const SampledTime& b, long long steps, long long steps_b) noexcept {
    if (steps_b == 0) return;
    if (steps == 0) {
      *this = b;
    } else if (mixed || b.mixed || b.dt != dt) {
      sum = total(steps) + b.total(steps_b);
      mixed = true;
    }
  }
  /// The window's time [s] and its mean step [s] for a window of `steps` steps.
  [[nodiscard]] double total(long long steps) const noexcept { return mixed ? sum : static_cast<double>(steps) * dt; }
  [[nodiscard]] double mean_step(long long steps) const noexcept {
    return mixed ? sum / static_cast<double>(steps) : dt;
  }
};

/// Time-averaged fields over a window with batch-means standard errors.
class Sampler {
  friend struct CheckpointAccess;

 public:
  Sampler(FieldModel model, std::vector<double> volumes, double weight, double time_step, int batch_steps = 50)
      : model_(std::move(model)),
        volumes_(std::move(volumes)),
        weight_(weight),
        dt_(time_step),
        batch_steps_(batch_steps) {
    require_in_range("batch_steps", batch_steps, 1, 1e9);
    const auto n = volumes_.size();
    total_.assign(n, CellMoments{});
    batch_.assign(n, CellMoments{});
    stats_ = BatchMeans(n * CellFields::field_count);
  }

  /// One step of time_step [s]: the store sorted by cell (index) and the collisions of each
  /// cell this step. Rates (collisions per time) divide by the sampled time, the sum of the
  /// steps' dt, so a run that changes its step keeps them right.
  void accumulate(const ParticleStore& store, const CellIndex& index, const std::uint32_t* collisions,
                  double time_step) {
    batch_time_.add(time_step, steps_in_batch_);
    const auto n = static_cast<long long>(volumes_.size());
#ifdef _OPENMP
#pragma omp parallel for schedule(dynamic, 256) if (store.size() > parallel_threshold)
#endif
    for (long long cl = 0; cl < n; ++cl) {
      const auto c = static_cast<std::size_t>(cl);
      CellMoments m = model_.moments(store, index.start[c], index.start[c + 1]);
      m.collisions = collisions ? collisions[c] : 0.0;
      batch_[c].add(m);
    }
    ++steps_in_batch_;
    if (steps_in_batch_ == batch_steps_) close_batch();
  }

  [[nodiscard]] std::size_t cell_count() const noexcept { return volumes_.size(); }
  [[nodiscard]] long long steps() const noexcept { return steps_total_ + steps_in_batch_; }
  [[nodiscard]] long long completed_batches() const noexcept { return batches_done_; }
  /// Time-averaged fields of a cell over all completed batches.
  [[nodiscard]] CellFields mean(std::size_t c) const {
    require(steps_total_ > 0, "no completed sampling batch yet");
    return model_.fields(total_[c], volumes_[c], weight_, static_cast<double>(steps_total_),
                         total_time_.mean_step(steps_total_));
  }
  /// Standard error of each field of a cell from the scatter of batch means (NaN with < 2 batches).
  [[nodiscard]] CellFields standard_error(std::size_t c) const {
    std::array<double, CellFields::field_count> e{};
    for (std::size_t k = 0; k < e.size(); ++k) e[k] = stats_.standard_error(c * CellFields::field_count + k);
    return CellFields::from_values(e);
  }
  void reset() { *this = Sampler(model_, volumes_, weight_, dt_, batch_steps_); }
  /// The time the completed batches cover [s] (the sum of their steps' dt).
  [[nodiscard]] double sampled_time() const noexcept { return total_time_.total(steps_total_); }

 private:
  void close_batch() {
    const auto n = volumes_.size();
    const double batch_dt = batch_time_.mean_step(steps_in_batch_);
    for (std::size_t c = 0; c < n; ++c) {
      if (batch_[c].count > 0) {
        const auto v = model_.fields(batch_[c], volumes_[c], weight_, batch_steps_, batch_dt).values();
        stats_.add(c * CellFields::field_count, v);
      }
      total_[c].add(batch_[c]);
      batch_[c] = CellMoments{};
    }
    total_time_.append(batch_time_, steps_total_, steps_in_batch_);
    steps_total_ += steps_in_batch_;
    steps_in_batch_ = 0;
    ++batches_done_;
  }
  FieldModel model_;
  std::vector<double> volumes_;
  double weight_, dt_;  // dt_: the step given at construction (the clocks below start at it)
  int batch_steps_;
  // Sampled time of the completed batches and of the open batch. A checkpoint that does not
  // carry them restores a constant-dt window exactly (both start at the constructor's dt).
  SampledTime total_time_{dt_}, batch_time_{dt_};
  std::vector<CellMoments> total_, batch_;
  BatchMeans stats_;  // field k of cell c is quantity c * field_count + k
  int steps_in_batch_ = 0;
  long long steps_total_ = 0, batches_done_ = 0;
};

}  // namespace regolith::gas
