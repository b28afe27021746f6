// VTK XML PolyData (.vtp) with the arrays appended as raw binary: the format ParaView and
// VTK's vtkXMLPolyDataReader read for large files (grain trajectories of a whole run: a
// legacy ASCII file spells each double in ~20 characters, the binary block takes 8 or 4
// bytes). The file holds one <AppendedData encoding="raw"> block after the XML header; each
// array in it is a UInt64 byte count followed by the values, little-endian as the header
// declares (a big-endian host is refused). As io/vtk.hpp, every value written is finite:
// a non-finite one is refused with numerical_error before the file is opened.
//
// Precision::single writes Float32 (positions to ~1e-7 relative, enough to draw a path and
// half the bytes); Precision::double_ keeps every bit.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "regolith/core/eigen.hpp"
#include "regolith/core/errors.hpp"
#include "regolith/io/vtk.hpp"

namespace regolith::io {

enum class Precision { single, double_ };

namespace detail {

/// The appended block under construction and the XML that points into it.
class AppendedArrays {
 public:
  explicit AppendedArrays(Precision p) : precision_(p) {}
  /// Adds a real array of `components` components; returns its <DataArray> element.
  std::string real(const std::string& name, const double* v, std::size_t n, int components) {
    const bool single = precision_ == Precision::single;
    const std::string element = open(single ? "Float32" : "Float64", name, components);
    const std::uint64_t bytes = n * (single ? sizeof(float) : sizeof(double));
    put(&bytes, sizeof bytes);
    if (single) {
      for (std::size_t i = 0; i < n; ++i) {
        const auto f = static_cast<float>(v[i]);
        put(&f, sizeof f);
      }
    } else {
      put(v, n * sizeof(double));
    }
    return element;
  }
  /// Adds an Int64 array.
  std::string integers(const std::string& name, const std::vector<std::int64_t>& v) {
    const std::string element = open("Int64", name, 1);
    const std::uint64_t bytes = v.size() * sizeof(std::int64_t);
    put(&bytes, sizeof bytes);
    put(v.data(), bytes);
    return element;
  }
  [[nodiscard]] const std::vector<char>& bytes() const noexcept { return data_; }

 private:
  std::string open(const char* type, const std::string& name, int components) const {
    std::string e = "<DataArray type=\"";
    e.append(type).append("\"");
    if (!name.empty()) e.append(" Name=\"").append(safe_name(name)).append("\"");
    e.append(" NumberOfComponents=\"")
        .append(std::to_string(components))
        .append("\" format=\"appended\" offset=\"")
        .append(std::to_string(data_.size()))
        .append("\"/>\n");
    return e;
  }
  void put(const void* p, std::size_t n) {
    const auto* c = static_cast<const char*>(p);
    data_.insert(data_.end(), c, c + n);
  }
  Precision precision_;
  std::vector<char> data_;
};

inline std::string xml_attributes(AppendedArrays& block, const VtkFields& f) {
  std::string s;
  for (const auto& [name, v] : f.scalars) s += block.real(name, v.data(), v.size(), 1);
  for (const auto& [name, v] : f.vectors) s += block.real(name, v.data(), static_cast<std::size_t>(v.size()), 3);
  return s;
}

inline void check_sizes(const char* where, std::size_t n, const VtkFields& f) {
  for (const auto& [name, v] : f.scalars)
    if (v.size() != n)
      throw invalid_argument("regolith: VTK " + std::string(where) + " scalar '" + name + "' has " +
                             std::to_string(v.size()) + " values for " + std::to_string(n) + " entries");
  for (const auto& [name, v] : f.vectors)
    if (static_cast<std::size_t>(v.cols()) != n)
      throw invalid_argument("regolith: VTK " + std::string(where) + " vector '" + name + "' has " +
                             std::to_string(v.cols()) + " values for " + std::to_string(n) + " entries");
}

}  // namespace detail

/// Polylines as VTK XML PolyData with raw appended binary arrays: one line per inner vector,
/// points in order [m]; line_fields one value per line (CellData), point_fields one per point
/// in the order of the lines (PointData). The file is written to a temporary name and renamed,
/// so a reader never sees half a file.
inline void write_vtp_polylines(const std::string& path, const std::vector<std::vector<Vec3>>& lines,
                                const VtkFields& line_fields, const VtkFields& point_fields,
                                Precision precision = Precision::single) {
  if constexpr (std::endian::native != std::endian::little)
    throw invalid_argument("regolith: write_vtp_polylines writes little-endian data; this host is big-endian");
  std::size_t n = 0;
  for (const auto& l : lines) n += l.size();
  for (const auto& l : lines)
    for (const auto& p : l) detail::require_finite_values("polyline points", p.data(), 3);
  detail::require_finite(line_fields);
  detail::require_finite(point_fields);
  detail::check_sizes("line", lines.size(), line_fields);
  detail::check_sizes("point", n, point_fields);

  std::vector<double> xyz;
  xyz.reserve(3 * n);
  std::vector<std::int64_t> connectivity, offsets;
  connectivity.reserve(n);
  offsets.reserve(lines.size());
  std::int64_t k = 0;
  for (const auto& l : lines) {
    for (const auto& p : l) {
      xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
      connectivity.push_back(k++);
    }
    offsets.push_back(k);
  }
  detail::AppendedArrays block(precision);
  const std::string point_data = detail::xml_attributes(block, point_fields);
  const std::string cell_data = detail::xml_attributes(block, line_fields);
  const std::string points = block.real("", xyz.data(), xyz.size(), 3);
  const std::string lines_xml = block.integers("connectivity", connectivity) + block.integers("offsets", offsets);

  const std::filesystem::path target(path), partial(path + ".partial");
  {
    std::ofstream out(partial, std::ios::binary);
    if (!out) throw invalid_argument("regolith: cannot write VTK file '" + path + "'");
    out << "<?xml version=\"1.0\"?>\n"
           "<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
           "<PolyData>\n<Piece NumberOfPoints=\""
        << n << "\" NumberOfVerts=\"0\" NumberOfLines=\"" << lines.size()
        << "\" NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n<PointData>\n"
        << point_data << "</PointData>\n<CellData>\n"
        << cell_data << "</CellData>\n<Points>\n"
        << points << "</Points>\n<Lines>\n"
        << lines_xml << "</Lines>\n</Piece>\n</PolyData>\n<AppendedData encoding=\"raw\">\n_";
    out.write(block.bytes().data(), static_cast<std::streamsize>(block.bytes().size()));
    out << "\n</AppendedData>\n</VTKFile>\n";
    if (!out) throw invalid_argument("regolith: writing VTK file '" + path + "' failed (disk full?)");
  }
  std::filesystem::rename(partial, target);
}

}  // namespace regolith::io
