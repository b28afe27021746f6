// PNG plots through gnuplot (Debian's gnuplot-nox), for examples. A plot is a gnuplot
// script written next to its data, so a user can edit and re-run it; when gnuplot is
// absent the script is still written and the call says so instead of failing.
#pragma once

#include <cstdlib>
#include <fstream>
#include <string>

#include "regolith/core/errors.hpp"

namespace regolith::io {

/// True when a gnuplot executable is on PATH.
inline bool gnuplot_available() { return std::system("command -v gnuplot >/dev/null 2>&1") == 0; }

/// Writes `script` to script_path and runs gnuplot on it. Returns true when gnuplot ran
/// and succeeded; false (with the script left in place) when gnuplot is absent or failed.
inline bool run_gnuplot(const std::string& script_path, const std::string& script) {
  {
    std::ofstream out(script_path);
    if (!out) throw invalid_argument("regolith: cannot write gnuplot script '" + script_path + "'");
    out << script;
  }
  if (!gnuplot_available()) return false;
  const std::string cmd = "gnuplot '" + script_path + "' >/dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

}  // namespace regolith::io
