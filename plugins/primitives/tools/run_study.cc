// ttsim_primitive_study CONFIG.pbtxt OUT_DIR — developer runner for a PrimitiveStudy file until
// `ttsim run` dispatches `primitive_study` blocks itself. Exit codes as the CLI: 0 success,
// 1 run failed, 2 bad input.
#include <fstream>
#include <iostream>
#include <sstream>
#include <stdexcept>

#include <google/protobuf/io/tokenizer.h>
#include <google/protobuf/text_format.h>

#include "plugins/primitives/study.h"

namespace {

class Collector : public google::protobuf::io::ErrorCollector {
 public:
  explicit Collector(std::string file) : file_(std::move(file)) {}
  void AddError(int line, int column, const std::string& message) override {
    std::cerr << file_ << ":" << line + 1 << ":" << column + 1 << ": " << message << "\n";
  }

 private:
  std::string file_;
};

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::cerr << "usage: ttsim_primitive_study CONFIG.pbtxt OUT_DIR\n";
    return 2;
  }
  std::ifstream is(argv[1]);
  if (!is) {
    std::cerr << argv[1] << ": cannot open\n";
    return 2;
  }
  std::stringstream ss;
  ss << is.rdbuf();
  ttsim::proto::PrimitiveStudy study;
  google::protobuf::TextFormat::Parser parser;
  Collector errors(argv[1]);
  parser.RecordErrorsTo(&errors);
  if (!parser.ParseFromString(ss.str(), &study)) return 2;
  try {
    const auto result = ttsim::primitives::runPrimitiveStudy(study, argv[2]);
    for (const auto& g : result.goal_change()) {
      std::cout << ttsim::proto::PrimitiveFormulation_Name(g.formulation())
                << ": mean |e_pos| = " << g.mean_position_error_rad()
                << " rad, mean |e_vel| = " << g.mean_velocity_error_rad_s()
                << " rad/s, max peak |acc| = " << g.max_peak_acceleration_rad_s2() << " rad/s^2\n";
    }
    for (const auto& p : result.perturbation()) {
      std::cout << p.configuration().name() << " (" << ttsim::proto::PrimitiveFormulation_Name(p.formulation())
                << "): e_pos = " << p.position_error_mean_rad() << " +- " << p.position_error_std_rad()
                << " rad, e_vel = " << p.velocity_error_mean_rad_s() << " +- " << p.velocity_error_std_rad_s()
                << " rad/s\n";
    }
    std::cout << "wrote " << result.file_size() << " files to " << argv[2] << "\n";
  } catch (const std::invalid_argument& e) {
    std::cerr << argv[1] << ": " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "study failed: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
