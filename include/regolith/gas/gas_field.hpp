// A frozen gas field: a snapshot of the per-cell gas state (gas_view.hpp; time averages of
// a DSMC run, Bird 1994 section 11.1) kept with its grid, so that grains can run in a
// stage-2 plume field without the molecules (Bajpai et al. 2024, section II H:
// the staged plume, surface and grain calculations). A GasField is a GasView.
//
// Storage is a structure of arrays: column k of cell c at data[k * cells + c]; columns
// n, rho, U (3, cell frame), T_tr, mean mass, zeta, V_c, F_N w_c, molecules, then one mole
// fraction per species.
//
// File (native little-endian doubles; a file of the other byte order is refused):
//   offset   0  8 bytes   magic "RGLTGASF"
//            8  u32       format version (1)
//           12  u32       byte-order marker 0x01020304
//           16  u32       grid kind (0 CartesianGrid3, 1 CartesianGrid2, 2 AxisymmetricGrid,
//                         3 GradedAxisymmetricGrid)
//           20  u32       flags (kind 2, bit 0: radial weighting; kind 3: the Weighting, 0-3)
//           24  8 f64     grid numbers (Cartesian3: lower xyz, upper xyz; Cartesian2: lower xy,
//                         -, upper xy, -, depth; axisymmetric and graded: x0, x1, r_max, w_min)
//           88  3 i32     cells along each axis
//          100  u32       cell count
//          104  u32       species count S
//          108  u32       column count (11 + S)
//          112  u64       payload bytes (8 x cells x columns)
//          120  kind 3 only: the nx + 1 axial and nr + 1 radial edges (f64), then with
//                         custom weights the nx nr cell weights (f64)
//               payload   the columns, as stored//          end  u64       FNV-1a 64-bit checksum of every byte before
//               it
// Every size is checked against the file's length before anything is allocated; a
// malformed or truncated file throws invalid_argument naming the file and the byte offset.
// save() writes a temporary file next to the target and renames it over the target.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <variant>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/gas/axisymmetric.hpp"
#include "regolith/gas/gas_view.hpp"
#include "regolith/gas/graded_grid.hpp"
#include "regolith/gas/grid.hpp"

namespace regolith::gas {

class GasField {
 public:
  using Geometry = std::variant<CartesianGrid3, CartesianGrid2, AxisymmetricGrid, GradedAxisymmetricGrid>;
  static constexpr std::uint32_t format_version = 1;
  enum Column : std::uint32_t {
    number_density_column,
    mass_density_column,
    velocity_column,  // three columns: the cell-frame components 0, 1, 2
    temperature_column = velocity_column + 3,
    molecular_mass_column,
    internal_dof_column,
    volume_column,
    molecule_weight_column,
    molecules_column,
    mole_fraction_column  // one column per species from here
  };

  /// Snapshot of every cell of a view on the grid it lives on (cell counts must agree).
  template <GasView V, LocatingGrid G>
  [[nodiscard]] static GasField snapshot(const V& view, const G& grid) {
    require(view.cell_count() == grid.cell_count(), "the view and the grid have different cell counts");
    GasField f(std::in_place_type<G>, grid, grid.cell_count());
    const std::uint32_t n = f.cells_;
    for (std::uint32_t c = 0; c < n; ++c) {
      const CellState s = view.state(c);
      if (c == 0) f.resize_species(s.species_count);
      require(s.species_count == f.species_, "cells of a view disagree on the species count");
      f.set(c, s);
    }
    return f;
  }
  /// The time averages of a Dsmc's sampler (single species: DsmcMeanView).
  template <class Sim>
  [[nodiscard]] static GasField from_sampler(const Sim& sim) {
    return snapshot(DsmcMeanView<Sim>(sim), sim.grid());
  }
  /// The instantaneous state of a Dsmc's molecules (DsmcView).
  template <class Sim>
  [[nodiscard]] static GasField from_instant(const Sim& sim) {
    return snapshot(DsmcView<Sim>(sim), sim.grid());
  }

