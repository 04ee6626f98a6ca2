// report/psa_maps.cpp — see psa_maps.hpp.
#include "arenite/report/psa_maps.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arenite/report/gnuplot.hpp"

namespace arenite::report {

void plot_face_map(const std::filesystem::path& png, const FaceMap& map,
                   const std::vector<MapOverlay>& overlays, const std::string& size) {
  const std::size_t nx = map.x_mm.size(), nz = map.z_mm.size();
  if (nx == 0 || nz == 0 || map.value.size() != nx * nz) {
    throw std::invalid_argument("plot_face_map: value count must be nx*nz and the grid non-empty");
  }
  double vmin = 1e300, vmax = -1e300;
  for (const double v : map.value) {
    if (!std::isfinite(v)) continue;
    vmin = std::min(vmin, v);
    vmax = std::max(vmax, v);
  }
  if (vmin > vmax) throw std::invalid_argument("plot_face_map: the map has no finite value");
  double lo = 0.0, hi = 1.0;
  std::string palette;
  switch (map.palette) {
    case MapPalette::Isochromatic:
      lo = map.cb_min.value_or(0.0);
      hi = map.cb_max.value_or(vmax);
      palette =
          "set palette defined (0 '#000000', 0.08 '#6e6e6e', 0.16 '#f4f4f4', 0.25 '#fff04a', 0.33 "
          "'#ff9f1c', "
          "0.42 '#e0201b', 0.5 '#7a1fa2', 0.58 '#1f3fbf', 0.67 '#1faa4a', 0.75 '#f0e040', 0.83 "
          "'#f08030', "
          "0.92 '#d02060', 1 '#3050d0')";
      break;
    case MapPalette::Diverging: {
      const double a = std::max(std::fabs(vmin), std::fabs(vmax));
      lo = map.cb_min.value_or(-a);
      hi = map.cb_max.value_or(a);
      palette =
          "set palette defined (0 '#2040a0', 0.25 '#6fa0e0', 0.5 '#ffffff', 0.75 '#f08060', 1 "
          "'#b01010')";
      break;
    }
    case MapPalette::Sequential:
      lo = map.cb_min.value_or(vmin);
      hi = map.cb_max.value_or(vmax);
      palette =
          "set palette defined (0 '#1b0c41', 0.3 '#4a0c6b', 0.55 '#b12a5b', 0.8 '#f57d15', 1 "
          "'#fcffa4')";
      break;
  }
  if (!(hi > lo)) hi = lo + (lo == 0 ? 1.0 : std::fabs(lo) * 1e-3);
  std::vector<DataBlock> data;
  DataBlock grid{"map", {{}, {}, {}}};
  for (std::size_t j = 0; j < nz; ++j)
    for (std::size_t i = 0; i < nx; ++i) {
      grid.columns[0].push_back(map.x_mm[i]);
      grid.columns[1].push_back(map.z_mm[j]);
      grid.columns[2].push_back(map.value[j * nx + i]);
    }
  data.push_back(std::move(grid));
  std::string plot = "plot $map using 1:2:3 with image notitle";
  for (std::size_t k = 0; k < overlays.size(); ++k) {
    const auto& o = overlays[k];
    if (o.x_mm.empty() || o.x_mm.size() != o.z_mm.size()) continue;
    const std::string name = fmt::format("ov{}", k);
    data.push_back({name, {o.x_mm, o.z_mm}});
    plot += fmt::format(
        ", ${} using 1:2 with {} {}", name, o.style,
        o.title.empty() ? std::string("notitle") : "title \"" + gnuplot_quote(o.title) + "\"");
  }
  const double dx = map.x_mm.back() - map.x_mm.front(), dz = map.z_mm.back() - map.z_mm.front();
  const std::string body = fmt::format(
      "set title \"{}\" noenhanced\n"
      "set xlabel \"x (mm)\"\nset ylabel \"z (mm)\"\n"
      "set cblabel \"{}\" noenhanced\n"
      "set size ratio -1\n"
      "set xrange [{}:{}]\nset yrange [{}:{}]\n"
      "set cbrange [{}:{}]\n{}\n"
      "set key outside bottom center horizontal noenhanced\n"
      "set tics out\n{}\n",
      gnuplot_quote(map.title), gnuplot_quote(map.colorbar_label), map.x_mm.front() - 0.02 * dx,
      map.x_mm.back() + 0.02 * dx, map.z_mm.front() - 0.02 * dz, map.z_mm.back() + 0.02 * dz, lo,
      hi, palette, plot);
  render_png(png, data, body, size);
}

}  // namespace arenite::report
