#include "model/model_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include <toml++/toml.h>

#include "common/data_files.hpp"
#include "common/sha256.hpp"
#include "equilibrium/table_file.hpp"
#include "common/domain.hpp"
#include "common/errors.hpp"

namespace elbow::model {
namespace {

// One TOML table being read: every key must be consumed exactly once, values are
// range-checked, and each read appends the value to the canonical rendering.
class Section {
 public:
  Section(const toml::table& table, std::string name, std::string source, std::string& canonical)
      : table_(table), name_(std::move(name)), source_(std::move(source)), canonical_(canonical) {
    canonical_ += "[" + name_ + "]\n";
  }

  double number(const std::string& key, double lo, double hi) {
    const toml::node& n = require(key);
    double v;
    if (const auto* f = n.as_floating_point()) v = f->get();
    else if (const auto* i = n.as_integer()) v = double(i->get());
    else fail(key, "expected a number");
    check_range(key, v, lo, hi);
    emit(key, format(v));
    return v;
  }

  int integer(const std::string& key, int lo, int hi) {
    const auto* i = require(key).as_integer();
    if (!i) fail(key, "expected an integer");
    const long long v = i->get();
    if (v < lo || v > hi) fail(key, "must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
    emit(key, std::to_string(v));
    return int(v);
  }

  std::vector<int> integers(const std::string& key, int lo, int hi) {
    const auto* a = require(key).as_array();
    if (!a || a->empty()) fail(key, "expected a non-empty array of integers");
    std::vector<int> out;
    std::string text = "[";
    for (std::size_t k = 0; k < a->size(); ++k) {
      const auto* i = a->get(k)->as_integer();
      if (!i) fail(key, "expected a non-empty array of integers");
      const long long v = i->get();
      if (v < lo || v > hi)
        fail(key, "entries must be in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + std::to_string(v));
      out.push_back(int(v));
      text += (k ? ", " : "") + std::to_string(v);
    }
    emit(key, text + "]");
    return out;
  }

  bool boolean(const std::string& key) {
    const auto* b = require(key).as_boolean();
    if (!b) fail(key, "expected true or false");
    emit(key, b->get() ? "true" : "false");
    return b->get();
  }

  std::string choice(const std::string& key, const std::set<std::string>& allowed) {
    const auto* s = require(key).as_string();
    if (!s) fail(key, "expected a string");
    if (!allowed.count(s->get())) {
      std::string list;
      for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(key, "must be one of " + list + ", got '" + s->get() + "'");
    }
    emit(key, "\"" + s->get() + "\"");
    return s->get();
  }

  template <int N>
  std::array<double, N> numbers(const std::string& key, double lo, double hi) {
    const auto* a = require(key).as_array();
    if (!a || int(a->size()) != N) fail(key, "expected an array of " + std::to_string(N) + " numbers");
    std::array<double, N> out;
    std::string text = "[";
    for (int k = 0; k < N; ++k) {
      const toml::node& n = *a->get(k);
      if (const auto* f = n.as_floating_point()) out[k] = f->get();
      else if (const auto* i = n.as_integer()) out[k] = double(i->get());
      else fail(key, "expected an array of " + std::to_string(N) + " numbers");
      check_range(key, out[k], lo, hi);
      text += (k ? ", " : "") + format(out[k]);
    }
    emit(key, text + "]");
    return out;
  }

  Vec3 point(const std::string& key) {
    const auto a = numbers<3>(key, -1000.0, 1000.0);
    return {a[0], a[1], a[2]};
  }

  std::array<int, 3> cells(const std::string& key) {
    const auto a = numbers<3>(key, 1, 64);
    std::array<int, 3> c;
    for (int k = 0; k < 3; ++k) {
      if (a[k] != std::floor(a[k])) fail(key, "expected whole numbers of elements");
      c[k] = int(a[k]);
    }
    if (c[0] * c[1] * c[2] > eq::kMaxMuscleElements)
      fail(key, "more than " + std::to_string(eq::kMaxMuscleElements) + " elements per muscle");
    return c;
  }

  bool has(const std::string& key) const { return table_.get(key) != nullptr; }

  const toml::table& sub(const std::string& key) {
    const auto* t = require(key).as_table();
    if (!t) fail(key, "expected a table");
    return *t;
  }

  // Every key of the table must have been read.
  void finish() const {
    for (const auto& [k, v] : table_) {
      (void)v;
      if (!used_.count(std::string(k.str())))
        throw InputError(source_ + ": [" + name_ + "] unknown key '" + std::string(k.str()) + "'");
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& why) const {
    throw InputError(source_ + ": [" + name_ + "] key '" + key + "': " + why);
  }

 private:
  const toml::node& require(const std::string& key) {
    const toml::node* n = table_.get(key);
    if (!n) fail(key, "missing");
    used_.insert(key);
    return *n;
  }
  void check_range(const std::string& key, double v, double lo, double hi) const {
    if (!std::isfinite(v) || v < lo || v > hi)
      fail(key, "must be a finite number in [" + format(lo) + ", " + format(hi) + "], got " + format(v));
  }
  static std::string format(double v) {
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    return buf;
  }
  void emit(const std::string& key, const std::string& value) { canonical_ += key + " = " + value + "\n"; }

  const toml::table& table_;
  std::string name_, source_;
  std::string& canonical_;
  std::set<std::string> used_;
};

fe::MuscleParams read_material(Section& s) {
  fe::MuscleParams m;
  m.c1_M_MPa = s.number("c1_M_MPa", 0.0, 1e3);
  m.c2_M_MPa = s.number("c2_M_MPa", 0.0, 1e3);
  m.c3_M_MPa = s.number("c3_M_MPa", 0.0, 1e3);
  m.c4_M = s.number("c4_M", 1e-6, 200.0);
  m.c1_T_MPa = s.number("c1_T_MPa", 0.0, 1e3);
  m.c2_T_MPa = s.number("c2_T_MPa", 0.0, 1e3);
  m.c3_T_MPa = s.number("c3_T_MPa", 0.0, 1e3);
  m.c4_T = s.number("c4_T", 1e-6, 200.0);
  m.dW_asc = s.number("dW_asc", 1e-6, 10.0);
  m.dW_desc = s.number("dW_desc", 1e-6, 10.0);
  m.nu_asc = s.number("nu_asc", 1e-6, 100.0);
  m.nu_desc = s.number("nu_desc", 1e-6, 100.0);
  m.lambda_opt = s.number("lambda_opt", 0.1, 10.0);
  m.S_max_MPa = s.number("S_max_MPa", 0.0, 100.0);
  // docs/model.md §4: fibres may start slack in the stress-free mesh, never pre-stretched.
  if (s.has("lambda_pre"))
    s.fail("lambda_pre", "is no longer a key: each muscle is meshed stress-free at [<muscle>.geometry] "
                         "stress_free_angle_deg, with fibre_slack in [0.8, 1] (docs/model.md §4)");
  m.fibre_slack_M = s.number("fibre_slack", 0.8, 1.0);
  m.connective_share_M = s.number("connective_tissue_share", 0.0, 0.9);
  s.finish();
  m.validate();
  return m;
}

MuscleGeometry read_geometry(Section& s) {
  MuscleGeometry g;
  g.origin_mm = s.point("origin_mm");
  g.insertion_mm = s.point("insertion_mm");
  g.belly_control_mm = s.point("belly_control_mm");
  g.stress_free_angle_deg = s.number("stress_free_angle_deg", kThetaMin_deg, kThetaMax_deg);
  g.belly_half_axes_mm = s.numbers<2>("belly_half_axes_mm", 0.5, 100.0);
  g.tendon_half_axes_mm = s.numbers<2>("tendon_half_axes_mm", 0.5, 100.0);
  g.origin_tendon_fraction = s.number("origin_tendon_fraction", 0.0, 0.5);
  g.insertion_tendon_fraction = s.number("insertion_tendon_fraction", 0.0, 0.5);
  g.transition_fraction = s.number("transition_fraction", 0.0, 0.5);
  g.head_split_fraction = s.number("head_split_fraction", 0.0, 0.6);
  g.aponeurosis = s.boolean("aponeurosis");
  g.pennation_deg = s.number("pennation_deg", -45.0, 45.0);
  g.cells = s.cells("cells");
  // Optional, so that model files (and tables' stored models) from before it still parse with
  // their old meaning, canonical text and hash.
  if (s.has("tissue_zones"))
    g.tissue_zones = s.choice("tissue_zones", {"element-centres", "gauss-points"}) == "gauss-points"
                         ? TissueZones::gauss_points
                         : TissueZones::element_centres;
  // Optional like tissue_zones: absent keeps older files' meaning, canonical text and hash.
  if (s.has("cells_along_zones")) g.cells_along_zones = s.integers("cells_along_zones", 1, 64);
  s.finish();
  if (g.origin_tendon_fraction + g.insertion_tendon_fraction + 2 * g.transition_fraction >= 1.0)
    s.fail("transition_fraction", "tendon and transition zones leave no muscle belly");
  if (g.tissue_zones == TissueZones::element_centres && (g.head_split_fraction > 0 || g.aponeurosis) &&
      g.cells[0] % 2 == 0)
    s.fail("cells", "heads with fat between them and the aponeurosis need an odd element count across");
  if ((g.insertion_mm - g.origin_mm).norm() < 10.0) s.fail("insertion_mm", "less than 10 mm from the origin");
  if (!g.cells_along_zones.empty()) {
    const std::string why = cells_along_zones_error(g);
    if (!why.empty()) s.fail("cells_along_zones", why);
  }
  return g;
}

LineOfAction read_line_of_action(Section& s) {
  LineOfAction l;
  if (s.has("humerus_via_mm")) l.humerus_via_mm = s.point("humerus_via_mm");
  // A cylinder needs both keys: either one alone reads the other, which then reports itself missing.
  if (s.has("wrap_centre_mm") || s.has("wrap_radius_mm")) {
    const auto c = s.numbers<2>("wrap_centre_mm", -200.0, 200.0);
    l.wrap = WrapCylinder{{c[0], c[1]}, s.number("wrap_radius_mm", 0.5, 100.0)};
  }
  if (s.has("forearm_via_mm")) l.forearm_via_mm = s.point("forearm_via_mm");
  s.finish();
  return l;
}

MuscleConfig read_muscle(const toml::table& root, const std::string& name, const std::string& source,
                         std::string& canonical) {
  const toml::node* n = root.get(name);
  if (!n || !n->as_table()) throw InputError(source + ": missing table [" + name + "]");
  const toml::table& t = *n->as_table();
  Section s(t, name, source, canonical);
  MuscleConfig m;
  Section ms(s.sub("material"), name + ".material", source, canonical);
  m.material = read_material(ms);
  Section gs(s.sub("geometry"), name + ".geometry", source, canonical);
  m.geometry = read_geometry(gs);
  if (s.has("line_of_action")) {  // optional: without it the lever arm is the straight centroid line
    Section ls(s.sub("line_of_action"), name + ".line_of_action", source, canonical);
    m.line_of_action = read_line_of_action(ls);
  }
  s.finish();
  return m;
}

}  // namespace

const MuscleConfig& ModelConfig::muscle(const std::string& name) const {
  return muscle_index(name) == 0 ? biceps : triceps;
}

std::vector<double> zone_segments(const MuscleGeometry& g) {
  const double a = g.origin_tendon_fraction, b = 1.0 - g.insertion_tendon_fraction, t = g.transition_fraction;
  std::vector<double> s{0.0, a, a + t, b - t, b, 1.0};
  if (g.head_split_fraction > 0.0) s.push_back(g.head_split_fraction);
  std::sort(s.begin(), s.end());
  // Zones of no length (no tendon, no transition) are not segments.
  s.erase(std::unique(s.begin(), s.end(), [](double x, double y) { return y - x < 1e-9; }), s.end());
  return s;
}

std::string cells_along_zones_error(const MuscleGeometry& g) {
  if (g.cells_along_zones.empty()) return "";
  const std::size_t n_segments = zone_segments(g).size() - 1;
  if (g.cells_along_zones.size() != n_segments)
    return "expected " + std::to_string(n_segments) +
           " counts, one per zone segment along the body (tendon, transition, fat end, belly, transition, tendon "
           "boundaries from the origin), got " + std::to_string(g.cells_along_zones.size());
  int sum = 0;
  for (int n : g.cells_along_zones) {
    if (n < 1) return "every zone segment needs at least one element";
    sum += n;
  }
  if (sum != g.cells[2])
    return "the counts sum to " + std::to_string(sum) + ", but cells has " + std::to_string(g.cells[2]) + " along";
  return "";
}

LoadedModel parse_model_text(const std::string& text, const std::string& source) {
  toml::table root;
  try {
    root = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(source + ":" + std::to_string(b.line) + ":" + std::to_string(b.column) + ": " +
                     std::string(e.description()));
  }
  LoadedModel out;
  out.text = text;
  std::string& canon = out.canonical;
  ModelConfig& c = out.config;
  for (const auto& [k, v] : root) {
    (void)v;
    static const std::set<std::string> known{"model", "humerus", "contact", "solver", "biceps", "triceps"};
    if (!known.count(std::string(k.str()))) throw InputError(source + ": unknown table [" + std::string(k.str()) + "]");
  }
  const auto table = [&](const std::string& name) -> const toml::table& {
    const toml::node* n = root.get(name);
    if (!n || !n->as_table()) throw InputError(source + ": missing table [" + name + "]");
    return *n->as_table();
  };
  {
    Section s(table("model"), "model", source, canon);
    c.reference_angle_deg = s.number("reference_angle_deg", kThetaMin_deg, kThetaMax_deg);
    c.forearm_length_mm = s.number("forearm_length_mm", 50.0, 1000.0);
    c.lever_arm_source = s.choice("lever_arm_source", {"model-geometry", "paper-polynomial"}) == "model-geometry"
                             ? LeverArmSource::model_geometry
                             : LeverArmSource::paper_polynomial;
    s.finish();
  }
  {
    Section s(table("humerus"), "humerus", source, canon);
    fe::HumerusParams& h = c.humerus;
    h.shaft_radius_mm = s.number("shaft_radius_mm", 1.0, 50.0);
    h.shaft_bottom_z_mm = s.number("shaft_bottom_z_mm", -50.0, 200.0);
    h.shaft_top_z_mm = s.number("shaft_top_z_mm", 50.0, 500.0);
    h.articular_radius_mm = s.number("articular_radius_mm", 1.0, 50.0);
    h.articular_half_length_mm = s.number("articular_half_length_mm", 1.0, 100.0);
    h.epicondyles = s.boolean("epicondyles");
    h.epicondyle_half_width_mm = s.number("epicondyle_half_width_mm", 1.0, 100.0);
    h.epicondyle_radius_mm = s.number("epicondyle_radius_mm", 0.5, 50.0);
    h.blend_mm = s.number("blend_mm", 0.1, 50.0);
    s.finish();
    try {
      h.validate();
    } catch (const InputError& e) {
      throw InputError(source + ": [humerus] " + e.what());
    }
  }
  {
    Section s(table("contact"), "contact", source, canon);
    c.contact.enabled = s.boolean("enabled");
    c.contact.penalty_N_per_mm3 = s.number("penalty_N_per_mm3", 1e-3, 1e6);
    // Optional, so that model files (and tables' stored models) from before it still parse;
    // absent means 0, the paper's law, and leaves the canonical text and hash as they were.
    c.contact.onset_mm = s.has("onset_mm") ? s.number("onset_mm", 0.0, 1.0) : 0.0;
    s.finish();
  }
  {
    Section s(table("solver"), "solver", source, canon);
    fe::NewtonOptions& n = c.solver.newton;
    n.max_iterations = s.integer("newton_max_iterations", 1, 200);
    n.atol_force_N = s.number("atol_force_N", 1e-14, 1.0);
    n.rtol_force = s.number("rtol_force", 0.0, 1e-2);
    n.rtol_volume = s.number("rtol_volume", 1e-16, 1e-2);
    n.tol_update_mm = s.number("tol_update_mm", 1e-14, 1.0);
    n.max_line_search = s.integer("max_line_search", 0, 30);
    n.max_cutbacks = s.integer("max_cutbacks", 0, 30);
    c.solver.max_theta_step_deg = s.number("max_theta_step_deg", 0.1, 140.0);
    c.solver.max_alpha_step = s.number("max_alpha_step", 0.01, 1.0);
    s.finish();
  }
  c.biceps = read_muscle(root, "biceps", source, canon);
  c.triceps = read_muscle(root, "triceps", source, canon);
  out.sha256 = sha256_hex(canon);
  return out;
}

std::string read_model_file(const std::string& path) {
  // A directory, a device (/dev/zero) or a huge file is never a model: refuse before reading.
  constexpr std::uintmax_t kMaxModelFileBytes = 1 << 20;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) throw InputError(path + ": not a regular file (or missing)");
  if (std::filesystem::file_size(path, ec) > kMaxModelFileBytes)
    throw InputError(path + ": model file is larger than 1 MB");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read model file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}


std::string default_model_path() { return shipped_file(kDefaultModelFile); }

}  // namespace elbow::model