  // ---- GasView ----
  [[nodiscard]] std::uint32_t cell_count() const noexcept { return cells_; }
  [[nodiscard]] CellState state(std::uint32_t c) const {
    detail::check_cell(c, cells_);
    CellState s;
    s.number_density = at(number_density_column, c);
    s.mass_density = at(mass_density_column, c);
    s.velocity = Vec3(at(velocity_column, c), at(velocity_column + 1, c), at(velocity_column + 2, c));
    s.temperature = at(temperature_column, c);
    s.molecular_mass = at(molecular_mass_column, c);
    s.internal_dof = at(internal_dof_column, c);
    s.volume = at(volume_column, c);
    s.molecule_weight = at(molecule_weight_column, c);
    s.molecules = at(molecules_column, c);
    s.species_count = species_;
    for (std::uint32_t k = 0; k < species_; ++k) s.mole_fraction[k] = at(mole_fraction_column + k, c);
    return s;
  }
  [[nodiscard]] std::optional<std::uint32_t> cell_of(const Vec3& point) const noexcept {
    return std::visit([&](const auto& g) { return g.find_cell(point); }, geometry_);
  }
  [[nodiscard]] Vec3 to_cell_frame(const Vec3& point, const Vec3& v) const noexcept {
    return std::visit([&](const auto& g) { return gas::to_cell_frame(g, point, v); }, geometry_);
  }
  [[nodiscard]] Vec3 from_cell_frame(const Vec3& point, const Vec3& v) const noexcept {
    return std::visit([&](const auto& g) { return gas::from_cell_frame(g, point, v); }, geometry_);
  }

  // ---- access ----
  [[nodiscard]] const Geometry& geometry() const noexcept { return geometry_; }
  [[nodiscard]] std::uint32_t species_count() const noexcept { return species_; }
  [[nodiscard]] std::uint32_t column_count() const noexcept { return mole_fraction_column + species_; }
  /// One column over all cells (Column, or mole_fraction_column + species).
  [[nodiscard]] std::span<const double> column(std::uint32_t k) const {
    require(k < column_count(), "no such gas field column");
    return {data_.data() + std::size_t{k} * cells_, cells_};
  }

