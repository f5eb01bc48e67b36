// matchstick/io/vtk_xml.hpp — ParaView files: VTK XML PolyData (.vtp) for the particles,
// RectilinearGrid (.vtr) for the gas, and the .pvd collection that makes a time series of them.
//
// Format: VTK XML file formats, version 1.0, little endian, header_type UInt64, inline binary
// data arrays (format="binary": base64 of the 8-byte byte count followed by the raw values,
// uncompressed, header and values encoded as one base64 stream) — "VTK File Formats", VTK User's
// Guide / https://docs.vtk.org (XML formats).
//
// The writers stream: each data array is produced tuple by tuple by a caller's `fill` function
// and base64-encoded through a fixed buffer (Base64Writer, 64 KB) straight into the std::ostream,
// so writing a frame needs no copy of the arrays and no text of the whole file (issue 7: peak
// memory per particle). Every array is declared with the piece's number of tuples
// (VtkArrayWriter), so an array cannot have another length than the one declared. Write a file
// with write_file_atomically(path, [&](std::ostream& o) { write_vtp(o, …); }) (io/atomic_file.hpp).
#pragma once

#include <matchstick/io/atomic_file.hpp>

#include <fmt/format.h>

#include <array>
#include <concepts>
#include <cstdint>
#include <cstring>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace matchstick::io {

/// Base64 (RFC 4648, standard alphabet, '=' padding) of a byte stream given in pieces, written
/// to `out` through a buffer of `buffer_chars` characters (≥ 4). Up to two bytes are carried from
/// one put() to the next, so the text is that of the concatenated bytes however they are split.
class Base64Writer {
public:
  static constexpr std::size_t default_buffer_chars = 64 * 1024;

  explicit Base64Writer(std::ostream& out, std::size_t buffer_chars = default_buffer_chars)
      : out_(out), buf_(buffer_chars < 4 ? 4 : buffer_chars) {}
  Base64Writer(const Base64Writer&) = delete;
  Base64Writer& operator=(const Base64Writer&) = delete;

  void put(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    while (n > 0 && npend_ > 0) { // complete a group left by the previous put
      pend_[npend_++] = *p++;
      --n;
      if (npend_ == 3) {
        group(pend_.data());
        npend_ = 0;
      }
    }
    for (; n >= 3; p += 3, n -= 3) group(p);
    for (; n > 0; --n) pend_[npend_++] = *p++;
  }

  /// Encodes the last one or two bytes with padding and writes the buffer out. Call once.
  void finish() {
    if (npend_ == 1) {
      const std::uint32_t v = std::uint32_t(pend_[0]) << 16;
      emit(tbl[(v >> 18) & 63], tbl[(v >> 12) & 63], '=', '=');
    } else if (npend_ == 2) {
      const std::uint32_t v = (std::uint32_t(pend_[0]) << 16) | (std::uint32_t(pend_[1]) << 8);
      emit(tbl[(v >> 18) & 63], tbl[(v >> 12) & 63], tbl[(v >> 6) & 63], '=');
    }
    npend_ = 0;
    flush();
  }

private:
  static constexpr char tbl[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

  void group(const unsigned char* b) {
    const std::uint32_t v = (std::uint32_t(b[0]) << 16) | (std::uint32_t(b[1]) << 8) | b[2];
    emit(tbl[(v >> 18) & 63], tbl[(v >> 12) & 63], tbl[(v >> 6) & 63], tbl[v & 63]);
  }
  void emit(char a, char b, char c, char d) {
    if (buf_.size() - used_ < 4) flush();
    buf_[used_++] = a;
    buf_[used_++] = b;
    buf_[used_++] = c;
    buf_[used_++] = d;
  }
  void flush() {
    if (used_ > 0) out_.write(buf_.data(), static_cast<std::streamsize>(used_));
    used_ = 0;
    if (!out_) throw std::runtime_error("writing base64 data to the output stream failed");
  }

  std::ostream& out_;
  std::vector<char> buf_;
  std::size_t used_ = 0;
  std::array<unsigned char, 3> pend_{};
  int npend_ = 0;
};

/// Writes the <DataArray …> elements of one piece's point or cell data: every array has the
/// piece's `tuples` tuples of `components` values, produced by `fill(t, v)`, which writes the
/// components of tuple t to v[0 … components). Float64 arrays take double, Int64 std::int64_t.
class VtkArrayWriter {
public:
  static constexpr int max_components = 9;

  VtkArrayWriter(std::ostream& out, std::size_t tuples, std::string_view indent = "        ")
      : out_(out), tuples_(tuples), indent_(indent) {}

  std::size_t tuples() const noexcept { return tuples_; }

  template <class Fill>
  requires std::invocable<Fill&, std::size_t, double*>
  void floats(std::string_view name, int components, Fill&& fill) {
    array<double>(name, components, std::forward<Fill>(fill));
  }
  template <class Fill>
  requires std::invocable<Fill&, std::size_t, std::int64_t*>
  void ints(std::string_view name, int components, Fill&& fill) {
    array<std::int64_t>(name, components, std::forward<Fill>(fill));
  }
  /// An array held in memory (size must be tuples × components).
  void floats(std::string_view name, int components, const std::vector<double>& v) {
    if (v.size() != tuples_ * static_cast<std::size_t>(components))
      throw std::logic_error(fmt::format("VTK array {} has {} values, declared {} x {}", name,
                                         v.size(), tuples_, components));
    const auto c = static_cast<std::size_t>(components);
    floats(name, components, [&](std::size_t t, double* o) {
      for (std::size_t a = 0; a < c; ++a) o[a] = v[t * c + a];
    });
  }

