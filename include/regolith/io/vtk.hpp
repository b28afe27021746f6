// Legacy VTK (ASCII) writers ParaView opens directly: cell fields on uniform and
// rectilinear grids, point clouds with attributes (grains, molecules), polylines
// (trajectories). And a small reader, so tests can read back what was written.
// Every value written is finite: VTK's own legacy reader stops at the first "nan" or "inf"
// (ParaView then loses that array and all after it), so the writers refuse non-finite
// values with numerical_error (naming the array and the entry) before opening the file.
// Callers with undefined values (fields of empty cells) write a number and a field that
// marks them (e.g. the plume example: 0 and a molecule count).
#pragma once

#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"

namespace regolith::io {

/// Named attributes attached to cells or points: scalars and 3-vectors.
struct VtkFields {
  std::vector<std::pair<std::string, std::vector<double>>> scalars;
  std::vector<std::pair<std::string, Array3X>> vectors;

  VtkFields& scalar(std::string name, std::vector<double> values) {
    scalars.emplace_back(std::move(name), std::move(values));
    return *this;
  }
  VtkFields& vector(std::string name, Array3X values) {
    vectors.emplace_back(std::move(name), std::move(values));
    return *this;
  }
};

namespace detail {
inline void require_finite_values(const std::string& what, const double* v, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(v[i]))
      throw numerical_error("regolith: VTK " + what + " holds a non-finite value " +
                            regolith::detail::format_value(v[i]) + " at entry " + std::to_string(i) +
                            " (VTK readers stop there; write a finite value "
                            "and mark undefined entries with a separate field)");
}
inline void require_finite(const VtkFields& f) {
  for (const auto& [name, v] : f.scalars) require_finite_values("scalar '" + name + "'", v.data(), v.size());
  for (const auto& [name, v] : f.vectors)
    require_finite_values("vector '" + name + "'", v.data(), static_cast<std::size_t>(v.size()));
}
inline std::ofstream open_vtk(const std::string& path, const std::string& title) {
  std::ofstream out(path);
  if (!out) throw invalid_argument("regolith: cannot open VTK file '" + path + "' for writing");
  out.precision(10);
  out << "# vtk DataFile Version 3.0\n" << (title.empty() ? "regolith" : title) << "\nASCII\n";
  return out;
}
inline std::string safe_name(std::string s) {
  require(!s.empty(), "a VTK field needs a name");
  for (auto& c : s)
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r') c = '_';
  return s;
}
inline void write_attributes(std::ofstream& out, const char* where, std::size_t n, const VtkFields& f) {
  if (f.scalars.empty() && f.vectors.empty()) return;
  out << where << ' ' << n << '\n';
  for (const auto& [name, v] : f.scalars) {
    if (v.size() != n)
      throw invalid_argument("regolith: VTK scalar '" + name + "' has " + std::to_string(v.size()) +
                             " values, expected " + std::to_string(n));
    out << "SCALARS " << safe_name(name) << " double 1\nLOOKUP_TABLE default\n";
    for (double x : v) out << x << '\n';
  }
  for (const auto& [name, v] : f.vectors) {
    if (static_cast<std::size_t>(v.cols()) != n)
      throw invalid_argument("regolith: VTK vector '" + name + "' has " + std::to_string(v.cols()) +
                             " columns, expected " + std::to_string(n));
    out << "VECTORS " << safe_name(name) << " double\n";
    for (Index i = 0; i < v.cols(); ++i) out << v(0, i) << ' ' << v(1, i) << ' ' << v(2, i) << '\n';
  }
}
}  // namespace detail

/// Cell fields on a uniform grid of cells[0] x cells[1] x cells[2] cells (x fastest),
/// lower corner `origin` [m], cell size `spacing` [m]. A 2D grid has cells[2] = 1.
inline void write_vtk_uniform_cells(const std::string& path, std::array<int, 3> cells, const Vec3& origin,
                                    const Vec3& spacing, const VtkFields& fields, const std::string& title = "") {
  for (int d = 0; d < 3; ++d) require(cells[d] > 0, "VTK grid needs at least one cell along each axis");
  require_finite_components("VTK origin [m]", origin);
  for (int d = 0; d < 3; ++d) require_positive("VTK spacing [m]", spacing[d]);
  detail::require_finite(fields);
  auto out = detail::open_vtk(path, title);
  out << "DATASET STRUCTURED_POINTS\nDIMENSIONS " << cells[0] + 1 << ' ' << cells[1] + 1 << ' ' << cells[2] + 1
      << "\nORIGIN " << origin.x() << ' ' << origin.y() << ' ' << origin.z() << "\nSPACING " << spacing.x() << ' '
      << spacing.y() << ' ' << spacing.z() << '\n';
  detail::write_attributes(out, "CELL_DATA", static_cast<std::size_t>(cells[0]) * cells[1] * cells[2], fields);
}

