// Turning an erosion flux over the ground into grains.
//
// Bajpai et al. 2024 section III C: "based on the erosion rate, granular particles
// are introduced into the domain at zero speed and a temperature of 200 K". The ground of
// an axisymmetric plume is a set of rings (annular surface elements) on a plane normal to
// the axis. Each ring accumulates the mass its flux lifts (m' A dt, real kg); whenever the
// ring holds the mass of the next simulated grain (W real grains of mass rho_p pi d^3 / 6,
// W the parcel weight) it releases that grain at rest, resting on the ground at a uniform
// random point of the ring (area-uniform radius, uniform azimuth) and keeps the remainder.
// So eroded mass = released mass + mass still held, per ring and in total, to round-off,
// and no mass is lost between steps of any length.
// Sizes: one diameter (the reference's monodisperse 0.1-5 mm cases) or any sampler of
// diameters, e.g. the Carrier distribution of the ejecta layer drawn BY NUMBER (each
// release draws the next grain's diameter, so the released mass follows number pdf x
// grain mass = the soil's mass distribution); the diameter of a ring's next grain is drawn
// when the previous one leaves. Random numbers are keyed by (seed, ring, release count):
// the same grains whatever the thread count or the step length.
#pragma once

#include <cmath>
#include <concepts>
#include <cstdint>
#include <numbers>
#include <span>
#include <string>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/core/random.hpp"
#include "regolith/grain/grains.hpp"

namespace regolith::erosion {

/// A flat ground normal to the axis (x) of an axisymmetric plume, cut into rings.
struct GroundRings {
  double ground = 0.0;        ///< axial coordinate of the ground [m]
  double gas_side = -1.0;     ///< +1 or -1: the side of the ground (along x) where the gas is
  std::vector<double> edges;  ///< ring radii [m], increasing from >= 0

  void validate() const {
    require_finite("GroundRings::ground [m]", ground);
    if (gas_side != 1.0 && gas_side != -1.0)
      throw invalid_argument("GroundRings::gas_side = " + regolith::detail::format_value(gas_side) +
                             " must be +1 or -1");
    if (edges.size() < 2)
      throw invalid_argument("GroundRings::edges has " + std::to_string(edges.size()) +
                             " radii; at least 2 are needed (one ring)");
    require_non_negative("GroundRings::edges[0] [m]", edges[0]);
    for (std::size_t i = 1; i < edges.size(); ++i)
      if (!(edges[i] > edges[i - 1]))
        throw invalid_argument("GroundRings::edges[" + std::to_string(i) +
                               "] = " + regolith::detail::format_value(edges[i]) + " must exceed edges[" +
                               std::to_string(i - 1) + "] = " + regolith::detail::format_value(edges[i - 1]));
  }
  [[nodiscard]] std::size_t rings() const noexcept { return edges.size() - 1; }
  [[nodiscard]] double area(std::size_t i) const noexcept {
    return std::numbers::pi * (edges[i + 1] * edges[i + 1] - edges[i] * edges[i]);
  }
  /// `rings` rings of equal width out to `radius` [m].
  [[nodiscard]] static GroundRings uniform(double ground, double gas_side, double radius, std::size_t rings) {
    require_positive("radius [m]", radius);
    require_count("rings", static_cast<long long>(rings), 1, 1LL << 24);
    GroundRings g{ground, gas_side, std::vector<double>(rings + 1)};
    for (std::size_t i = 0; i <= rings; ++i) g.edges[i] = radius * static_cast<double>(i) / static_cast<double>(rings);
    return g;
  }
};

/// One diameter for every grain.
struct Monodisperse {
  double diameter = 1e-3;  ///< [m]
  [[nodiscard]] double operator()(Rng&) const noexcept { return diameter; }
};

/// A source of grain diameters [m] (drawn by number).
template <class S>
concept DiameterSampler = requires(const S s, Rng& rng) {
  { s(rng) } -> std::convertible_to<double>;
};

struct InjectorSettings {
  double grain_density = 2700.0;  ///< rho_p [kg/m^3] (Table III)
  double parcel_weight = 1.0;     ///< W: real grains per simulated grain
  double temperature = 200.0;     ///< of released grains [K]
  int material = 0;               ///< Dem material index of released grains
  bool rotation = true;           ///< false: released grains never rotate (the reference's assumption 4)
  std::uint64_t seed = 1;
  void validate() const {
    require_positive("InjectorSettings::grain_density [kg/m^3]", grain_density);
    require_positive("InjectorSettings::parcel_weight", parcel_weight);
    require_positive("InjectorSettings::temperature [K]", temperature);
    require_count("InjectorSettings::material", material, 0, 1 << 30);
  }
};

/// A released grain: its Dem initial state and where it came from.
struct ErodedGrain {
  grain::GrainInit init;  ///< at rest on the ground, settings' temperature and material
  double mass = 0.0;      ///< of one real grain [kg]
  std::uint32_t ring = 0;
};

template <DiameterSampler Sizes = Monodisperse>
class Injector {
 public:
  Injector(GroundRings rings, InjectorSettings settings = {}, Sizes sizes = {})
      : rings_(validated(std::move(rings))),
        settings_(validated(settings)),
        sizes_(std::move(sizes)),
        held_(rings_.rings(), 0.0),
        eroded_(rings_.rings(), 0.0),
        released_mass_(rings_.rings(), 0.0),
        next_diameter_(rings_.rings(), 0.0),
        released_(rings_.rings(), 0) {
    for (std::size_t i = 0; i < rings_.rings(); ++i) next_diameter_[i] = draw(i);
  }

