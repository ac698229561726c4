#include "engine/files.h"

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/util/json_util.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace ttsim {

std::string readFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw std::runtime_error(path + ": cannot read");
  return ss.str();
}

void writeFileAtomic(const std::string& path, const std::string& bytes) {
  std::ostringstream tmp_name;
  tmp_name << path << ".tmp." << ::getpid() << "." << std::this_thread::get_id();
  const std::string tmp = tmp_name.str();
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw std::runtime_error(path + ": cannot write");
  const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() &&
                  std::fflush(f) == 0;
  std::fclose(f);
  if (!ok || std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw std::runtime_error(path + ": write failed");
  }
}

void makeDirs(const std::string& dir) {
  std::string cur = !dir.empty() && dir[0] == '/' ? "/" : "";
  std::stringstream ss(dir);
  std::string part;
  while (std::getline(ss, part, '/')) {
    if (part.empty()) continue;
    cur += part + "/";
    if (::mkdir(cur.c_str(), 0755) != 0 && errno != EEXIST) {
      throw std::runtime_error(dir + ": cannot create folder");
    }
  }
}

bool fileExists(const std::string& path) {
  struct stat st;
  return ::stat(path.c_str(), &st) == 0;
}

std::string dirOf(const std::string& path) {
  const auto pos = path.find_last_of('/');
  return pos == std::string::npos ? std::string(".") : path.substr(0, pos);
}

std::string toJson(const google::protobuf::Message& m, bool print_defaults) {
  std::string out;
  google::protobuf::util::JsonPrintOptions o;
  o.add_whitespace = true;
  o.preserve_proto_field_names = true;
  o.always_print_primitive_fields = print_defaults;
  (void)google::protobuf::util::MessageToJsonString(m, &out, o);
  return out;
}

namespace {

class Collector : public google::protobuf::io::ErrorCollector {
 public:
  Collector(std::string file, std::vector<Diagnostic>* out) : file_(std::move(file)), out_(out) {}
  void AddError(int line, google::protobuf::io::ColumnNumber col,
                const std::string& message) override {
    // protobuf reports a missing '}' at end of file as "Expected identifier, got: ".
    if (message == "Expected identifier, got: ") {
      out_->push_back({file_, line + 1, col + 1, "unexpected end of file: expected a field or '}'"});
      return;
    }
    out_->push_back({file_, line + 1, col + 1, message});
  }
  void AddWarning(int line, google::protobuf::io::ColumnNumber col,
                  const std::string& message) override {
    out_->push_back({file_, line + 1, col + 1, "warning: " + message});
  }

 private:
  std::string file_;
  std::vector<Diagnostic>* out_;
};

}  // namespace

bool parseTextStrict(const std::string& text, const std::string& label,
                     google::protobuf::Message* msg,
                     google::protobuf::TextFormat::ParseInfoTree* tree,
                     std::vector<Diagnostic>* diags) {
  Collector collector(label, diags);
  google::protobuf::TextFormat::Parser parser;
  parser.RecordErrorsTo(&collector);
  parser.AllowUnknownField(false);
  parser.AllowUnknownExtension(false);
  parser.AllowPartialMessage(false);
  parser.SetRecursionLimit(32);
  if (tree) parser.WriteLocationsTo(tree);
  const std::size_t before = diags->size();
  const bool ok = parser.ParseFromString(text, msg);
  if (!ok && diags->size() == before) diags->push_back({label, 0, 0, "could not parse"});
  return ok;
}

}  // namespace ttsim
