// Movement libraries from recorded demonstrations (issue 6 item 3; IJRR 2013 §3.3.1, §3.3.2):
// the teacher's recorded strokes (proto::StrokeDemonstration in each TrialRecord, written by the
// analytic player with record_demonstration) → four submovement primitives per stroke
// (imitateStroke: prepare, hit, follow-through, return), each with its augmented state and
// provenance → one DmpLibrary file. `ttsim library RUN_DIR --out LIB.pb` runs this.
#pragma once

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "log.pb.h"
#include "plugins/primitives/imitation.h"
#include "primitives.pb.h"

namespace ttsim::app {

/// Bad input to the library builder (no run, no demonstrations, a stroke that cannot be
/// segmented): the CLI prints it and exits 2.
class LibraryInputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct LibraryOptions {
  int max_strokes = 0;           ///< use at most this many strokes, in trial order (0 = all)
  bool successful_only = false;  ///< only strokes whose trial outcome is RETURNED_ON
  primitives::ImitationOptions imitation;  ///< defaults: Mülling 2013, 30 basis functions
};

struct LibraryBuild {
  proto::DmpLibrary library;
  int demonstrations = 0;            ///< trial records carrying a demonstration
  int strokes_used = 0;              ///< strokes imitated (4 primitives each)
  std::vector<std::uint32_t> trial;  ///< trial index of every stroke used
  /// Chosen strokes that segmentStroke/imitate rejected ("trial N: reason"), skipped: the next
  /// stroke in trial order takes their place under max_strokes.
  std::vector<std::string> skipped;
  /// Imitation residuals: RMS joint position error [rad] of each primitive rolled out as
  /// demonstrated against its segment (reproductionRmse, the max over the 7 joints).
  double max_rmse_rad = 0.0;
  double mean_rmse_rad = 0.0;
};

/// The recording as a Demonstration: 7 × K joint positions at the sample period, derivatives
/// left to imitateStroke (second-order finite differences). dof_names wam_j1 … wam_j7.
/// \throws LibraryInputError (message names `where`) on an empty or ragged recording.
primitives::Demonstration demonstrationOf(const proto::StrokeDemonstration& d,
                                          const std::string& where);

/// The sample nearest to the racket contact: round((contact_t_s − t0_s) / sample_period_s).
/// \throws LibraryInputError if the stroke has no contact or it lies outside the recording's
/// interior (0 < index < K − 1).
int contactSample(const proto::StrokeDemonstration& d, const std::string& where);

/// The racket orientation as a unit quaternion (w, x, y, z): the shortest rotation taking the
/// racket's face normal +z (racket frame) to the world normal n. The roll about the normal is
/// not recorded by the player (a round racket face is symmetric about it) and is chosen minimal.
std::vector<double> racketQuaternionFromNormal(const std::vector<double>& n);

/// Build the library from trial records (in trial order). `source` prefixes every provenance
/// source, e.g. "<scenario name> seed=<seed>"; " trial=<index>" is appended per stroke.
/// \throws LibraryInputError if no record qualifies, a chosen stroke has no usable contact
/// (message names the trial), or no chosen stroke can be segmented.
LibraryBuild buildMovementLibrary(const std::vector<proto::TrialRecord>& trials,
                                  const std::string& source, const std::string& library_name,
                                  const LibraryOptions& options);

/// Read RUN_DIR/log.ttlog (the recovering reader; the manifest gives scenario name and seed)
/// and build the library. \throws LibraryInputError on a missing dir/log, a damaged log
/// manifest, and as buildMovementLibrary.
LibraryBuild buildMovementLibraryFromRun(const std::string& run_dir, const LibraryOptions& options);

}  // namespace ttsim::app
