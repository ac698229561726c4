// Small file-system and text-format helpers shared by the study runner, sweeps and the CLI.
#pragma once

#include <google/protobuf/message.h>
#include <google/protobuf/text_format.h>

#include <string>
#include <vector>

#include "engine/scenario.h"

namespace ttsim {

/// The whole file. @throws std::runtime_error naming the path if it cannot be read.
std::string readFile(const std::string& path);
/// Write through a temporary file of this process and thread, then rename: readers (and a
/// killed writer) see the old or the new bytes, never a torn file.
/// @throws std::runtime_error naming the path.
void writeFileAtomic(const std::string& path, const std::string& bytes);
/// mkdir -p. @throws std::runtime_error naming the folder.
void makeDirs(const std::string& dir);
bool fileExists(const std::string& path);
/// The folder part of a path ("." if none).
std::string dirOf(const std::string& path);
/// A message as indented protobuf JSON with the .proto field names.
std::string toJson(const google::protobuf::Message& m, bool print_defaults = false);

/// Strict text-format parse (unknown fields are errors) collecting 1-based diagnostics.
/// Returns false on any error.
bool parseTextStrict(const std::string& text, const std::string& label,
                     google::protobuf::Message* msg,
                     google::protobuf::TextFormat::ParseInfoTree* tree,
                     std::vector<Diagnostic>* diags);

}  // namespace ttsim
