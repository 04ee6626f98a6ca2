// report/psa_maps.hpp — maps of the virtual photo-stress analysis (PNG through gnuplot,
// report/gnuplot.hpp): a scalar field on the specimen's front face (x–z, mm, equal
// scales) with a colour bar carrying the field's unit, and line/point overlays (notch
// outline, crack path, cracks, points of interest), like Figs. 4b and 8 of the paper.
//
// Promise: plot_face_map draws `map.value` (row-major nx × nz, NaN = outside the specimen,
// left blank) as an image at the node coordinates, with the palette asked for:
//   Isochromatic — a cyclic fringe-like sequence (black, grey, white, yellow, orange, red,
//                  purple, blue, green, yellow, red) over [cb_min, cb_max] (default 0 and
//                  the field's maximum), as a white-light reflection polariscope shows
//                  increasing retardation;
//   Diverging    — blue / white / red, symmetric about 0 (signed components γ0, γ45);
//   Sequential   — dark blue to yellow (e.g. principal directions, magnitudes).
// Overlays are drawn in order with their own gnuplot style and legend title. An empty or
// all-NaN map, or a value count that is not nx·nz, throws std::invalid_argument; gnuplot
// errors throw std::runtime_error (callers treat plots as optional and say so).
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace arenite::report {

enum class MapPalette { Isochromatic, Diverging, Sequential };

struct FaceMap {
  std::string title;
  std::string colorbar_label;  ///< with the unit, e.g. "retardation (nm)"
  std::vector<double> x_mm;    ///< nx node coordinates
  std::vector<double> z_mm;    ///< nz node coordinates
  std::vector<double> value;   ///< nx·nz, index j·nx + i
  MapPalette palette = MapPalette::Isochromatic;
  std::optional<double> cb_min, cb_max;
};

struct MapOverlay {
  std::string title;  ///< legend entry ("" = none)
  std::vector<double> x_mm, z_mm;
  std::string style = "lines lw 2 lc rgb 'black'";  ///< gnuplot "with" clause
};

void plot_face_map(const std::filesystem::path& png, const FaceMap& map,
                   const std::vector<MapOverlay>& overlays, const std::string& size = "900,820");

}  // namespace arenite::report