  /// Erodes every ring for dt [s] at its mass flux [kg/(m^2 s)] (one per ring, >= 0) and
  /// returns the grains released, ring by ring in order.
  std::vector<ErodedGrain> erode(std::span<const double> mass_flux, double dt) {
    if (mass_flux.size() != rings_.rings())
      throw invalid_argument("Injector::erode: mass_flux.size() = " + std::to_string(mass_flux.size()) +
                             " must equal the ring count " + std::to_string(rings_.rings()));
    require_non_negative("dt [s]", dt);
    std::vector<ErodedGrain> out;
    for (std::size_t i = 0; i < rings_.rings(); ++i) {
      const double flux = mass_flux[i];
      if (!(flux >= 0.0) || !std::isfinite(flux))
        throw invalid_argument("Injector::erode: mass_flux[" + std::to_string(i) +
                               "] = " + regolith::detail::format_value(flux) + " [kg/(m^2 s)] must be finite and >= 0");
      const double m = flux * rings_.area(i) * dt;
      eroded_[i] += m;
      held_[i] += m;
      for (;;) {
        const double d = next_diameter_[i];
        const double parcel = settings_.parcel_weight * grain_mass(d);
        if (held_[i] < parcel) break;
        held_[i] -= parcel;
        released_mass_[i] += parcel;
        out.push_back(release(i, d));
        next_diameter_[i] = draw(i);
      }
    }
    return out;
  }