  // ---- file ----
  void save(const std::filesystem::path& path) const {
    std::vector<char> bytes(header_bytes);
    char* h = bytes.data();
    std::memcpy(h, magic, 8);
    put(h + 8, format_version);
    put(h + 12, byte_order_marker);
    std::uint32_t kind = static_cast<std::uint32_t>(geometry_.index()), flags = 0;
    double num[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    std::int32_t n[3] = {1, 1, 1};
    if (const auto* g = std::get_if<CartesianGrid3>(&geometry_)) {
      const Box b = g->bounds();
      for (int d = 0; d < 3; ++d) num[d] = b.lower[d], num[3 + d] = b.upper[d], n[d] = g->cells()[std::size_t(d)];
    } else if (const auto* g2 = std::get_if<CartesianGrid2>(&geometry_)) {
      const Box b = g2->bounds();
      for (int d = 0; d < 2; ++d) num[d] = b.lower[d], num[3 + d] = b.upper[d], n[d] = g2->cells()[std::size_t(d)];
      num[6] = g2->depth();
    } else if (const auto* a = std::get_if<AxisymmetricGrid>(&geometry_)) {
      num[0] = a->x_min(), num[1] = a->x_max(), num[2] = a->r_max(), num[3] = a->min_weight();
      n[0] = a->cells()[0], n[1] = a->cells()[1];
      flags = a->radial_weighting() ? 1u : 0u;
    } else {
      const auto& gr = std::get<GradedAxisymmetricGrid>(geometry_);
      num[0] = gr.x_min(), num[1] = gr.x_max(), num[2] = gr.r_max(), num[3] = gr.min_weight();
      n[0] = gr.cells()[0], n[1] = gr.cells()[1];
      flags = static_cast<std::uint32_t>(gr.weighting());
      std::vector<double> extension = gr.axial_edges();
      extension.insert(extension.end(), gr.radial_edges().begin(), gr.radial_edges().end());
      if (gr.weighting() == GradedAxisymmetricGrid::Weighting::custom)
        extension.insert(extension.end(), gr.cell_weights().begin(), gr.cell_weights().end());
      bytes.resize(header_bytes + extension.size() * sizeof(double));
      std::memcpy(bytes.data() + header_bytes, extension.data(), extension.size() * sizeof(double));
      h = bytes.data();
    }
    put(h + 16, kind);
    put(h + 20, flags);
    std::memcpy(h + 24, num, sizeof num);
    std::memcpy(h + 88, n, sizeof n);
    put(h + 100, cells_);
    put(h + 104, species_);
    put(h + 108, column_count());
    put(h + 112, static_cast<std::uint64_t>(data_.size() * sizeof(double)));
    std::uint64_t sum = fnv1a(fnv_offset, bytes.data(), bytes.size());
    sum = fnv1a(sum, data_.data(), data_.size() * sizeof(double));

    const std::filesystem::path tmp = path.string() + ".tmp";
    {
      std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
      if (!os) throw invalid_argument("regolith: cannot open gas field file " + tmp.string() + " for writing");
      os.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
      os.write(reinterpret_cast<const char*>(data_.data()),
               static_cast<std::streamsize>(data_.size() * sizeof(double)));
      os.write(reinterpret_cast<const char*>(&sum), sizeof sum);
      os.flush();
      if (!os) throw std::runtime_error("regolith: writing gas field file " + tmp.string() + " failed");
    }
    std::filesystem::rename(tmp, path);
  }

  [[nodiscard]] static GasField load(const std::filesystem::path& path) {
    const std::string name = path.string();
    std::error_code ec;
    const std::uint64_t size = std::filesystem::file_size(path, ec);
    if (ec) throw invalid_argument("regolith: cannot read gas field file " + name + ": " + ec.message());
    std::ifstream is(path, std::ios::binary);
    if (!is) throw invalid_argument("regolith: cannot open gas field file " + name);
    if (size < header_bytes + sizeof(std::uint64_t))
      fail_at(name,
              "truncated: " + std::to_string(size) + " bytes, shorter than the " +
                  std::to_string(header_bytes + sizeof(std::uint64_t)) + "-byte header and checksum",
              size);
    std::vector<char> header(header_bytes);
    is.read(header.data(), header_bytes);
    if (!is) fail_at(name, "read error in the header", 0);
    const char* h = header.data();
    if (std::memcmp(h, magic, 8) != 0) fail_at(name, "not a regolith gas field file (wrong magic bytes)", 0);
    if (const auto v = get<std::uint32_t>(h + 8); v != format_version)
      fail_at(name,
              "format version " + std::to_string(v) + ", this build reads version " + std::to_string(format_version),
              8);
    if (get<std::uint32_t>(h + 12) != byte_order_marker)
      fail_at(name, "written on a machine of the other byte order", 12);
    const auto kind = get<std::uint32_t>(h + 16);
    if (kind > 3) fail_at(name, "grid kind " + std::to_string(kind) + " outside the valid range [0, 3]", 16);
    const auto flags = get<std::uint32_t>(h + 20);
    double num[8];
    std::memcpy(num, h + 24, sizeof num);
    std::int32_t n[3];
    std::memcpy(n, h + 88, sizeof n);
    for (int d = 0; d < 3; ++d)
      if (n[d] < 1 || n[d] > (1 << 20))
        fail_at(name, "cells along axis " + std::to_string(d) + " = " + std::to_string(n[d]) + " outside [1, 2^20]",
                88 + 4 * static_cast<std::uint64_t>(d));
    // Kind 3: the graded grid's edges (and custom weights) follow the header.
    std::vector<double> extension;
    if (kind == 3) {
      if (flags > 3) fail_at(name, "graded grid weighting " + std::to_string(flags) + " outside [0, 3]", 20);
      if (n[2] != 1)
        fail_at(name, "a graded axisymmetric grid has 1 cell along axis 2, not " + std::to_string(n[2]), 96);
      const std::uint64_t count = std::uint64_t(n[0]) + 1 + std::uint64_t(n[1]) + 1 +
                                  (flags == 3 ? std::uint64_t(n[0]) * std::uint64_t(n[1]) : 0);
      if (size < header_bytes + count * sizeof(double) + sizeof(std::uint64_t))
        fail_at(name,
                "truncated: the graded grid's " + std::to_string(count) + " edges and weights do not fit in " +
                    std::to_string(size) + " bytes",
                header_bytes);
      extension.resize(count);
      is.read(reinterpret_cast<char*>(extension.data()), static_cast<std::streamsize>(count * sizeof(double)));
      if (!is) fail_at(name, "read error in the graded grid's edges", header_bytes);
    }
    const std::uint64_t extension_bytes = extension.size() * sizeof(double);
    std::optional<Geometry> geometry;
    try {
      if (kind == 0)
        geometry.emplace(
            CartesianGrid3(Vec3(num[0], num[1], num[2]), Vec3(num[3], num[4], num[5]), {n[0], n[1], n[2]}));
      else if (kind == 1)
        geometry.emplace(CartesianGrid2(Vec2(num[0], num[1]), Vec2(num[3], num[4]), {n[0], n[1]}, num[6]));
      else if (kind == 2)
        geometry.emplace(AxisymmetricGrid(num[0], num[1], num[2], {n[0], n[1]}, (flags & 1u) != 0, num[3]));
      else {
        const auto nx = static_cast<std::ptrdiff_t>(n[0]) + 1, nr = static_cast<std::ptrdiff_t>(n[1]) + 1;
        std::vector<double> axial(extension.begin(), extension.begin() + nx);
        std::vector<double> radial(extension.begin() + nx, extension.begin() + nx + nr);
        using W = GradedAxisymmetricGrid::Weighting;
        if (flags == 3)
          geometry.emplace(std::in_place_type<GradedAxisymmetricGrid>, std::move(axial), std::move(radial),
                           std::vector<double>(extension.begin() + nx + nr, extension.end()));
        else
          geometry.emplace(std::in_place_type<GradedAxisymmetricGrid>, std::move(axial), std::move(radial),
                           static_cast<W>(flags), num[3]);
      }
    } catch (const std::invalid_argument& e) {
      fail_at(name, std::string("invalid grid: ") + e.what(), 24);
    }
    const auto cells = get<std::uint32_t>(h + 100);
    const std::uint32_t grid_cells = std::visit([](const auto& g) { return g.cell_count(); }, *geometry);
    if (cells != grid_cells)
      fail_at(name, "cell count " + std::to_string(cells) + " does not match the grid's " + std::to_string(grid_cells),
              100);
    const auto species = get<std::uint32_t>(h + 104);
    if (species > CellState::max_species)
      fail_at(
          name,
          "species count " + std::to_string(species) + " outside [0, " + std::to_string(CellState::max_species) + "]",
          104);
    const auto columns = get<std::uint32_t>(h + 108);
    if (columns != mole_fraction_column + species)
      fail_at(
          name,
          "column count " + std::to_string(columns) + ", expected " + std::to_string(mole_fraction_column + species),
          108);
    const auto payload = get<std::uint64_t>(h + 112);
    const std::uint64_t expected = std::uint64_t{cells} * columns * sizeof(double);
    if (payload != expected)
      fail_at(name, "payload of " + std::to_string(payload) + " bytes, expected " + std::to_string(expected), 112);
    const std::uint64_t announced = header_bytes + extension_bytes + payload + sizeof(std::uint64_t);
    if (size != announced)
      fail_at(name,
              "file is " + std::to_string(size) + " bytes, the header announces " + std::to_string(announced) +
                  (size < announced ? " (truncated)" : " (trailing bytes)"),
              std::min(size, announced));

    GasField f(std::move(*geometry), cells, species);
    is.read(reinterpret_cast<char*>(f.data_.data()), static_cast<std::streamsize>(payload));
    if (!is) fail_at(name, "read error in the payload", header_bytes + extension_bytes);
    std::uint64_t stored = 0;
    is.read(reinterpret_cast<char*>(&stored), sizeof stored);
    if (!is) fail_at(name, "read error in the checksum", header_bytes + extension_bytes + payload);
    std::uint64_t sum = fnv1a(fnv_offset, header.data(), header.size());
    sum = fnv1a(sum, extension.data(), extension_bytes);
    sum = fnv1a(sum, f.data_.data(), payload);
    if (sum != stored)
      fail_at(name, "checksum mismatch: the file is corrupted", header_bytes + extension_bytes + payload);
    return f;
  }

 private:
  static constexpr char magic[8] = {'R', 'G', 'L', 'T', 'G', 'A', 'S', 'F'};
  static constexpr std::uint32_t byte_order_marker = 0x01020304u;
  static constexpr std::size_t header_bytes = 120;
  static constexpr std::uint64_t fnv_offset = 1469598103934665603ull;

  [[noreturn]] static void fail_at(const std::string& file, const std::string& what, std::uint64_t offset) {
    throw invalid_argument("regolith: gas field file " + file + ": " + what + " (at byte offset " +
                           std::to_string(offset) + ")");
  }

  GasField(Geometry geometry, std::uint32_t cells, std::uint32_t species)
      : geometry_(std::move(geometry)), cells_(cells) {
    resize_species(species);
  }
  // The grid built in place (no temporary variant: GCC 12 warns falsely that a moved-from
  // variant's array member may be uninitialised at -O2 with the sanitizers).
  template <class G>
  GasField(std::in_place_type_t<G>, const G& grid, std::uint32_t cells)
      : geometry_(std::in_place_type<G>, grid), cells_(cells) {
    resize_species(0);
  }
  void resize_species(std::uint32_t species) {
    detail::check_species_capacity(species);
    species_ = species;
    data_.assign(std::size_t{column_count()} * cells_, 0.0);
  }
  [[nodiscard]] double at(std::uint32_t k, std::uint32_t c) const noexcept {
    return data_[std::size_t{k} * cells_ + c];
  }
  void set(std::uint32_t c, const CellState& s) noexcept {
    auto col = [&](std::uint32_t k) -> double& { return data_[std::size_t{k} * cells_ + c]; };
    col(number_density_column) = s.number_density;
    col(mass_density_column) = s.mass_density;
    for (std::uint32_t d = 0; d < 3; ++d) col(velocity_column + d) = s.velocity[d];
    col(temperature_column) = s.temperature;
    col(molecular_mass_column) = s.molecular_mass;
    col(internal_dof_column) = s.internal_dof;
    col(volume_column) = s.volume;
    col(molecule_weight_column) = s.molecule_weight;
    col(molecules_column) = s.molecules;
    for (std::uint32_t k = 0; k < species_; ++k) col(mole_fraction_column + k) = s.mole_fraction[k];
  }
  template <class T>
  static void put(char* at, T v) noexcept {
    std::memcpy(at, &v, sizeof v);
  }
  template <class T>
  static T get(const char* at) noexcept {
    T v;
    std::memcpy(&v, at, sizeof v);
    return v;
  }
  static std::uint64_t fnv1a(std::uint64_t h, const void* data, std::size_t n) noexcept {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      h ^= b[i];
      h *= 1099511628211ull;
    }
    return h;
  }

  Geometry geometry_;
  std::uint32_t cells_ = 0, species_ = 0;
  std::vector<double> data_;
};

static_assert(GasView<GasField>);

}  // namespace regolith::gas