/// Cell fields on a rectilinear grid given by its node coordinates along x, y, z [m]
/// (for axisymmetric (z, r) grids or stretched meshes). Cells ordered x fastest.
inline void write_vtk_rectilinear_cells(const std::string& path, const std::vector<double>& x,
                                        const std::vector<double>& y, const std::vector<double>& z,
                                        const VtkFields& fields, const std::string& title = "") {
  require(x.size() >= 2 && y.size() >= 2 && z.size() >= 2, "VTK rectilinear grid needs >= 2 nodes per axis");
  detail::require_finite_values("x coordinates", x.data(), x.size());
  detail::require_finite_values("y coordinates", y.data(), y.size());
  detail::require_finite_values("z coordinates", z.data(), z.size());
  detail::require_finite(fields);
  auto out = detail::open_vtk(path, title);
  out << "DATASET RECTILINEAR_GRID\nDIMENSIONS " << x.size() << ' ' << y.size() << ' ' << z.size() << '\n';
  const std::pair<const char*, const std::vector<double>*> axes[] = {
      {"X_COORDINATES", &x}, {"Y_COORDINATES", &y}, {"Z_COORDINATES", &z}};
  for (const auto& [label, c] : axes) {
    out << label << ' ' << c->size() << " double\n";
    for (double v : *c) out << v << ' ';
    out << '\n';
  }
  detail::write_attributes(out, "CELL_DATA", (x.size() - 1) * (y.size() - 1) * (z.size() - 1), fields);
}

/// A point cloud (grains, molecules) with per-point attributes; positions [m].
inline void write_vtk_points(const std::string& path, const Array3X& positions, const VtkFields& fields,
                             const std::string& title = "") {
  detail::require_finite_values("point positions", positions.data(), static_cast<std::size_t>(positions.size()));
  detail::require_finite(fields);
  auto out = detail::open_vtk(path, title);
  const auto n = static_cast<std::size_t>(positions.cols());
  out << "DATASET POLYDATA\nPOINTS " << n << " double\n";
  for (Index i = 0; i < positions.cols(); ++i)
    out << positions(0, i) << ' ' << positions(1, i) << ' ' << positions(2, i) << '\n';
  out << "VERTICES " << n << ' ' << 2 * n << '\n';
  for (std::size_t i = 0; i < n; ++i) out << "1 " << i << '\n';
  detail::write_attributes(out, "POINT_DATA", n, fields);
}

/// Polylines (trajectories), one per inner vector, points in order [m], with attributes:
/// line_fields hold one value per line (CELL_DATA: a grain's id, its diameter), point_fields one
/// per point in the order of the lines (POINT_DATA: time, speed along the line).
inline void write_vtk_polylines(const std::string& path, const std::vector<std::vector<Vec3>>& lines,
                                const VtkFields& line_fields, const VtkFields& point_fields,
                                const std::string& title = "") {
  for (const auto& l : lines)
    for (const auto& p : l) detail::require_finite_values("polyline points", p.data(), 3);
  detail::require_finite(line_fields);
  detail::require_finite(point_fields);
  auto out = detail::open_vtk(path, title);
  std::size_t n = 0;
  for (const auto& l : lines) n += l.size();
  out << "DATASET POLYDATA\nPOINTS " << n << " double\n";
  for (const auto& l : lines)
    for (const auto& p : l) out << p.x() << ' ' << p.y() << ' ' << p.z() << '\n';
  out << "LINES " << lines.size() << ' ' << n + lines.size() << '\n';
  std::size_t k = 0;
  for (const auto& l : lines) {
    out << l.size();
    for (std::size_t i = 0; i < l.size(); ++i) out << ' ' << k++;
    out << '\n';
  }
  detail::write_attributes(out, "CELL_DATA", lines.size(), line_fields);
  detail::write_attributes(out, "POINT_DATA", n, point_fields);
}

/// Polylines (trajectories), one per inner vector, points in order [m].
inline void write_vtk_polylines(const std::string& path, const std::vector<std::vector<Vec3>>& lines,
                                const std::string& title = "") {
  write_vtk_polylines(path, lines, VtkFields{}, VtkFields{}, title);
}

