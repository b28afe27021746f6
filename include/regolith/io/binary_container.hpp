// A binary container of tagged sections (io layer): a writer that hashes every byte it writes
// (XXH64, core/hash.hpp) and ends the file with a trailer (the bytes before it, an end marker
// and the checksum of every byte before that), a reader whose every read is bounded by the bytes
// left before the trailer and whose arrays are length-checked before they are allocated, and an
// atomic write (a temporary file renamed over the target, so an interrupted write never leaves a
// truncated file under the target's name). Layout of a container:
//   header   whatever the format puts first (e.g. magic, version, byte-order marker)
//   body     sections, each a 4-byte tag then plain-old-data values and length-prefixed
//            arrays (u64 count, then the elements) in host byte order
//   trailer  bytes before the trailer (u64), an 8-byte end marker, XXH64 (u64) of every
//            byte before it                                                       24 bytes
// The DSMC checkpoint (gas/checkpoint.hpp) is one. gas/gas_field.hpp keeps its own fixed header
// and FNV-1a checksum, a different file format.
#pragma once

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <istream>
#include <ostream>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "regolith/core/errors.hpp"
#include "regolith/core/hash.hpp"

namespace regolith::io {

inline constexpr std::uint64_t container_trailer_bytes = 24;  // length, end marker, checksum

/// Writes a container's bytes to a stream and hashes them; finish() appends the trailer.
class ContainerWriter {
 public:
  explicit ContainerWriter(std::ostream& os) : os_(os) {}
  void raw(const void* p, std::size_t n) {
    if (n == 0) return;
    os_.write(static_cast<const char*>(p), static_cast<std::streamsize>(n));
    hash_.update(p, n);
    bytes_ += n;
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    raw(&v, sizeof(T));
  }
  template <class T>
  void array(const T* data, std::size_t n) {
    static_assert(std::is_trivially_copyable_v<T>);
    pod(static_cast<std::uint64_t>(n));
    if (n > 0) raw(data, n * sizeof(T));
  }
  template <class T>
  void vec(const std::vector<T>& v) {
    array(v.data(), v.size());
  }
  void text(const std::string& s) { array(s.data(), s.size()); }
  void tag(const char (&t)[5]) { raw(t, 4); }
  /// The trailer: the bytes before it, the end marker, then the checksum of everything before.
  void finish(const char (&end_marker)[8]) {
    pod(bytes_);
    raw(end_marker, sizeof end_marker);
    const std::uint64_t sum = hash_.digest();
    os_.write(reinterpret_cast<const char*>(&sum), sizeof sum);
  }

 private:
  std::ostream& os_;
  Xxh64 hash_;
  std::uint64_t bytes_ = 0;
};

/// Reads the body of a checked file: every read is bounded by the bytes left before the
/// trailer, and every array's length is compared with the length the configuration or an
/// already checked count implies before anything is allocated.
class ContainerReader {
 public:
  /// `label` names the file in every message ("checkpoint <path>"); the body is [offset, limit).
  ContainerReader(std::istream& is, std::string label, std::uint64_t offset, std::uint64_t limit)
      : is_(is), label_(std::move(label)), offset_(offset), limit_(limit) {}
  template <class T>
  T pod(const char* what) {
    static_assert(std::is_trivially_copyable_v<T>);
    T v;
    read(reinterpret_cast<char*>(&v), sizeof(T), what);
    return v;
  }
  /// An array whose length must be `expected`.
  template <class T>
  std::vector<T> vec_of(std::uint64_t expected, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n != expected)
      fail_at(std::string(what) + " has " + std::to_string(n) + " entries, this run expects " +
              std::to_string(expected));
    return body<T>(n, what);
  }
  /// An array whose length must be one of two values.
  template <class T>
  std::vector<T> vec_of_either(std::uint64_t a, std::uint64_t b, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n != a && n != b)
      fail_at(std::string(what) + " has " + std::to_string(n) + " entries, this run expects " + std::to_string(a) +
              " or " + std::to_string(b));
    return body<T>(n, what);
  }
  /// A text of at most max_bytes.
  std::string text(std::uint64_t max_bytes, const char* what) {
    const auto n = pod<std::uint64_t>(what);
    if (n > max_bytes) fail_at(std::string(what) + " of " + std::to_string(n) + " bytes is longer than any field");
    check_room(n, 1, what);
    std::string s(static_cast<std::size_t>(n), '\0');
    read(s.data(), s.size(), what);
    return s;
  }
  void tag(const char (&t)[5]) {
    char got[4];
    read(got, 4, "a section tag");
    if (std::memcmp(got, t, 4) != 0)
      fail_at(std::string("expected section ") + t + ", found bytes that are not its tag");
  }
  [[nodiscard]] std::uint64_t offset() const noexcept { return offset_; }
  [[nodiscard]] std::uint64_t left() const noexcept { return limit_ - offset_; }
  [[noreturn]] void fail(const std::string& what) const { throw invalid_argument("regolith: " + label_ + ": " + what); }
  [[noreturn]] void fail_at(const std::string& what) const {
    fail(what + " (at byte " + std::to_string(offset_) + ")");
  }

 private:
  void check_room(std::uint64_t n, std::uint64_t size, const char* what) const {
    if (n > left() / size)
      fail_at(std::string(what) + " needs " + std::to_string(n) + " x " + std::to_string(size) + " bytes, " +
              std::to_string(left()) + " are left before the trailer");
  }
  template <class T>
  std::vector<T> body(std::uint64_t n, const char* what) {
    check_room(n, sizeof(T), what);
    std::vector<T> v(static_cast<std::size_t>(n));
    if (n > 0) read(reinterpret_cast<char*>(v.data()), static_cast<std::size_t>(n) * sizeof(T), what);
    return v;
  }
  void read(char* p, std::size_t n, const char* what) {
    if (n > left())
      fail_at(std::string("the file ends inside ") + what + " (" + std::to_string(left()) +
              " bytes left before the trailer, " + std::to_string(n) + " needed)");
    is_.read(p, static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(is_.gcount()) != n) fail_at(std::string("reading ") + what + " failed");
    offset_ += n;
  }
  std::istream& is_;
  std::string label_;
  std::uint64_t offset_, limit_;
};

