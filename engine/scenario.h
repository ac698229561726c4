// Scenario files: strict text-format parsing, the defaults layer, semantic validation.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario.pb.h"

namespace ttsim {

/// The schema this engine reads (Scenario.schema_version).
inline constexpr unsigned kSchemaVersion = 1;

/// One problem in a scenario file, at 1-based line and column (0 when unknown).
struct Diagnostic {
  std::string file;
  int line = 0;
  int column = 0;
  std::string message;
  /// "file:line:col: message"
  std::string str() const;
};

/// Bad user input in a scenario: every diagnostic found, each printable as
/// `file:line:col: message`. The CLI turns it into exit code 2.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<Diagnostic> diagnostics);
  const std::vector<Diagnostic>& diagnostics() const { return diagnostics_; }

 private:
  std::vector<Diagnostic> diagnostics_;
};

/// A scenario ready to run: merged over the defaults, validated, in canonical form.
struct LoadedScenario {
  proto::Scenario scenario;
  std::string path;            ///< the file it came from ("<default>" for the embedded one)
  std::string canonical_text;  ///< TextFormat print of `scenario`: the identity of the run
  std::string sha256;          ///< hex SHA-256 of canonical_text
};

/// Checks that depend on what is linked in (plugin types), supplied by the caller.
struct ValidationEnv {
  /// Returns true if `type` names a built-in plugin.
  std::function<bool(const std::string& type)> has_builtin_plugin;
};

/// Parse, merge over the defaults and validate a scenario file.
/// @throws ScenarioError (file:line:col diagnostics) on any problem, including a missing
///         or unreadable file.
LoadedScenario loadScenarioFile(const std::string& path, const ValidationEnv& env = {});
/// The same for text already in memory; `label` names it in diagnostics.
LoadedScenario loadScenarioText(const std::string& text, const std::string& label,
                                const ValidationEnv& env = {});
/// The embedded default scenario (scenarios/default.pbtxt).
LoadedScenario loadDefaultScenario(const ValidationEnv& env = {});

/// The embedded texts.
const char* defaultScenarioText();
const char* defaultsLayerText();

/// Canonical text of a scenario (as stored in manifests).
std::string canonicalText(const proto::Scenario& s);

}  // namespace ttsim
