// report/vtk_writer.cpp — see vtk_writer.hpp.
#include "arenite/report/vtk_writer.hpp"

#include <fmt/format.h>

#include <sstream>
#include <stdexcept>

#include "arenite/io/atomic_file.hpp"

namespace arenite::report {
namespace {

void write_array(std::ostringstream& o, const VtkArray& a, std::size_t count) {
  if (a.components != 1 && a.components != 3 && a.components != 9) {
    throw std::invalid_argument(
        fmt::format("vtu: array '{}' has {} components (1, 3 or 9)", a.name, a.components));
  }
  if (a.values.size() != count * static_cast<std::size_t>(a.components)) {
    throw std::invalid_argument(fmt::format("vtu: array '{}' has {} values, expected {}", a.name,
                                            a.values.size(),
                                            count * static_cast<std::size_t>(a.components)));
  }
  o << fmt::format(
      "        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
      a.integer ? "Int32" : "Float64", a.name, a.components);
  for (std::size_t i = 0; i < a.values.size(); ++i) {
    if (a.integer) {
      o << static_cast<long>(a.values[i]);
    } else {
      o << fmt::format("{:.17g}", a.values[i]);
    }
    o << ((i + 1) % 9 == 0 ? '\n' : ' ');
  }
  o << "\n        </DataArray>\n";
}

}  // namespace

void write_vtu(const std::filesystem::path& file, const VtkMesh& m) {
  const std::size_t np = m.points.size();
  std::vector<std::vector<long>> cells = m.cells;
  if (m.cell_kind == VtkCellKind::Vertex && cells.empty()) {
    for (std::size_t i = 0; i < np; ++i) cells.push_back({static_cast<long>(i)});
  }
  const std::size_t want = m.cell_kind == VtkCellKind::Vertex ? 1
                           : m.cell_kind == VtkCellKind::Line ? 2
                                                              : 4;
  for (const auto& c : cells) {
    if (c.size() != want) throw std::invalid_argument("vtu: cell with the wrong number of points");
    for (const long p : c) {
      if (p < 0 || static_cast<std::size_t>(p) >= np)
        throw std::invalid_argument("vtu: cell refers to a missing point");
    }
  }
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" "
       "byte_order=\"LittleEndian\">\n"
    << "  <UnstructuredGrid>\n"
    << fmt::format("    <Piece NumberOfPoints=\"{}\" NumberOfCells=\"{}\">\n", np, cells.size());
  o << "      <PointData>\n";
  for (const auto& a : m.point_data) write_array(o, a, np);
  o << "      </PointData>\n      <CellData>\n";
  for (const auto& a : m.cell_data) write_array(o, a, cells.size());
  o << "      </CellData>\n      <Points>\n        <DataArray type=\"Float64\" "
       "NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (const auto& p : m.points) o << fmt::format("{:.17g} {:.17g} {:.17g}\n", p[0], p[1], p[2]);
  o << "        </DataArray>\n      </Points>\n      <Cells>\n"
    << "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (const auto& c : cells) {
    for (const long p : c) o << p << ' ';
    o << '\n';
  }
  o << "        </DataArray>\n        <DataArray type=\"Int64\" Name=\"offsets\" "
       "format=\"ascii\">\n";
  std::size_t off = 0;
  for (const auto& c : cells) {
    off += c.size();
    o << off << '\n';
  }
  o << "        </DataArray>\n        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t i = 0; i < cells.size(); ++i) o << static_cast<int>(m.cell_kind) << '\n';
  o << "        </DataArray>\n      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n";
  io::write_file_atomic(file, o.str());
}

void write_pvd(const std::filesystem::path& file, const std::vector<PvdEntry>& entries) {
  std::ostringstream o;
  o << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" "
       "byte_order=\"LittleEndian\">\n"
    << "  <Collection>\n";
  for (const auto& e : entries) {
    o << fmt::format("    <DataSet timestep=\"{:.17g}\" group=\"\" part=\"{}\" file=\"{}\"/>\n",
                     e.time, e.part, e.file);
  }
  o << "  </Collection>\n</VTKFile>\n";
  io::write_file_atomic(file, o.str());
}

}  // namespace arenite::report