/// What read_vtk finds in a legacy ASCII file written above.
struct VtkData {
  std::string dataset;               ///< STRUCTURED_POINTS, RECTILINEAR_GRID or POLYDATA
  std::array<long, 3> dimensions{};  ///< node counts (grids)
  std::vector<double> points;        ///< flattened xyz (POLYDATA)
  std::map<std::string, std::vector<double>> scalars;
  std::map<std::string, std::vector<double>> vectors;  ///< flattened xyz per entry
  long cell_count = 0, point_count = 0;
};

namespace detail {
/// Whitespace-separated tokens of a legacy VTK file held in memory, with the line of each
/// token for messages. Every read states what it expects, so a truncated or malformed file
/// throws invalid_argument naming the file, the line and what was expected.
class VtkTokens {
 public:
  VtkTokens(std::string path, std::string text, std::size_t pos, std::size_t line)
      : path_(std::move(path)), text_(std::move(text)), pos_(pos), line_(line) {}

  [[nodiscard]] bool at_end() {
    skip_space();
    return pos_ >= text_.size();
  }
  /// Next token; throws when the file ends first.
  std::string_view word(std::string_view what) {
    if (at_end()) fail_here("the file ends (truncated): expected " + std::string(what));
    const std::size_t b = pos_;
    while (pos_ < text_.size() && !is_space(text_[pos_])) ++pos_;
    return std::string_view(text_).substr(b, pos_ - b);
  }
  double number(std::string_view what) {
    const auto w = word(what);
    double v = 0.0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc{} || end != w.data() + w.size())
      fail_here("expected " + std::string(what) + " (a number), found '" + std::string(w) + "'");
    return v;
  }
  long long integer(std::string_view what, long long lo, long long hi) {
    const auto w = word(what);
    long long v = 0;
    const auto [end, ec] = std::from_chars(w.data(), w.data() + w.size(), v);
    if (ec != std::errc{} || end != w.data() + w.size())
      fail_here("expected " + std::string(what) + " (an integer), found '" + std::string(w) + "'");
    if (v < lo || v > hi)
      fail_here(std::string(what) + " = " + std::to_string(v) + " is outside [" + std::to_string(lo) + ", " +
                std::to_string(hi) + "]");
    return v;
  }
  /// A count of values to read: every value takes at least two bytes (a digit and a
  /// separator), so a count the rest of the file cannot hold is refused before allocating.
  void check_room(long long values, std::string_view what) {
    skip_space();
    const auto room = static_cast<long long>((text_.size() - pos_ + 1) / 2);
    if (values > room)
      fail_here(std::string(what) + " declares " + std::to_string(values) + " values, but the " +
                std::to_string(text_.size() - pos_) + " bytes left hold at most " + std::to_string(room) +
                " (truncated or corrupt)");
  }
  [[noreturn]] void fail_here(const std::string& what) const {
    fail("VTK file '" + path_ + "', line " + std::to_string(line_) + ": " + what);
  }

 private:
  static bool is_space(char c) noexcept { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }
  void skip_space() noexcept {
    while (pos_ < text_.size() && is_space(text_[pos_])) {
      if (text_[pos_] == '\n') ++line_;
      ++pos_;
    }
  }
  std::string path_, text_;
  std::size_t pos_, line_;
};
}  // namespace detail

