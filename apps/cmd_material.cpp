// `elbow material`: uniaxial fibre-direction Cauchy stress of the 3D mixture law (docs/model.md §3),
// one stretch or a range (the data of the paper's Fig. 1).
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"
#include "fe_core/material.hpp"

namespace elbow::app {
namespace {

struct MaterialOptions {
  std::string muscle;
  std::string gamma_m = "1";
  std::string gamma_st = "0";
  std::string alpha = "0";
  std::string stretch;
  bool json = false;
};

// Every number is parsed here rather than by CLI11 so that "nan", "inf", trailing junk and
// out-of-range values all end as one-line InputErrors naming the option.
double parse_number(const std::string& text, const char* option) {
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (text.empty() || end == begin || *end != '\0' || errno == ERANGE || !std::isfinite(v)) {
    throw elbow::InputError(std::string(option) + ": not a finite number: '" + text + "'");
  }
  return v;
}

double parse_unit_interval(const std::string& text, const char* option) {
  const double v = parse_number(text, option);
  if (v < 0.0 || v > 1.0) throw elbow::InputError(std::string(option) + ": must be in [0, 1] (got " + text + ")");
  return v;
}

// The law's domain for this command (docs/material.md): beyond it the passive term's L^c4
// overflows and the stress is inf - inf; muscles live well inside [0.5, 2].
constexpr double kMinStretch = 0.05, kMaxStretch = 10.0;

double parse_stretch_value(const std::string& text, const char* what) {
  const double v = parse_number(text, what);
  if (v <= 0.0) throw elbow::InputError(std::string(what) + ": stretch must be > 0 (got " + text + ")");
  if (v < kMinStretch || v > kMaxStretch)
    throw elbow::InputError(std::string(what) + ": stretch must be in [0.05, 10], the law's domain (got " + text + ")");
  return v;
}

// "L" or "A:B:STEP" (inclusive of B). Rows are A + i·STEP, the count is rounded with a
// relative guard so that 0.6:1.8:0.01 gives 121 rows despite 1.2/0.01 = 119.99999999999999.
std::vector<double> parse_stretches(const std::string& text) {
  const auto c1 = text.find(':');
  if (c1 == std::string::npos) return {parse_stretch_value(text, "--stretch")};
  const auto c2 = text.find(':', c1 + 1);
  if (c2 == std::string::npos || text.find(':', c2 + 1) != std::string::npos) {
    throw elbow::InputError("--stretch: a range must be A:B:STEP (got '" + text + "')");
  }
  const double a = parse_stretch_value(text.substr(0, c1), "--stretch range start");
  const double b = parse_stretch_value(text.substr(c1 + 1, c2 - c1 - 1), "--stretch range end");
  const double step = parse_number(text.substr(c2 + 1), "--stretch range step");
  if (step <= 0.0) throw elbow::InputError("--stretch: range STEP must be > 0 (got '" + text + "')");
  if (b < a) throw elbow::InputError("--stretch: range end B must be >= start A (got '" + text + "')");
  constexpr double kMaxRows = 1e6;
  const double span = (b - a) / step;
  if (span + 1.0 > kMaxRows) throw elbow::InputError("--stretch: range has more than 1e6 rows (got '" + text + "')");
  const long n = static_cast<long>(std::floor(span + 1e-9)) + 1;
  std::vector<double> out;
  out.reserve(static_cast<std::size_t>(n));
  for (long i = 0; i < n; ++i) out.push_back(a + static_cast<double>(i) * step);
  if (std::abs(out.back() - b) <= 1e-9 * step) out.back() = b;  // print the end point exactly
  return out;
}

nlohmann::json to_json(const fe::UniaxialStress& u, const std::string& muscle, double alpha, double gamma_m,
                       int gamma_st) {
  return nlohmann::json{{"muscle", muscle},
                        {"alpha", alpha},
                        {"gamma_m", gamma_m},
                        {"gamma_st", gamma_st},
                        {"stretch", u.stretch},
                        {"sigma_iso_MPa", u.sigma_iso_MPa},
                        {"sigma_passive_MPa", u.sigma_passive_MPa},
                        {"sigma_active_MPa", u.sigma_active_MPa},
                        {"sigma_total_MPa", u.sigma_total_MPa}};
}

void run_material(const MaterialOptions& o) {
  const fe::MuscleParams params =
      elbow::muscle_index(o.muscle, "--muscle") == 0 ? fe::MuscleParams::biceps() : fe::MuscleParams::triceps();
  fe::TissuePoint point;
  point.gamma_M = parse_unit_interval(o.gamma_m, "--gamma-m");
  const double gst = parse_number(o.gamma_st, "--gamma-st");
  if (gst != 0.0 && gst != 1.0) throw elbow::InputError("--gamma-st: must be 0 or 1 (got " + o.gamma_st + ")");
  point.gamma_ST = static_cast<int>(gst);
  const double alpha = parse_unit_interval(o.alpha, "--alpha");
  const std::vector<double> stretches = parse_stretches(o.stretch);
  const bool is_range = o.stretch.find(':') != std::string::npos;

  const fe::MuscleLaw law(params, alpha);
  if (o.json) {
    nlohmann::json out;
    if (is_range) {
      out = nlohmann::json::array();
      for (double L : stretches) out.push_back(to_json(fe::uniaxial_fibre_stress(law, point, L), o.muscle, alpha,
                                                       point.gamma_M, point.gamma_ST));
    } else {
      out = to_json(fe::uniaxial_fibre_stress(law, point, stretches.front()), o.muscle, alpha, point.gamma_M,
                    point.gamma_ST);
    }
    std::cout << out.dump(2) << '\n';
  } else if (is_range) {
    std::printf("stretch,sigma_iso_MPa,sigma_passive_MPa,sigma_active_MPa,sigma_total_MPa\n");
    for (double L : stretches) {
      const fe::UniaxialStress u = fe::uniaxial_fibre_stress(law, point, L);
      std::printf("%.10g,%.12e,%.12e,%.12e,%.12e\n", u.stretch, u.sigma_iso_MPa, u.sigma_passive_MPa,
                  u.sigma_active_MPa, u.sigma_total_MPa);
    }
  } else {
    const fe::UniaxialStress u = fe::uniaxial_fibre_stress(law, point, stretches.front());
    std::printf(
        "%s uniaxial fibre stress at stretch %.10g (gamma_m %g, gamma_st %d, alpha %g): "
        "iso %.6e MPa, passive %.6e MPa, active %.6e MPa, total %.6e MPa\n",
        o.muscle.c_str(), u.stretch, point.gamma_M, point.gamma_ST, alpha, u.sigma_iso_MPa, u.sigma_passive_MPa,
        u.sigma_active_MPa, u.sigma_total_MPa);
  }
}

}  // namespace

void register_material_command(CLI::App& app) {
  auto opts = std::make_shared<MaterialOptions>();
  CLI::App* sub = app.add_subcommand(
      "material", "Uniaxial Cauchy stress along the fibre (laterally free, incompressible) from the 3D law");
  sub->add_option("--muscle", opts->muscle, "biceps or triceps (Table 1 parameters)")->required();
  sub->add_option("--gamma-m", opts->gamma_m, "muscle fraction gamma^M in [0,1] (1 muscle, 0 tendon; default 1)");
  sub->add_option("--gamma-st", opts->gamma_st, "1 for other isotropic soft tissue (fat), else 0 (default 0)");
  sub->add_option("--alpha", opts->alpha, "activation in [0,1] (default 0)");
  sub->add_option("--stretch", opts->stretch, "fibre stretch L > 0, or a range A:B:STEP (CSV, inclusive of B)")
      ->required();
  sub->add_flag("--json", opts->json, "print JSON (an array of rows for a range)");
  sub->callback([opts]() { run_material(*opts); });
}

}  // namespace elbow::app
