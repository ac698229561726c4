// `ttsim report RUN_DIR`: a self-contained HTML study report (issue 9).
//
// The page (RUN_DIR/report.html) carries everything it needs: the run's data as JSON, and the
// page script and styles (three.js, uPlot and viewer/src, bundled by viewer/build.mjs at build
// time and compiled into the binary). It opens offline from a file:// URL.
//
// RUN_DIR may be
//   - one run:            summary.json, manifest.json, log.ttlog (trials.csv is not needed);
//   - several seeds:      seed-<N>/ subfolders, each one run (learning curves get 95 % bands);
//   - a primitive study:  summary.json, manifest.json, result.json and the files it lists
//                         (its SVG plots are embedded, its CSV tables shown).
// The same RUN_DIR always gives the same bytes: nothing time- or path-dependent is written.
#pragma once

#include <stdexcept>
#include <string>

namespace ttsim::app {

/// A RUN_DIR that cannot be reported on; what() names the file and what is wrong with it.
class ReportInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The report of `run_dir` as HTML text.
/// @throws ReportInputError if run_dir is not a run folder or one of its files is unreadable
///         or malformed.
std::string buildReportHtml(const std::string& run_dir);

/// Writes run_dir/report.html and returns its path.
/// @throws ReportInputError as buildReportHtml; std::runtime_error if the file cannot be written.
std::string writeReport(const std::string& run_dir);

}  // namespace ttsim::app
