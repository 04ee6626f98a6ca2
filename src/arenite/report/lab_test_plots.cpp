// report/lab_test_plots.cpp — see lab_test_plots.hpp.
#include "arenite/report/lab_test_plots.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "arenite/report/gnuplot.hpp"

namespace arenite::report {

void plot_curves(const std::filesystem::path& png, const std::string& title,
                 const std::string& xlabel, const std::string& ylabel,
                 const std::vector<CurveSeries>& series) {
  std::vector<DataBlock> blocks;
  std::string plot;
  for (std::size_t i = 0; i < series.size(); ++i) {
    const auto& s = series[i];
    if (s.x.size() != s.y.size())
      throw std::invalid_argument("plot_curves: x and y differ in length in " + s.label);
    if (s.x.empty()) continue;
    const std::string name = fmt::format("s{}", i);
    blocks.push_back({name, {s.x, s.y}});
    plot += fmt::format("{}${} using 1:2 with {} title \"{}\" noenhanced",
                        plot.empty() ? "plot " : ", ", name, s.style, gnuplot_quote(s.label));
  }
  if (blocks.empty())
    throw std::invalid_argument("plot_curves: nothing to plot for " + png.string());
  const std::string body = fmt::format(
      "set title \"{}\"\nset xlabel \"{}\"\nset ylabel \"{}\"\nset grid\nset key left top\n{}\n",
      gnuplot_quote(title), gnuplot_quote(xlabel), gnuplot_quote(ylabel), plot);
  render_png(png, blocks, body);
}

void plot_arrow_fields(const std::filesystem::path& png, const std::string& title,
                       const std::vector<ArrowField>& fields, double arrow_mm) {
  std::vector<DataBlock> blocks;
  std::string panels;
  int count = 0;
  for (const auto& f : fields) count += f.x_mm.empty() ? 0 : 1;
  if (count == 0)
    throw std::invalid_argument("plot_arrow_fields: no grains to draw for " + png.string());
  for (std::size_t i = 0; i < fields.size(); ++i) {
    const auto& f = fields[i];
    const std::size_t n = f.x_mm.size();
    if (f.z_mm.size() != n || f.dx.size() != n || f.dz.size() != n || f.magnitude.size() != n) {
      throw std::invalid_argument("plot_arrow_fields: arrays of different lengths in " + f.title);
    }
    if (n == 0) continue;
    double vmax = 0.0, mmax = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      vmax = std::max(vmax, std::hypot(f.dx[k], f.dz[k]));
      mmax = std::max(mmax, f.magnitude[k]);
    }
    const double scale = vmax > 0 ? arrow_mm / vmax : 0.0;
    std::vector<double> ux(n), uz(n);
    for (std::size_t k = 0; k < n; ++k) {
      ux[k] = f.dx[k] * scale;
      uz[k] = f.dz[k] * scale;
    }
    const std::string name = fmt::format("f{}", i);
    blocks.push_back({name, {f.x_mm, f.z_mm, ux, uz, f.magnitude}});
    panels += fmt::format(
        "set title \"{}\\nmax {:.3g} {}\"\nplot ${} using 1:2:3:4:5 with vectors head size 0.6,20 "
        "filled lc palette "
        "notitle\n",
        gnuplot_quote(f.title), mmax, gnuplot_quote(f.unit), name);
  }
  const std::string body = fmt::format(
      "set multiplot layout 1,{} title \"{}\"\nset size ratio -1\nset xlabel \"x (mm)\"\nset "
      "ylabel \"z (mm)\"\n"
      "set palette rgbformulae 22,13,-31\nunset colorbox\n{}unset multiplot\n",
      count, gnuplot_quote(title), panels);
  render_png(png, blocks, body, fmt::format("{},700", 360 * count + 80));
}

}  // namespace arenite::report
