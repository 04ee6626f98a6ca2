// report/gnuplot.hpp — PNG plots through gnuplot (pngcairo terminal).
//
// Promise: render_png runs `gnuplot` on a script, with data passed as inline data blocks,
// and writes the PNG atomically (gnuplot writes a temp file that is renamed on success).
// A missing gnuplot or a gnuplot error throws std::runtime_error with gnuplot's message;
// callers that treat plots as optional catch it and say so.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace arenite::report {

/// One named inline data block: `$name << EOD ... EOD`, columns separated by spaces.
struct DataBlock {
  std::string name;                          ///< without the '$'
  std::vector<std::vector<double>> columns;  ///< columns[c][r]
};

/// Renders `body` (gnuplot commands that may refer to $name blocks) to `png`.
/// `size` is the pngcairo size, e.g. "900,650". The terminal and output are set here.
void render_png(const std::filesystem::path& png, const std::vector<DataBlock>& data,
                const std::string& body, const std::string& size = "900,650");

/// True when a gnuplot executable with the pngcairo terminal is available.
bool gnuplot_available();

/// Escapes a string for use inside a double-quoted gnuplot string.
std::string gnuplot_quote(const std::string& text);

}  // namespace arenite::report