  template <class T, class Fill> void array(std::string_view name, int components, Fill&& fill) {
    static_assert(std::is_same_v<T, double> || std::is_same_v<T, std::int64_t>,
                  "VTK arrays are Float64 (double) or Int64 (std::int64_t)");
    static_assert(std::is_invocable_v<Fill&, std::size_t, T*>, "fill(std::size_t tuple, T* out)");
    if (components < 1 || components > max_components)
      throw std::logic_error(fmt::format("VTK array {}: {} components", name, components));
    const char* type = std::is_same_v<T, double> ? "Float64" : "Int64";
    const auto c = static_cast<std::size_t>(components);
    const std::string name_attr = name.empty() ? "" : fmt::format(" Name=\"{}\"", name);
    out_ << fmt::format("{}<DataArray type=\"{}\"{} NumberOfComponents=\"{}\" format=\"binary\">",
                        indent_, type, name_attr, components);
    Base64Writer b64(out_);
    const std::uint64_t header = tuples_ * c * sizeof(T); // UInt64 byte count of the values
    b64.put(&header, sizeof header); // little-endian hosts only (x86-64, aarch64)
    std::array<T, max_components> v{};
    for (std::size_t t = 0; t < tuples_; ++t) {
      fill(t, v.data());
      b64.put(v.data(), c * sizeof(T));
    }
    b64.finish();
    out_ << "</DataArray>\n";
  }

private:
  std::ostream& out_;
  std::size_t tuples_;
  std::string_view indent_;
};

namespace detail {
inline constexpr const char* xml_head = "<?xml version=\"1.0\"?>\n";
inline std::string vtkfile_open(const char* type) {
  return fmt::format("<VTKFile type=\"{}\" version=\"1.0\" byte_order=\"LittleEndian\" "
                     "header_type=\"UInt64\">\n",
                     type);
}
} // namespace detail

/// PolyData of N points, each also a vertex cell. `point_data(VtkArrayWriter&)` writes the point
/// data arrays (N tuples each); `point(n, xyz)` writes the coordinates of point n to xyz[0..3).
template <class PointData, class Point>
void write_vtp(std::ostream& out, std::size_t N, PointData&& point_data, Point&& point) {
  VtkArrayWriter w(out, N);
  out << detail::xml_head << detail::vtkfile_open("PolyData") << "  <PolyData>\n"
      << fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" "
                     "NumberOfStrips=\"0\" NumberOfPolys=\"0\">\n",
                     N, N)
      << "      <PointData>\n";
  point_data(w);
  out << "      </PointData>\n      <Points>\n";
  w.floats("", 3, point);
  out << "      </Points>\n      <Verts>\n";
  w.ints("connectivity", 1, [](std::size_t n, std::int64_t* o) { *o = std::int64_t(n); });
  w.ints("offsets", 1, [](std::size_t n, std::int64_t* o) { *o = std::int64_t(n) + 1; });
  out << "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

/// RectilinearGrid of nx × ny × nz cells (x, y, z: the nx + 1, … node coordinates) with cell
/// data written by `cell_data(VtkArrayWriter&)` (nx ny nz tuples each, x fastest).
template <class CellData>
void write_vtr(std::ostream& out, const std::vector<double>& x, const std::vector<double>& y,
               const std::vector<double>& z, CellData&& cell_data) {
  if (x.empty() || y.empty() || z.empty())
    throw std::logic_error("VTK rectilinear grid needs at least one node per axis");
  const std::size_t nx = x.size() - 1, ny = y.size() - 1, nz = z.size() - 1;
  const std::string extent = fmt::format("0 {} 0 {} 0 {}", nx, ny, nz);
  out << detail::xml_head << detail::vtkfile_open("RectilinearGrid")
      << fmt::format("  <RectilinearGrid WholeExtent=\"{}\">\n", extent)
      << fmt::format("    <Piece Extent=\"{}\">\n", extent) << "      <CellData>\n";
  VtkArrayWriter cells(out, nx * ny * nz);
  cell_data(cells);
  out << "      </CellData>\n      <Coordinates>\n";
  VtkArrayWriter(out, nx + 1).floats("x", 1, x);
  VtkArrayWriter(out, ny + 1).floats("y", 1, y);
  VtkArrayWriter(out, nz + 1).floats("z", 1, z);
  out << "      </Coordinates>\n    </Piece>\n  </RectilinearGrid>\n</VTKFile>\n";
}

/// A .pvd collection: (time, file name relative to the .pvd) pairs.
inline std::string pvd_text(const std::vector<std::pair<double, std::string>>& steps) {
  std::string s = detail::xml_head;
  s += "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  s += "  <Collection>\n";
  for (const auto& [t, f] : steps)
    s +=
        fmt::format("    <DataSet timestep=\"{:.9g}\" group=\"\" part=\"0\" file=\"{}\"/>\n", t, f);
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

} // namespace matchstick::io
