// report/lab_test_plots.hpp — the lab-test figures as PNG through gnuplot
// (report/gnuplot.hpp): curves (stress–strain, Fig. 9a; axial, lateral and volumetric
// strain against stress, Fig. 9b; deviator against axial strain, Fig. 10) and arrow
// sections (grain velocity and displacement on the vertical mid-section, Fig. 11).
//
// Promise: plot_curves draws every series (lines, in order, legend = label) on one set of
// axes; plot_arrow_fields draws one panel per field in a row (multiplot), an arrow per
// grain from (x, z) along (dx, dz) scaled so the largest arrow of a panel is `arrow_mm`
// long in data units (mm), coloured by magnitude, with the panel's maximum magnitude in
// its title. Empty series or panels are skipped; nothing to draw → std::invalid_argument.
// gnuplot errors throw std::runtime_error (callers treat plots as optional and say so).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace arenite::report {

struct CurveSeries {
  std::string label;
  std::vector<double> x, y;
  std::string style = "lines lw 2";  ///< gnuplot "with" clause
};

void plot_curves(const std::filesystem::path& png, const std::string& title,
                 const std::string& xlabel, const std::string& ylabel,
                 const std::vector<CurveSeries>& series);

struct ArrowField {
  std::string title;
  std::vector<double> x_mm, z_mm;  ///< arrow tails
  std::vector<double> dx, dz;      ///< direction (any units; scaled per panel)
  std::vector<double> magnitude;   ///< colour value
  std::string unit;                ///< of magnitude, for the title
};

void plot_arrow_fields(const std::filesystem::path& png, const std::string& title,
                       const std::vector<ArrowField>& fields, double arrow_mm = 3.0);

}  // namespace arenite::report