// Reads `n` bytes of a stream into the hash, in chunks.
inline bool hash_stream(std::istream& is, std::uint64_t n, Xxh64& h) {
  std::vector<char> chunk(std::size_t{1} << 20);
  while (n > 0) {
    const auto k = static_cast<std::size_t>(std::min<std::uint64_t>(n, chunk.size()));
    is.read(chunk.data(), static_cast<std::streamsize>(k));
    if (static_cast<std::size_t>(is.gcount()) != k) return false;
    h.update(chunk.data(), k);
    n -= k;
  }
  return true;
}

inline std::string hex64(std::uint64_t v) {
  char text[19];
  std::snprintf(text, sizeof text, "0x%016llx", static_cast<unsigned long long>(v));
  return text;
}

/// Named text fields of a configuration (a checkpoint's fingerprint): numbers printed with 17
/// significant digits, so two fields are equal exactly when the values are bitwise equal.
class ConfigFields {
 public:
  void add(std::string name, std::string value) { fields_.emplace_back(std::move(name), std::move(value)); }
  void add(std::string name, double v) { add(std::move(name), number(v)); }
  void add(std::string name, long long v) { add(std::move(name), std::to_string(v)); }
  /// A table as its length and the XXH64 of its bytes.
  void add_digest(std::string name, const void* data, std::size_t bytes, std::size_t count) {
    add(std::move(name), std::to_string(count) + " values, xxh64 " + hex64(Xxh64::of(data, bytes)));
  }
  [[nodiscard]] const std::vector<std::pair<std::string, std::string>>& fields() const noexcept { return fields_; }
  static std::string number(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.17g", v);
    return text;
  }
  void write(ContainerWriter& w) const {
    w.pod(static_cast<std::uint64_t>(fields_.size()));
    for (const auto& [name, value] : fields_) {
      w.text(name);
      w.text(value);
    }
  }
  /// Reads the fields a file holds and compares them with these: a difference throws
  /// invalid_argument "<label> was made with <field> <theirs>, this <owner> has <mine>".
  void check(ContainerReader& r, const std::string& label, const std::string& owner) const {
    const auto n = r.pod<std::uint64_t>("the fingerprint field count");
    if (n > r.left() / 16) r.fail_at("the fingerprint claims more fields than the file can hold");
    std::vector<std::pair<std::string, std::string>> theirs;
    for (std::uint64_t i = 0; i < n; ++i) {
      std::string name = r.text(4096, "a fingerprint field name");
      std::string value = r.text(1 << 16, "a fingerprint field value");
      theirs.emplace_back(std::move(name), std::move(value));
    }
    std::vector<std::string> diff;
    for (const auto& [name, value] : fields_) {
      const auto it = std::find_if(theirs.begin(), theirs.end(), [&](const auto& t) { return t.first == name; });
      if (it == theirs.end())
        diff.push_back("no " + name + " (this " + owner + " has " + value + ")");
      else if (it->second != value)
        diff.push_back(name + " " + it->second + ", this " + owner + " has " + value);
    }
    for (const auto& [name, value] : theirs)
      if (std::none_of(fields_.begin(), fields_.end(), [&](const auto& m) { return m.first == name; }))
        diff.push_back(name + " " + value + ", which this " + owner + " does not have");
    if (diff.empty()) return;
    std::string msg = "regolith: " + label + " was made with " + diff[0];
    for (std::size_t i = 1; i < std::min<std::size_t>(diff.size(), 4); ++i) msg += "; and with " + diff[i];
    if (diff.size() > 4) msg += "; and " + std::to_string(diff.size() - 4) + " more differences";
    throw invalid_argument(msg);
  }

 private:
  std::vector<std::pair<std::string, std::string>> fields_;
};