/// Reads back the subset of legacy VTK this header writes (for tests and tools). Throws
/// invalid_argument naming the file, the line and what was expected when the file is not
/// legacy ASCII VTK, ends inside its data (truncated), holds a token that is not the number
/// expected, declares counts its remaining bytes cannot hold (checked before allocating), or
/// attaches a field whose length disagrees with the grid's cells or the points.
inline VtkData read_vtk(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw invalid_argument("regolith: cannot open VTK file '" + path + "'");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) fail("VTK file '" + path + "': read error");
  // The three header lines: magic, title, format.
  std::size_t pos = 0;
  std::string header[3];
  for (int k = 0; k < 3; ++k) {
    const std::size_t nl = text.find('\n', pos);
    if (nl == std::string::npos)
      fail("VTK file '" + path + "', line " + std::to_string(k + 1) +
           ": the file ends inside the header (expected '# vtk DataFile', a title and ASCII)");
    header[k] = text.substr(pos, nl - pos);
    if (!header[k].empty() && header[k].back() == '\r') header[k].pop_back();
    pos = nl + 1;
  }
  if (header[0].rfind("# vtk DataFile", 0) != 0)
    fail("VTK file '" + path + "', line 1: expected '# vtk DataFile ...', found '" + header[0] + "'");
  if (header[2] != "ASCII") fail("VTK file '" + path + "', line 3: only ASCII VTK is read, found '" + header[2] + "'");
  detail::VtkTokens tok(path, std::move(text), pos, 4);
  constexpr long long max_count = 1LL << 40;
  VtkData d;
  long long attribute_count = -1;
  while (!tok.at_end()) {
    const std::string word(tok.word("a keyword"));
    if (word == "DATASET") {
      d.dataset = tok.word("the dataset type");
      if (d.dataset != "STRUCTURED_POINTS" && d.dataset != "RECTILINEAR_GRID" && d.dataset != "POLYDATA")
        tok.fail_here("expected STRUCTURED_POINTS, RECTILINEAR_GRID or POLYDATA, found '" + d.dataset + "'");
    } else if (word == "DIMENSIONS") {
      for (auto& n : d.dimensions) n = static_cast<long>(tok.integer("a DIMENSIONS node count", 1, 1LL << 31));
    } else if (word == "ORIGIN" || word == "SPACING") {
      for (int k = 0; k < 3; ++k) (void)tok.number(word + " component");
    } else if (word == "X_COORDINATES" || word == "Y_COORDINATES" || word == "Z_COORDINATES") {
      const auto axis = static_cast<std::size_t>(word[0] - 'X');
      const long long n = tok.integer(word + " count", 1, max_count);
      if (d.dimensions[axis] != 0 && n != d.dimensions[axis])
        tok.fail_here(word + " count " + std::to_string(n) + " differs from DIMENSIONS " +
                      std::to_string(d.dimensions[axis]));
      (void)tok.word(word + " type");
      tok.check_room(n, word);
      for (long long i = 0; i < n; ++i) (void)tok.number(word + " value");
    } else if (word == "POINTS") {
      d.point_count = static_cast<long>(tok.integer("the POINTS count", 0, max_count));
      (void)tok.word("the POINTS type");
      tok.check_room(3 * d.point_count, "POINTS");
      d.points.resize(static_cast<std::size_t>(3 * d.point_count));
      for (auto& v : d.points) v = tok.number("a POINTS coordinate");
    } else if (word == "VERTICES" || word == "LINES") {
      (void)tok.integer(word + " cell count", 0, max_count);
      const long long size = tok.integer(word + " list size", 0, max_count);
      tok.check_room(size, word);
      for (long long i = 0; i < size; ++i) (void)tok.integer(word + " entry", 0, max_count);
    } else if (word == "CELL_DATA" || word == "POINT_DATA") {
      attribute_count = tok.integer(word + " count", 0, max_count);
      if (word == "CELL_DATA") {
        d.cell_count = static_cast<long>(attribute_count);
        if (d.dataset != "POLYDATA" && d.dimensions[0] > 0) {
          const long long cells = (d.dimensions[0] - 1) * (d.dimensions[1] - 1) * (d.dimensions[2] - 1);
          if (cells != attribute_count)
            tok.fail_here("CELL_DATA " + std::to_string(attribute_count) + " differs from the grid's " +
                          std::to_string(cells) + " cells");
        }
      } else if (attribute_count != d.point_count) {
        tok.fail_here("POINT_DATA " + std::to_string(attribute_count) + " differs from POINTS " +
                      std::to_string(d.point_count));
      }
    } else if (word == "SCALARS" || word == "VECTORS") {
      if (attribute_count < 0) tok.fail_here(word + " before CELL_DATA or POINT_DATA");
      const std::string name(tok.word(word + " name"));
      (void)tok.word(word + " type");
      long long comps = 3;
      if (word == "SCALARS") {
        auto next = tok.word("a component count or LOOKUP_TABLE");
        comps = 1;
        if (next != "LOOKUP_TABLE") {
          comps = 0;
          const auto [end, ec] = std::from_chars(next.data(), next.data() + next.size(), comps);
          if (ec != std::errc{} || end != next.data() + next.size() || comps < 1 || comps > 4)
            tok.fail_here("expected a component count in [1, 4] or LOOKUP_TABLE, found '" + std::string(next) + "'");
          if (tok.word("LOOKUP_TABLE") != "LOOKUP_TABLE") tok.fail_here("expected LOOKUP_TABLE after SCALARS");
        }
        (void)tok.word("the lookup table name");
      }
      const long long n = comps * attribute_count;
      tok.check_room(n, word + " '" + name + "'");
      auto& v = word == "SCALARS" ? d.scalars[name] : d.vectors[name];
      v.resize(static_cast<std::size_t>(n));
      for (auto& x : v) x = tok.number(word + " '" + name + "' value");
    } else {
      tok.fail_here("unexpected keyword '" + word + "'");
    }
  }
  if (d.dataset.empty()) fail("VTK file '" + path + "': expected a DATASET, found none");
  return d;
}

}  // namespace regolith::io