  [[nodiscard]] const GroundRings& rings() const noexcept { return rings_; }
  [[nodiscard]] const InjectorSettings& settings() const noexcept { return settings_; }
  /// Real mass lifted off each ring so far [kg] (the erosion profile: divide by area(i)).
  [[nodiscard]] std::span<const double> eroded_mass() const noexcept { return eroded_; }
  /// Real mass released as grains from each ring [kg].
  [[nodiscard]] std::span<const double> released_mass() const noexcept { return released_mass_; }
  /// Real mass eroded and not yet released, per ring [kg].
  [[nodiscard]] std::span<const double> held_mass() const noexcept { return held_; }
  /// Simulated grains released per ring.
  [[nodiscard]] std::span<const long long> released_grains() const noexcept { return released_; }
  [[nodiscard]] double total_eroded() const noexcept { return sum(eroded_); }
  [[nodiscard]] double total_released() const noexcept { return sum(released_mass_); }
  [[nodiscard]] double total_held() const noexcept { return sum(held_); }
  /// What the injector has accumulated, one entry per ring each (a checkpoint's state: the
  /// random numbers are keyed by the release counts, so these are the whole state).
  struct State {
    std::vector<double> held, eroded, released_mass, next_diameter;  ///< [kg], [kg], [kg], [m]
    std::vector<long long> released;                                 ///< simulated grains
  };
  [[nodiscard]] State state() const { return {held_, eroded_, released_mass_, next_diameter_, released_}; }
  /// Restores a state() of an injector on the same rings; throws invalid_argument naming the
  /// array that has the wrong length or a value out of range (nothing is changed then).
  void restore(State s) {
    const std::size_t n = rings_.rings();
    for (const auto* v : {&s.held, &s.eroded, &s.released_mass, &s.next_diameter}) {
      if (v->size() != n)
        throw invalid_argument("Injector::restore: an accumulator has " + std::to_string(v->size()) +
                               " rings, the injector has " + std::to_string(n));
      for (const double x : *v)
        if (!(x >= 0.0) || !std::isfinite(x))
          throw invalid_argument("Injector::restore: an accumulator holds " + regolith::detail::format_value(x) +
                                 "; masses and diameters are finite and >= 0");
    }
    if (s.released.size() != n) throw invalid_argument("Injector::restore: the release counts have the wrong length");
    for (const long long k : s.released)
      if (k < 0) throw invalid_argument("Injector::restore: a negative release count " + std::to_string(k));
    held_ = std::move(s.held), eroded_ = std::move(s.eroded), released_mass_ = std::move(s.released_mass);
    next_diameter_ = std::move(s.next_diameter), released_ = std::move(s.released);
  }
  [[nodiscard]] double grain_mass(double diameter) const noexcept {
    return settings_.grain_density * std::numbers::pi / 6.0 * diameter * diameter * diameter;
  }

 private:
  static GroundRings validated(GroundRings g) {
    g.validate();
    return g;
  }
  static InjectorSettings validated(const InjectorSettings& s) {
    s.validate();
    return s;
  }
  static double sum(const std::vector<double>& v) noexcept {
    double s = 0.0;
    for (const double x : v) s += x;
    return s;
  }
  double draw(std::size_t ring) {
    Rng rng(settings_.seed, ring, static_cast<std::uint32_t>(2 * released_[ring]));
    const double d = sizes_(rng);
    if (!(d > 0.0) || !std::isfinite(d))
      throw invalid_argument("Injector: the diameter sampler gave " + regolith::detail::format_value(d) +
                             " m; diameters must be finite and > 0");
    return d;
  }
  ErodedGrain release(std::size_t ring, double d) {
    Rng rng(settings_.seed, ring, static_cast<std::uint32_t>(2 * released_[ring] + 1));
    const double r0 = rings_.edges[ring], r1 = rings_.edges[ring + 1];
    const double r = std::sqrt(r0 * r0 + rng.uniform() * (r1 * r1 - r0 * r0));
    const double theta = 2.0 * std::numbers::pi * rng.uniform();
    ErodedGrain g;
    g.init.radius = 0.5 * d;
    g.init.position = Vec3(rings_.ground + rings_.gas_side * 0.5 * d, r * std::cos(theta), r * std::sin(theta));
    g.init.velocity = Vec3::Zero();
    g.init.temperature = settings_.temperature;
    g.init.material = settings_.material;
    g.init.rotates = settings_.rotation;
    g.mass = grain_mass(d);
    g.ring = static_cast<std::uint32_t>(ring);
    ++released_[ring];
    return g;
  }

  GroundRings rings_;
  InjectorSettings settings_;
  Sizes sizes_;
  std::vector<double> held_, eroded_, released_mass_, next_diameter_;
  std::vector<long long> released_;
};

}  // namespace regolith::erosion