/// The frame of a container: `magic` (8 bytes), format version (u32), byte-order marker (u32),
/// the body, the trailer ending in `end_marker`.
struct ContainerFormat {
  const char* kind;  ///< what the file is, in messages ("DEM checkpoint")
  char magic[8];
  std::uint32_t version;
  char end_marker[8];
  static constexpr std::uint32_t byte_order_marker = 0x01020304u;
  static constexpr std::uint64_t header_bytes = 16;
  void write_header(ContainerWriter& w) const {
    w.raw(magic, sizeof magic);
    w.pod(version);
    w.pod(byte_order_marker);
  }
  /// Checks the header, the trailer against the file size and the checksum over every byte
  /// of `is` (file_bytes long), then returns a reader of the body, positioned after the header.
  /// Failures throw invalid_argument "regolith: <label>: ...".
  [[nodiscard]] ContainerReader open(std::istream& is, const std::string& label, std::uint64_t file_bytes) const {
    const auto fail = [&](const std::string& what) { throw invalid_argument("regolith: " + label + ": " + what); };
    char head[16];
    is.read(head, 16);
    if (is.gcount() < 8 || std::memcmp(head, magic, 8) != 0)
      fail(std::string("is not a regolith ") + kind + " (wrong magic bytes)");
    if (is.gcount() < 16 || file_bytes < header_bytes + container_trailer_bytes)
      fail("is truncated (" + std::to_string(file_bytes) + " bytes)");
    std::uint32_t v, order;
    std::memcpy(&v, head + 8, 4);
    std::memcpy(&order, head + 12, 4);
    if (order != byte_order_marker) {
      if (order == 0x04030201u) fail("was written on a machine of the other byte order");
      fail("is damaged (the byte-order marker is " + hex64(order) + ")");
    }
    if (v != version)
      fail("has format version " + std::to_string(v) + ", this build reads version " + std::to_string(version));
    char tail[24];
    is.seekg(static_cast<std::streamoff>(file_bytes - container_trailer_bytes));
    is.read(tail, 24);
    if (is.gcount() != 24) fail("could not read its last 24 bytes");
    std::uint64_t body_bytes, stored;
    std::memcpy(&body_bytes, tail, 8);
    std::memcpy(&stored, tail + 16, 8);
    if (std::memcmp(tail + 8, end_marker, 8) != 0)
      fail("is truncated or damaged (no end marker in its last bytes; " + std::to_string(file_bytes) + " bytes)");
    if (body_bytes != file_bytes - container_trailer_bytes)
      fail("is truncated or damaged (its trailer counts " + std::to_string(body_bytes) +
           " bytes before it, the file has " + std::to_string(file_bytes - container_trailer_bytes) + ")");
    is.clear();
    is.seekg(0);
    Xxh64 h;
    if (!hash_stream(is, file_bytes - 8, h)) fail("could not be read through");
    if (h.digest() != stored)
      fail("is damaged (checksum " + hex64(h.digest()) + " over " + std::to_string(file_bytes - 8) +
           " bytes, the file records " + hex64(stored) + ")");
    is.clear();
    is.seekg(static_cast<std::streamoff>(header_bytes));
    return ContainerReader(is, label, header_bytes, body_bytes);
  }
};

/// Opens a file for ContainerFormat::open: returns its size, throws invalid_argument
/// "regolith: cannot open <kind> <path>: <reason>".
inline std::uint64_t open_for_reading(std::ifstream& is, const std::filesystem::path& path, std::string_view kind) {
  std::error_code ec;
  const auto fail = [&](const std::string& why) {
    throw invalid_argument("regolith: cannot open " + std::string(kind) + " " + path.string() + ": " + why);
  };
  if (!std::filesystem::is_regular_file(path, ec)) fail(ec ? ec.message() : std::string("not a regular file"));
  const std::uint64_t bytes = std::filesystem::file_size(path, ec);
  if (ec) fail(ec.message());
  errno = 0;
  is.open(path, std::ios::binary);
  if (!is) fail(errno != 0 ? std::strerror(errno) : "cannot be read");
  return bytes;
}

/// Writes a file through a temporary file in the same directory renamed into place:
/// write(std::ostream&) fills it. Failures throw invalid_argument "regolith: cannot write
/// <kind> <path>: ..." naming the operating system's reason, and remove the temporary file.
template <class Write>
void write_file_atomically(const std::filesystem::path& path, std::string_view kind, Write&& write) {
  const std::filesystem::path tmp = path.string() + ".part";
  const auto fail = [&](const std::string& what, int err) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw invalid_argument("regolith: cannot write " + std::string(kind) + " " + path.string() + ": " + what +
                           (err != 0 ? std::string(": ") + std::strerror(err) : std::string()));
  };
  {
    errno = 0;
    std::ofstream os(tmp, std::ios::binary | std::ios::trunc);
    if (!os) fail("cannot create " + tmp.string(), errno);
    write(static_cast<std::ostream&>(os));
    errno = 0;
    os.flush();
    if (!os) fail("writing " + tmp.string() + " failed", errno);
    os.close();
    if (!os) fail("closing " + tmp.string() + " failed", errno);
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) fail("cannot rename " + tmp.string() + " to it: " + ec.message(), 0);
}

}  // namespace regolith::io
