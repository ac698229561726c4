#include "plugins/primitives/study.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <google/protobuf/util/json_util.h>

#include "plugins/primitives/imitation.h"
#include "plugins/primitives/primitive.h"
#include "plugins/primitives/segmentation.h"
#include "plugins/primitives/serialization.h"
#include "plugins/primitives/stroke_synthesis.h"
#include "plugins/primitives/svg_plot.h"

namespace ttsim::primitives {

namespace {

std::string fmt(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%.17g", v);
  return buf;
}

// Short form for titles.
std::string shortNum(double v) {
  char buf[40];
  std::snprintf(buf, sizeof(buf), "%g", v);
  return buf;
}

class Csv {
 public:
  explicit Csv(const std::string& path) : path_(path), os_(path) {
    if (!os_) throw std::runtime_error(path + ": cannot open for writing");
  }
  Csv& cell(const std::string& s) { sep(); os_ << s; return *this; }
  Csv& cell(double v) { return cell(fmt(v)); }
  void end() {
    os_ << '\n';
    first_ = true;
    if (!os_) throw std::runtime_error(path_ + ": write failed");
  }

 private:
  void sep() { if (!first_) os_ << ','; first_ = false; }
  std::string path_;
  std::ofstream os_;
  bool first_ = true;
};

// One imitated demonstration: the hit segment and the primitive of each formulation.
struct Demo {
  Demonstration hit;
  std::vector<PrimitiveParameters> primitive;  // parallel to the formulation list
};

// A roll-out from the demo's start state to (goal, goal velocity) over the demo's duration,
// sampled at the control period (the last step is shortened to land exactly on T_f).
struct Run {
  std::vector<double> t;
  Eigen::MatrixXd y, yd, ydd;  // dofs × samples
};

// change_at_s < 0: the movement is planned for (goal, goal_vel) from the start; otherwise it starts
// towards the demonstrated goal and changeGoal() is called at the first tick at/after change_at_s.
Run execute(const PrimitiveParameters& p, const Eigen::VectorXd& goal, const Eigen::VectorXd& goal_vel,
            double dt, double change_at_s = -1.0) {
  Primitive prim(p);
  if (change_at_s < 0.0) {
    prim.start(p.start_position, p.start_velocity, p.start_acceleration, goal, goal_vel, p.duration_s);
  } else {
    prim.startAsDemonstrated();
  }
  bool changed = change_at_s < 0.0;
  auto maybeChange = [&]() {
    if (!changed && prim.timeS() >= change_at_s - 1e-12) {
      prim.changeGoal(goal, goal_vel);
      changed = true;
    }
  };
  maybeChange();
  const double T = p.duration_s;
  const int full = static_cast<int>(std::floor(T / dt + 1e-9));
  const double rest = T - full * dt;
  const bool extra = rest > 1e-12;
  const int samples = full + 1 + (extra ? 1 : 0);
  Run r;
  r.y.resize(p.dofs(), samples);
  r.yd.resize(p.dofs(), samples);
  r.ydd.resize(p.dofs(), samples);
  auto record = [&](int k) {
    r.t.push_back(prim.timeS());
    r.y.col(k) = prim.position();
    r.yd.col(k) = prim.velocity();
    r.ydd.col(k) = prim.acceleration();
  };
  record(0);
  for (int k = 1; k <= full; ++k) {
    prim.step(dt);
    if (k < full || extra) maybeChange();
    record(k);
  }
  if (extra) {
    prim.step(rest);
    record(samples - 1);
  }
  return r;
}

std::vector<Formulation> formulations(const proto::PrimitiveStudy& s, bool table2) {
  std::vector<Formulation> out;
  for (int i = 0; i < s.formulation_size(); ++i) {
    out.push_back(fromProto(static_cast<proto::PrimitiveFormulation>(s.formulation(i))));
  }
  if (out.empty()) {
    if (table2) return {Formulation::kMuelling2013};
    return {Formulation::kIjspeert2002, Formulation::kKober2010, Formulation::kMuelling2013};
  }
  return out;
}

ImitationOptions imitationOptions(const proto::PrimitiveStudy& s, Formulation f) {
  const auto& o = s.primitive();
  ImitationOptions io;
  io.formulation = f;
  io.basis_count = static_cast<int>(o.basis_count());
  io.overlap = o.overlap();
  io.alpha_y = o.alpha_y();
  io.beta_y = o.beta_y();
  io.phase_end = o.phase_end();
  io.substeps = static_cast<int>(o.substeps());
  return io;
}

std::vector<Demo> buildDemos(const proto::PrimitiveStudy& s, const std::vector<Formulation>& forms) {
  const auto& ds = s.demonstration();
  if (ds.count() < 1) throw std::invalid_argument("demonstration.count: expected >= 1, got 0");
  StrokeOptions so;
  so.sample_period_s = ds.sample_period_s();
  so.jitter = ds.jitter();
  so.noise_std_rad = ds.noise_std_rad();
  std::vector<Demo> demos;
  for (uint32_t i = 0; i < ds.count(); ++i) {
    const SyntheticStroke stroke = synthesizeStroke(s.seed(), static_cast<int>(i), so);
    Demonstration rec = stroke.recording;
    rec.velocity.resize(rec.position.rows(), rec.position.cols());
    rec.acceleration.resize(rec.position.rows(), rec.position.cols());
    differentiate(rec.position, rec.sample_period_s, rec.velocity, rec.acceleration);
    const StrokeSegments seg = segmentStroke(rec.velocity, stroke.contact_index);
    const SampleRange hit = seg[Submovement::kHit];
    Demo d;
    d.hit = sliceDemonstration(rec, hit.first, hit.last);
    for (Formulation f : forms) {
      PrimitiveParameters p = imitate(d.hit, imitationOptions(s, f));
      p.name = std::string("hit-") + std::to_string(i) + "-" + formulationName(f);
      p.provenance.set_segment(submovementName(Submovement::kHit));
      p.augmented_state.set_time_to_hit_s(p.duration_s);
      for (int j = 0; j < p.dofs(); ++j) {
        p.augmented_state.add_joint_position_rad(p.goal_position(j));
        p.augmented_state.add_joint_velocity_rad_s(p.goal_velocity(j));
      }
      d.primitive.push_back(std::move(p));
    }
    demos.push_back(std::move(d));
  }
  return demos;
}

double controlPeriod(const proto::PrimitiveStudy& s) {
  const double dt = s.primitive().control_period_s();
  if (dt < 0.0) throw std::invalid_argument("primitive.control_period_s: expected >= 0, got " + fmt(dt));
  return dt > 0.0 ? dt : s.demonstration().sample_period_s();
}

std::vector<double> row(const Eigen::MatrixXd& m, int r) {
  std::vector<double> v(static_cast<size_t>(m.cols()));
  for (Eigen::Index k = 0; k < m.cols(); ++k) v[static_cast<size_t>(k)] = m(r, k);
  return v;
}

void writeJson(const proto::PrimitiveStudyResult& result, const std::string& path) {
  std::string json;
  google::protobuf::util::JsonPrintOptions opt;
  opt.add_whitespace = true;
  opt.preserve_proto_field_names = true;
  if (!google::protobuf::util::MessageToJsonString(result, &json, opt).ok()) {
    throw std::runtime_error(path + ": JSON serialisation failed");
  }
  std::ofstream os(path);
  if (!os) throw std::runtime_error(path + ": cannot open for writing");
  os << json << '\n';
  if (!os) throw std::runtime_error(path + ": write failed");
}

void writeLibraryFiles(const std::vector<Demo>& demos, const std::string& dir,
                       proto::PrimitiveStudyResult& result) {
  std::vector<PrimitiveParameters> all;
  for (const auto& d : demos) all.insert(all.end(), d.primitive.begin(), d.primitive.end());
  const proto::DmpLibrary lib = toProto(all, "hit-primitives");
  writeLibrary(lib, dir + "/library.pb");
  writeLibrary(lib, dir + "/library.pbtxt");
  result.add_file("library.pb");
  result.add_file("library.pbtxt");
}

// Fig. 4 and Fig. 5: the goal-change runs of all formulations on demonstration 0.
void goalChangeStudy(const proto::PrimitiveStudy& s, const std::string& dir,
                     proto::PrimitiveStudyResult& result) {
  const auto forms = formulations(s, false);
  const std::vector<Demo> demos = buildDemos(s, forms);
  const Demo& demo = demos[0];
  const int n = static_cast<int>(demo.hit.position.rows());
  const int pd = static_cast<int>(s.plot_dof());
  if (pd >= n) throw std::invalid_argument("plot_dof: expected < " + std::to_string(n) + ", got " + std::to_string(pd));
  const double dt = controlPeriod(s);
  const bool fig4 = s.kind() == proto::PRIMITIVE_STUDY_FIG4_GOAL_CHANGE;
  result.set_dofs(static_cast<uint32_t>(n));
  result.set_demonstration_duration_s(demo.primitive[0].duration_s);

  const Eigen::VectorXd goal = demo.primitive[0].goal_position.array() + s.goal_shift_rad();
  const Eigen::VectorXd goal_vel = demo.primitive[0].goal_velocity.array() + s.goal_velocity_shift_rad_s();
  if (!(s.change_time_fraction() >= 0.0 && s.change_time_fraction() < 1.0)) {
    throw std::invalid_argument("change_time_fraction: expected in [0, 1), got " + fmt(s.change_time_fraction()));
  }
  const double change_at = s.change_time_fraction() > 0.0 ? s.change_time_fraction() * demo.primitive[0].duration_s : -1.0;
  std::vector<Run> shifted, reproduced;
  for (size_t i = 0; i < forms.size(); ++i) {
    const PrimitiveParameters& p = demo.primitive[i];
    shifted.push_back(execute(p, goal, goal_vel, dt, change_at));
    reproduced.push_back(execute(p, p.goal_position, p.goal_velocity, dt));
    const Run& r = shifted.back();
    const Run& rr = reproduced.back();
    auto* g = result.add_goal_change();
    g->set_formulation(toProto(forms[i]));
    const Eigen::Index last = r.y.cols() - 1;
    double sum_p = 0.0, sum_v = 0.0, max_peak = 0.0, sum_rp = 0.0, sum_rv = 0.0;
    const Eigen::VectorXd rmse = reproductionRmse(p, demo.hit);
    const Eigen::Index rlast = rr.y.cols() - 1;
    // Mülling keeps η from start() through an online change (primitive.h); Ijspeert/Kober
    // recompute it from the new goal (Eq. 6).
    const bool eta_from_demo_goal = change_at > 0.0 && forms[i] == Formulation::kMuelling2013;
    for (int d = 0; d < n; ++d) {
      const double ep = std::abs(r.y(d, last) - goal(d));
      const double ev = std::abs(r.yd(d, last) - goal_vel(d));
      const double rp = std::abs(rr.y(d, rlast) - p.goal_position(d));
      const double rv = std::abs(rr.yd(d, rlast) - p.goal_velocity(d));
      g->add_forcing_scale(forcingScale(forms[i], p.scale_forcing,
                                        eta_from_demo_goal ? p.goal_position(d) : goal(d),
                                        p.start_position(d), p.amplitude(d)));
      g->add_reproduction_position_error_rad(rp);
      g->add_reproduction_velocity_error_rad_s(rv);
      sum_rp += rp;
      sum_rv += rv;
      const double peak = r.ydd.row(d).cwiseAbs().maxCoeff();
      const double peak_change = (r.ydd.row(d) - rr.ydd.row(d)).cwiseAbs().maxCoeff();
      g->add_position_error_rad(ep);
      g->add_velocity_error_rad_s(ev);
      g->add_peak_acceleration_rad_s2(peak);
      g->add_peak_acceleration_change_rad_s2(peak_change);
      g->add_reproduction_peak_acceleration_rad_s2(rr.ydd.row(d).cwiseAbs().maxCoeff());
      g->add_reproduction_rmse_rad(rmse(d));
      sum_p += ep;
      sum_v += ev;
      max_peak = std::max(max_peak, peak);
    }
    g->set_mean_position_error_rad(sum_p / n);
    g->set_mean_velocity_error_rad_s(sum_v / n);
    g->set_mean_reproduction_position_error_rad(sum_rp / n);
    g->set_mean_reproduction_velocity_error_rad_s(sum_rv / n);
    g->set_max_peak_acceleration_rad_s2(max_peak);
    g->set_plot_dof_peak_acceleration_rad_s2(g->peak_acceleration_rad_s2(pd));
  }

  const std::string prefix = fig4 ? "fig4" : "fig5";
  // Per-DoF table.
  {
    Csv csv(dir + "/" + prefix + "_errors.csv");
    csv.cell("formulation").cell("dof").cell("position_error_rad").cell("velocity_error_rad_s")
        .cell("peak_acceleration_rad_s2").cell("peak_acceleration_change_rad_s2")
        .cell("reproduction_peak_acceleration_rad_s2").cell("reproduction_rmse_rad")
        .cell("forcing_scale").cell("reproduction_position_error_rad")
        .cell("reproduction_velocity_error_rad_s").end();
    for (size_t i = 0; i < forms.size(); ++i) {
      const auto& g = result.goal_change(static_cast<int>(i));
      for (int d = 0; d < n; ++d) {
        csv.cell(formulationName(forms[i])).cell(std::to_string(d)).cell(g.position_error_rad(d))
            .cell(g.velocity_error_rad_s(d)).cell(g.peak_acceleration_rad_s2(d))
            .cell(g.peak_acceleration_change_rad_s2(d)).cell(g.reproduction_peak_acceleration_rad_s2(d))
            .cell(g.reproduction_rmse_rad(d)).cell(g.forcing_scale(d))
            .cell(g.reproduction_position_error_rad(d)).cell(g.reproduction_velocity_error_rad_s(d)).end();
      }
      csv.cell(formulationName(forms[i])).cell("mean").cell(g.mean_position_error_rad())
          .cell(g.mean_velocity_error_rad_s()).cell(g.max_peak_acceleration_rad_s2()).cell("").cell("")
          .cell("").cell("").cell(g.mean_reproduction_position_error_rad())
          .cell(g.mean_reproduction_velocity_error_rad_s()).end();
    }
    result.add_file(prefix + "_errors.csv");
  }
  // Trajectories of all DoFs (long format).
  {
    Csv csv(dir + "/" + prefix + "_trajectories.csv");
    csv.cell("formulation").cell("dof").cell("t_s").cell("y_rad").cell("yd_rad_s").cell("ydd_rad_s2").end();
    const double ddt = demo.hit.sample_period_s;
    for (int d = 0; d < n; ++d) {
      for (Eigen::Index k = 0; k < demo.hit.position.cols(); ++k) {
        csv.cell("demonstration").cell(std::to_string(d)).cell(k * ddt).cell(demo.hit.position(d, k))
            .cell(demo.hit.velocity(d, k)).cell(demo.hit.acceleration(d, k)).end();
      }
    }
    for (size_t i = 0; i < forms.size(); ++i) {
      for (int d = 0; d < n; ++d) {
        for (Eigen::Index k = 0; k < shifted[i].y.cols(); ++k) {
          csv.cell(formulationName(forms[i])).cell(std::to_string(d)).cell(shifted[i].t[static_cast<size_t>(k)])
              .cell(shifted[i].y(d, k)).cell(shifted[i].yd(d, k)).cell(shifted[i].ydd(d, k)).end();
        }
      }
    }
    result.add_file(prefix + "_trajectories.csv");
  }
  // Plots of the plot DoF.
  std::vector<double> td;
  for (Eigen::Index k = 0; k < demo.hit.position.cols(); ++k) td.push_back(k * demo.hit.sample_period_s);
  const std::string dof_label = "DoF " + std::to_string(pd) +
                                (change_at > 0.0 ? ", changed at " + shortNum(s.change_time_fraction()) + " T_f" : "");
  const double T = demo.primitive[0].duration_s;
  auto plot = [&](const std::string& file, const std::string& title, const std::string& ylabel,
                  const Eigen::MatrixXd& demo_m, const Eigen::MatrixXd Run::*member, double desired) {
    SvgPlot svg(title, "time [s]", ylabel);
    svg.addSeries("demonstration", td, row(demo_m, pd), true);
    for (size_t i = 0; i < forms.size(); ++i) {
      svg.addSeries(formulationName(forms[i]), shifted[i].t, row(shifted[i].*member, pd));
    }
    if (std::isfinite(desired)) svg.addPoint("desired final state", T, desired);
    svg.write(dir + "/" + file);
    result.add_file(file);
  };
  if (fig4) {
    plot("fig4_position.svg", "Fig. 4: goal shifted by " + shortNum(s.goal_shift_rad()) + " rad, " + dof_label,
         "position [rad]", demo.hit.position, &Run::y, goal(pd));
    plot("fig4_velocity.svg", "Fig. 4: final velocity shifted by " + shortNum(s.goal_velocity_shift_rad_s()) +
         " rad/s, " + dof_label, "velocity [rad/s]", demo.hit.velocity, &Run::yd, goal_vel(pd));
  } else {
    plot("fig5_acceleration.svg", "Fig. 5: acceleration after the goal change, " + dof_label,
         "acceleration [rad/s^2]", demo.hit.acceleration, &Run::ydd, std::nan(""));
  }
  if (s.write_library()) writeLibraryFiles(demos, dir, result);
}

// Table 2: random goal perturbations.
void perturbationStudy(const proto::PrimitiveStudy& s, const std::string& dir,
                       proto::PrimitiveStudyResult& result) {
  proto::PrimitiveStudy cfg = s;
  if (cfg.perturbation_size() == 0) addPaperTable2Configurations(cfg);
  if (cfg.samples_per_configuration() < 2) {
    throw std::invalid_argument("samples_per_configuration: expected >= 2, got " +
                                std::to_string(cfg.samples_per_configuration()));
  }
  const auto forms = formulations(cfg, true);
  const std::vector<Demo> demos = buildDemos(cfg, forms);
  const int n = static_cast<int>(demos[0].hit.position.rows());
  const double dt = controlPeriod(cfg);
  result.set_dofs(static_cast<uint32_t>(n));
  result.set_demonstration_duration_s(demos[0].primitive[0].duration_s);
  const int S = static_cast<int>(cfg.samples_per_configuration());

  Csv samples_csv(dir + "/table2_samples.csv");
  samples_csv.cell("configuration").cell("formulation").cell("sample").cell("demonstration")
      .cell("position_error_rad").cell("velocity_error_rad_s").end();
  SvgPlot cdf_p("Table 2: position error at T_f (empirical CDF)", "mean |y(T_f) - g_f| over DoFs [rad]", "fraction");
  SvgPlot cdf_v("Table 2: velocity error at T_f (empirical CDF)", "mean |yd(T_f) - gd_f| over DoFs [rad/s]", "fraction");
  for (int c = 0; c < cfg.perturbation_size(); ++c) {
    const proto::GoalPerturbation& pc = cfg.perturbation(c);
    if (pc.position_min_rad() > pc.position_max_rad() || pc.velocity_min_rad_s() > pc.velocity_max_rad_s()) {
      throw std::invalid_argument("perturbation[" + std::to_string(c) + "]: expected min <= max");
    }
    // One stream per configuration; draws indexed by (sample, DoF) so configurations and
    // formulations see the same perturbations.
    const CounterRng rng(cfg.seed(), 0x5441424C4532ULL + static_cast<uint64_t>(c));  // "TABLE2"
    for (size_t fi = 0; fi < forms.size(); ++fi) {
      std::vector<double> ep(static_cast<size_t>(S)), ev(static_cast<size_t>(S));
      for (int k = 0; k < S; ++k) {
        const Demo& demo = demos[static_cast<size_t>(k) % demos.size()];
        const PrimitiveParameters& p = demo.primitive[fi];
        Eigen::VectorXd goal = p.goal_position, goal_vel = p.goal_velocity;
        for (int d = 0; d < n; ++d) {
          const auto base = (static_cast<uint64_t>(k) * static_cast<uint64_t>(n) + static_cast<uint64_t>(d)) * 2;
          goal(d) += rng.uniform(base, pc.position_min_rad(), pc.position_max_rad());
          goal_vel(d) += rng.uniform(base + 1, pc.velocity_min_rad_s(), pc.velocity_max_rad_s());
        }
        const Run r = execute(p, goal, goal_vel, dt);
        const Eigen::Index last = r.y.cols() - 1;
        ep[static_cast<size_t>(k)] = (r.y.col(last) - goal).cwiseAbs().mean();
        ev[static_cast<size_t>(k)] = (r.yd.col(last) - goal_vel).cwiseAbs().mean();
        samples_csv.cell(pc.name()).cell(formulationName(forms[fi])).cell(std::to_string(k))
            .cell(std::to_string(static_cast<size_t>(k) % demos.size())).cell(ep[static_cast<size_t>(k)])
            .cell(ev[static_cast<size_t>(k)]).end();
      }
      auto stats = [&](const std::vector<double>& v, double& mean, double& stddev) {
        double sum = 0.0;
        for (double x : v) sum += x;
        mean = sum / static_cast<double>(v.size());
        double ss = 0.0;
        for (double x : v) ss += (x - mean) * (x - mean);
        stddev = std::sqrt(ss / static_cast<double>(v.size() - 1));
      };
      auto* pr = result.add_perturbation();
      *pr->mutable_configuration() = pc;
      pr->set_formulation(toProto(forms[fi]));
      pr->set_samples(static_cast<uint32_t>(S));
      double m = 0, sd = 0;
      stats(ep, m, sd);
      pr->set_position_error_mean_rad(m);
      pr->set_position_error_std_rad(sd);
      stats(ev, m, sd);
      pr->set_velocity_error_mean_rad_s(m);
      pr->set_velocity_error_std_rad_s(sd);
      if (fi + 1 == forms.size() || forms.size() == 1) {
        std::vector<double> frac;
        for (int k = 0; k < S; ++k) frac.push_back((k + 1.0) / S);
        std::sort(ep.begin(), ep.end());
        std::sort(ev.begin(), ev.end());
        const std::string label = pc.name() + " (" + formulationName(forms[fi]) + ")";
        cdf_p.addSeries(label, ep, frac);
        cdf_v.addSeries(label, ev, frac);
      }
    }
  }
  result.add_file("table2_samples.csv");
  {
    Csv csv(dir + "/table2.csv");
    csv.cell("configuration").cell("formulation").cell("position_min_rad").cell("position_max_rad")
        .cell("velocity_min_rad_s").cell("velocity_max_rad_s").cell("samples")
        .cell("position_error_mean_rad").cell("position_error_std_rad").cell("velocity_error_mean_rad_s")
        .cell("velocity_error_std_rad_s").cell("paper_position_error_mean_rad")
        .cell("paper_position_error_std_rad").cell("paper_velocity_error_mean_rad_s")
        .cell("paper_velocity_error_std_rad_s").end();
    for (const auto& pr : result.perturbation()) {
      const auto& pc = pr.configuration();
      csv.cell(pc.name()).cell(formulationName(fromProto(pr.formulation()))).cell(pc.position_min_rad())
          .cell(pc.position_max_rad()).cell(pc.velocity_min_rad_s()).cell(pc.velocity_max_rad_s())
          .cell(std::to_string(pr.samples())).cell(pr.position_error_mean_rad()).cell(pr.position_error_std_rad())
          .cell(pr.velocity_error_mean_rad_s()).cell(pr.velocity_error_std_rad_s())
          .cell(pc.paper_position_error_mean_rad()).cell(pc.paper_position_error_std_rad())
          .cell(pc.paper_velocity_error_mean_rad_s()).cell(pc.paper_velocity_error_std_rad_s()).end();
    }
    result.add_file("table2.csv");
  }
  cdf_p.write(dir + "/table2_position_cdf.svg");
  cdf_v.write(dir + "/table2_velocity_cdf.svg");
  result.add_file("table2_position_cdf.svg");
  result.add_file("table2_velocity_cdf.svg");
  if (cfg.write_library()) writeLibraryFiles(demos, dir, result);
}

}  // namespace

void addPaperTable2Configurations(proto::PrimitiveStudy& study) {
  struct Row { const char* name; double p0, p1, v0, v1, pm, ps, vm, vs; };
  const Row rows[] = {
      {"pos2", -2.0, 2.0, 0.0, 0.0, 0.0054, 0.0056, 0.1695, 0.2323},
      {"pos1", -1.0, 1.0, 0.0, 0.0, 0.0035, 0.0030, 0.0929, 0.1083},
      {"vel2", 0.0, 0.0, -2.0, 2.0, 0.0031, 0.0024, 0.0597, 0.0701},
      {"vel1", 0.0, 0.0, -1.0, 1.0, 0.0028, 0.0024, 0.0566, 0.0706},
      {"pos1_vel2", -1.0, 1.0, -2.0, 2.0, 0.0036, 0.0031, 0.0950, 0.0944},
  };
  for (const Row& r : rows) {
    auto* p = study.add_perturbation();
    p->set_name(r.name);
    p->set_position_min_rad(r.p0);
    p->set_position_max_rad(r.p1);
    p->set_velocity_min_rad_s(r.v0);
    p->set_velocity_max_rad_s(r.v1);
    p->set_paper_position_error_mean_rad(r.pm);
    p->set_paper_position_error_std_rad(r.ps);
    p->set_paper_velocity_error_mean_rad_s(r.vm);
    p->set_paper_velocity_error_std_rad_s(r.vs);
  }
}

proto::PrimitiveStudyResult runPrimitiveStudy(const proto::PrimitiveStudy& study, const std::string& out_dir) {
  proto::PrimitiveStudyResult result;
  result.set_name(study.name());
  result.set_kind(study.kind());
  result.set_seed(study.seed());
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create directory: " + ec.message());
  switch (study.kind()) {
    case proto::PRIMITIVE_STUDY_FIG4_GOAL_CHANGE:
    case proto::PRIMITIVE_STUDY_FIG5_ACCELERATION:
      goalChangeStudy(study, out_dir, result);
      break;
    case proto::PRIMITIVE_STUDY_TABLE2_PERTURBATION:
      perturbationStudy(study, out_dir, result);
      break;
    default:
      throw std::invalid_argument("PrimitiveStudy.kind: expected FIG4_GOAL_CHANGE, FIG5_ACCELERATION or "
                                  "TABLE2_PERTURBATION, got " + std::to_string(static_cast<int>(study.kind())));
  }
  result.add_file("result.json");
  writeJson(result, out_dir + "/result.json");
  return result;
}

}  // namespace ttsim::primitives
