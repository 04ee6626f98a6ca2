// report/vtk_writer.hpp — ParaView files (VTK XML): unstructured grids (.vtu) of points,
// lines or quads with point/cell data, and the .pvd collection that makes a time series.
//
// Promise: write_vtu writes one VTK XML UnstructuredGrid (version 1.0, little endian,
// ASCII data arrays written with round-trip precision) atomically (io/atomic_file.hpp):
// points, cells of one kind (vertex, line or quad) and named point- and cell-data arrays
// with 1, 3 or 9 components (a 3 × 3 tensor row by row). write_pvd writes the collection
// of (time, file) datasets, file names relative to the .pvd. Inconsistent sizes throw
// std::invalid_argument naming the array. Plain data only (no engine types), so any stage
// can write through it.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace arenite::report {

enum class VtkCellKind { Vertex = 1, Line = 3, Quad = 9 };

struct VtkArray {
  std::string name;
  int components = 1;          ///< 1, 3 or 9
  std::vector<double> values;  ///< size = components × count
  bool integer = false;        ///< written as Int32 (flags, modes)
};

struct VtkMesh {
  std::vector<std::array<double, 3>> points;
  VtkCellKind cell_kind = VtkCellKind::Vertex;
  std::vector<std::vector<long>>
      cells;  ///< point indices per cell (empty for Vertex: one per point)
  std::vector<VtkArray> point_data;
  std::vector<VtkArray> cell_data;
};

void write_vtu(const std::filesystem::path& file, const VtkMesh& mesh);

struct PvdEntry {
  double time = 0.0;
  int part = 0;
  std::string file;  ///< relative to the .pvd
};
void write_pvd(const std::filesystem::path& file, const std::vector<PvdEntry>& entries);

}  // namespace arenite::report
