// The compiled part of the Python package elbow (pybind11, the only translation unit that
// includes it): force tables (equilibrium/table_file.hpp), the engine with live-FE fallback
// (app::SolveBackend), a vectorised forward solve, and one FE state of a muscle
// (app::solve_muscle_force). Results are the CLI's JSON (eq::answer_to_json) as
// elbow.Result objects (elbow/_result.py). docs/python.md is the reference.
#include <cmath>
#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "apps/force_setup.hpp"
#include "apps/muscle_force.hpp"
#include "apps/solve_backend.hpp"
#include "common/domain.hpp"
#include "equilibrium/answer_json.hpp"
#include "equilibrium/predictor_corrector.hpp"
#include "common/errors.hpp"

namespace py = pybind11;

namespace elbow::python {
namespace {

using eq::Answer;
using eq::SolveOptions;

// ---------------------------------------------------------------------------------------
// Results and errors

py::object result_module() { return py::module_::import("elbow._result"); }

py::object json_to_python(const nlohmann::json& j) {
  using T = nlohmann::json::value_t;
  switch (j.type()) {
    case T::object: {
      py::dict d;
      for (const auto& [k, v] : j.items()) d[py::str(k)] = json_to_python(v);
      return d;
    }
    case T::array: {
      py::list l;
      for (const auto& v : j) l.append(json_to_python(v));
      return l;
    }
    case T::string: return py::str(j.get<std::string>());
    case T::boolean: return py::bool_(j.get<bool>());
    case T::number_integer: return py::int_(j.get<std::int64_t>());
    case T::number_unsigned: return py::int_(j.get<std::uint64_t>());
    case T::number_float: return py::float_(j.get<double>());
    default: return py::none();
  }
}

py::object make_result(const py::dict& fields) { return result_module().attr("Result")(fields); }
py::object make_result(const Answer& a) { return make_result(json_to_python(eq::answer_to_json(a))); }

// Raises elbow.NotConverged(message, result); result None when there is no partial answer.
[[noreturn]] void raise_not_converged(const std::string& message, py::object result) {
  py::object cls = result_module().attr("NotConverged");
  PyErr_SetObject(cls.ptr(), cls(message, result).ptr());
  throw py::error_already_set();
}

// The CLI's verdict on one answer (apps/cmd_solve.cpp, Engine::finish): not converged, or
// converged on untrusted data without allow_untrusted, is an error that carries the answer.
void check_answer(const Answer& a, bool allow_untrusted) {
  if (!a.converged)
    raise_not_converged(eq::scenario_name(a.scenario) + " (" + a.method + "): " + a.message, make_result(a));
  if (!a.trusted && !allow_untrusted)
    raise_not_converged(eq::scenario_name(a.scenario) + " answer relies on untrusted table data (outside the grid, "
                        "a non-converged node in the stencil, or a model hash mismatch) and no live FE model falls "
                        "back there (give model=FILE.toml with live_fallback=True, or allow_untrusted=True)",
                        make_result(a));
}

std::string path_string(const py::handle& path) { return py::str(py::module_::import("os").attr("fspath")(path)); }

double finite_number(py::handle v, const char* name) {
  double x = 0.0;
  try {
    x = py::cast<double>(v);
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + ": expected a number, got " + std::string(py::str(v.get_type())));
  }
  if (!std::isfinite(x)) throw InputError(std::string(name) + " = " + std::to_string(x) + " is not a finite number");
  return x;
}

template <typename T>
T cast_keyword(py::handle v, const char* name, const char* expected) {
  try {
    return py::cast<T>(v);
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(name) + ": expected " + expected + ", got " + std::string(py::str(v.get_type())));
  }
}

// ---------------------------------------------------------------------------------------
// Solve keywords: this one list is what every solve accepts, parses and documents.

struct SolveKeyword {
  const char* name;
  const char* doc;
  void (*apply)(SolveOptions& o, py::handle value);  // value is never None (None keeps the default)
};

const SolveKeyword kSolveKeywords[] = {
    {"method", "\"newton\" (default) | \"secant\" | \"brent\" | \"praxis\" | \"interp\"",
     [](SolveOptions& o, py::handle v) { o.method = eq::parse_method(cast_keyword<std::string>(v, "method", "a str")); }},
    {"theta0", "start angle, deg (newton; brent and praxis take the bracket nearest it); the secant's auxiliary point theta(0); default 60",
     [](SolveOptions& o, py::handle v) { o.theta0_deg = finite_number(v, "theta0"); }},
    {"theta1", "the secant's first iterate theta(1), deg; default theta0 + 1",
     [](SolveOptions& o, py::handle v) { o.theta1_deg = finite_number(v, "theta1"); }},
    {"alpha1", "inverse: first iterate of the solved activation; default 0.5",
     [](SolveOptions& o, py::handle v) { o.alpha1 = finite_number(v, "alpha1"); }},
    {"tol", "stop when |M| <= tol, N*mm; default 1e-5 (paper eq. 34), 1e-3 on a live engine",
     [](SolveOptions& o, py::handle v) { o.tol_Nmm = finite_number(v, "tol"); }},
    {"max_iterations", "iteration limit; default 100",
     [](SolveOptions& o, py::handle v) { o.max_iterations = cast_keyword<int>(v, "max_iterations", "an int"); }},
    {"history", "per-iteration x, forces, M and slope (the paper's Tables 2-5 columns); default False",
     [](SolveOptions& o, py::handle v) { o.history = cast_keyword<bool>(v, "history", "a bool"); }},
    {"allow_untrusted", "answer from untrusted table data, marked trusted=False; default False",
     [](SolveOptions& o, py::handle v) { o.allow_untrusted = cast_keyword<bool>(v, "allow_untrusted", "a bool"); }},
    {"moment", "\"lever-arm\" (default, the paper's B l_B + T l_T + F l_F) | \"continuum\" (the FE model's hinge moments)",
     [](SolveOptions& o, py::handle v) { o.moment = eq::parse_moment_mode(cast_keyword<std::string>(v, "moment", "a str")); }},
};

std::string keywords_doc() {
  std::string d = "\nKeyword options (all optional):\n";
  for (const auto& k : kSolveKeywords) d += std::string("    ") + k.name + ": " + k.doc + "\n";
  return d;
}

SolveOptions parse_keywords(SolveOptions o, const py::kwargs& kwargs, const char* function) {
  for (const auto& [key, value] : kwargs) {
    const std::string name = py::str(key);
    const SolveKeyword* match = nullptr;
    for (const auto& k : kSolveKeywords)
      if (name == k.name) match = &k;
    if (!match) throw py::type_error(std::string(function) + "() got an unexpected keyword argument '" + name + "'");
    if (!value.is_none()) match->apply(o, value);
  }
  return o;
}

// ---------------------------------------------------------------------------------------
// NumPy inputs: real numbers, broadcast together, as C-contiguous float64.

using DoubleArray = py::array_t<double, py::array::c_style>;

struct Broadcast {
  std::vector<DoubleArray> arrays;
  py::tuple shape;
  std::size_t size = 0;
};

Broadcast broadcast_real(const std::vector<std::pair<const char*, py::object>>& inputs) {
  py::module_ np = py::module_::import("numpy");
  py::list converted;
  for (const auto& [name, value] : inputs) {
    py::object a = np.attr("asarray")(value);
    const std::string kind = py::str(a.attr("dtype").attr("kind"));
    if (kind != "f" && kind != "i" && kind != "u")
      throw py::type_error(std::string(name) + ": expected real numbers, got an array of dtype " +
                           std::string(py::str(a.attr("dtype"))));
    converted.append(a);
  }
  py::list shapes;
  for (auto a : converted) shapes.append(a.attr("shape"));
  py::object shape;
  try {
    shape = np.attr("broadcast_shapes")(*shapes);
  } catch (const py::error_already_set&) {
    std::string names, shapes;
    for (std::size_t i = 0; i < inputs.size(); ++i) {
      names += std::string(i ? ", " : "") + inputs[i].first;
      shapes += std::string(i ? ", " : "") + std::string(py::str(converted[i].attr("shape")));
    }
    throw InputError(names + ": shapes " + shapes + " do not broadcast together");
  }
  Broadcast b;
  b.shape = shape;
  for (auto a : converted)
    b.arrays.push_back(np.attr("ascontiguousarray")(np.attr("broadcast_to")(a, shape), "float64").cast<DoubleArray>());
  b.size = b.arrays.empty() ? 0 : static_cast<std::size_t>(b.arrays[0].size());
  return b;
}

template <typename T>
py::array_t<T> empty_like_shape(const py::tuple& shape) {
  std::vector<py::ssize_t> dims;
  for (auto d : shape) dims.push_back(d.cast<py::ssize_t>());
  return py::array_t<T>(dims);
}

// A read-only NumPy view of memory owned by `owner` (no copy).
template <typename T>
py::array view(const T* data, std::vector<py::ssize_t> shape, py::handle owner) {
  std::vector<py::ssize_t> strides(shape.size(), sizeof(T));
  for (std::size_t i = shape.size(); i-- > 1;) strides[i - 1] = strides[i] * shape[i];
  py::array a(py::dtype::of<T>(), shape, strides, data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

// ---------------------------------------------------------------------------------------
// Table

struct Table {
  app::ForceSetup setup;      // the file and, for the shipped default, the default model
  eq::TableForceSource source;  // its interpolant, without an expected model hash

  explicit Table(app::ForceSetup s) : setup(std::move(s)), source(setup.table) {}

  static std::shared_ptr<Table> open(const py::handle& path) {
    const std::string p = path_string(path);
    if (p.empty()) throw InputError("Table.open: empty path");
    return std::make_shared<Table>(app::load_force_setup({p, "", false}));
  }
  static std::shared_ptr<Table> shipped() { return std::make_shared<Table>(app::load_force_setup({})); }

  const eq::MuscleTable& muscle(const std::string& name) const {
    return eq::parse_muscle(name) == eq::Muscle::biceps ? setup.table.biceps : setup.table.triceps;
  }

  py::dict attrs() const {
    const eq::ForceTable& t = setup.table;
    py::dict d;
    d["schema"] = t.schema;
    d["schema_version"] = t.schema_version;
    d["model_sha256"] = t.model_sha256;
    d["created_utc"] = t.created_utc;
    d["generator"] = t.generator;
    d["model_config"] = t.model_config;
    d["lever_arms_source"] = t.lever_arms.source;
    d["forearm_length_mm"] = t.lever_arms.forearm_length_mm;
    return d;
  }

  // B(θ, α_B), T(θ, α_T) by the engine's interpolant; NaN where that muscle's value is not
  // trusted (outside the grid, a non-converged stencil node), which the engine would refuse.
  py::tuple forces(const py::object& theta_deg, const py::object& alpha_b, const py::object& alpha_t) const {
    const Broadcast in = broadcast_real({{"theta_deg", theta_deg}, {"alpha_b", alpha_b}, {"alpha_t", alpha_t}});
    auto B = empty_like_shape<double>(in.shape), T = empty_like_shape<double>(in.shape);
    const double *th = in.arrays[0].data(), *ab = in.arrays[1].data(), *at = in.arrays[2].data();
    double *b = B.mutable_data(), *t = T.mutable_data();
    std::optional<std::size_t> bad;
    {
      py::gil_scoped_release release;
      for (std::size_t i = 0; i < in.size; ++i) {
        if (!std::isfinite(th[i]) || !std::isfinite(ab[i]) || !std::isfinite(at[i])) {
          if (!bad) bad = i;
          b[i] = t[i] = NAN;
          continue;
        }
        const eq::ForceSample s = source.evaluate(th[i], ab[i], at[i]);
        b[i] = s.biceps.trusted ? s.biceps.value : NAN;
        t[i] = s.triceps.trusted ? s.triceps.value : NAN;
      }
    }
    if (bad) throw InputError("Table.forces: a non-finite input at flat index " + std::to_string(*bad));
    return py::make_tuple(B, T);
  }
};

// ---------------------------------------------------------------------------------------
// Engine

class Engine {
 public:
  Engine(std::shared_ptr<Table> table, const py::object& model, bool live_fallback, bool live, bool beyond_grid)
      : table_(std::move(table)),
        setup_(setup_for(*table_, model, live_fallback, live)),
        choice_{live, !live_fallback, beyond_grid},
        backend_(setup_, choice_),
        serialise_(setup_.model && (live || live_fallback)) {
    defaults_.tol_Nmm = live ? eq::kLiveTol_Nmm : defaults_.tol_Nmm;
    defaults_.beyond_grid = beyond_grid;
  }

  std::shared_ptr<Table> table() const { return table_; }
  py::object model_path() const { return setup_.model_path.empty() ? py::none() : py::object(py::str(setup_.model_path)); }
  bool live() const { return choice_.live; }

  py::object forward(double alpha_b, double alpha_t, double force_N, const py::kwargs& kw) const {
    return solve_one(parse_keywords(defaults_, kw, "forward"), [&](const SolveOptions& o) {
      return backend_.forward({alpha_b, alpha_t, force_N}, o);
    });
  }
  py::object inverse(const std::string& muscle, double theta_deg, double force_N, double other_alpha,
                     const py::kwargs& kw) const {
    const eq::Muscle m = eq::parse_muscle(muscle);
    return solve_one(parse_keywords(defaults_, kw, "inverse"), [&](const SolveOptions& o) {
      return backend_.inverse({m, theta_deg, other_alpha, force_N}, o);
    });
  }
  py::object state(double theta_deg, double alpha_b, double alpha_t, const py::kwargs& kw) const {
    return solve_one(parse_keywords(defaults_, kw, "state"), [&](const SolveOptions& o) {
      return backend_.state({theta_deg, alpha_b, alpha_t}, o);
    });
  }
  py::object series(const py::object& rows, const py::kwargs& kw) const;
  py::dict forward_batch(const py::object& alpha_b, const py::object& alpha_t, const py::object& force_N,
                         const py::kwargs& kw) const;

 private:
  static app::ForceSetup setup_for(const Table& table, const py::object& model, bool live_fallback, bool live) {
    if (live && !live_fallback) throw InputError("Engine: live=True solves on live FE; it excludes live_fallback=False");
    if (model.is_none() && !live) return table.setup;
    const std::string table_path = table.setup.default_table ? "" : table.setup.table_path;
    return app::load_force_setup({table_path, model.is_none() ? "" : path_string(model), live});
  }

  // An engine that can solve FE holds one model state per muscle: one call at a time.
  std::unique_lock<std::mutex> lock() const {
    return serialise_ ? std::unique_lock<std::mutex>(mutex_) : std::unique_lock<std::mutex>();
  }

  // Solves with the GIL released; untrusted answers come back (allow_untrusted) so that the
  // error can carry them.
  template <typename Solve>
  py::object solve_one(SolveOptions o, Solve&& solve) const {
    const bool allow_untrusted = o.allow_untrusted;
    o.allow_untrusted = true;
    Answer a;
    {
      py::gil_scoped_release release;
      const auto guard = lock();
      a = solve(o);
    }
    check_answer(a, allow_untrusted);
    return make_result(a);
  }

  std::shared_ptr<Table> table_;
  app::ForceSetup setup_;
  app::BackendChoice choice_;
  app::SolveBackend backend_;
  bool serialise_;
  mutable std::mutex mutex_;
  SolveOptions defaults_;
};

// One series row: a mapping with keys t, alpha_b, alpha_t, force_N, or a sequence in that order.
eq::SeriesStep series_step(py::handle row, std::size_t r) {
  static const char* keys[] = {"t", "alpha_b", "alpha_t", "force_N"};
  const std::string where = "rows[" + std::to_string(r) + "]";
  double v[4];
  if (py::isinstance<py::dict>(row)) {
    const py::dict d = py::reinterpret_borrow<py::dict>(row);
    for (int k = 0; k < 4; ++k) {
      if (!d.contains(keys[k])) throw InputError(where + ": missing key '" + keys[k] + "'");
      v[k] = finite_number(d[keys[k]], (where + "." + keys[k]).c_str());
    }
  } else {
    if (!py::isinstance<py::sequence>(row) || py::isinstance<py::str>(row))
      throw py::type_error(where + ": expected a dict or a sequence (t, alpha_b, alpha_t, force_N)");
    const py::sequence s = py::reinterpret_borrow<py::sequence>(row);
    if (s.size() != 4) throw InputError(where + ": expected 4 values (t, alpha_b, alpha_t, force_N), got " + std::to_string(s.size()));
    for (int k = 0; k < 4; ++k) v[k] = finite_number(s[static_cast<std::size_t>(k)], (where + "." + keys[k]).c_str());
  }
  return {v[0], v[1], v[2], v[3]};
}

py::object Engine::series(const py::object& rows, const py::kwargs& kw) const {
  const SolveOptions o = parse_keywords(defaults_, kw, "series");
  std::vector<eq::SeriesStep> steps;
  for (std::size_t r = 0; auto row : py::iter(rows)) steps.push_back(series_step(row, r++));
  std::vector<Answer> answers;
  {
    py::gil_scoped_release release;
    const auto guard = lock();
    answers = backend_.series(steps, o);
  }
  py::list results;
  for (const auto& a : answers) results.append(make_result(a));
  if (!answers.empty() && !answers.back().converged) {
    char t[32];
    std::snprintf(t, sizeof t, "%.9g", answers.back().t.value_or(NAN));
    raise_not_converged(std::string("series step t = ") + t + " (" + answers.back().method + "): " + answers.back().message,
                        results);
  }
  return results;
}

// ---------------------------------------------------------------------------------------
// forward_batch: the columns of a forward answer's JSON (answer_to_json), one array each.

struct DoubleColumn {
  const char* key;
  double Answer::*field;
};
const DoubleColumn kDoubleColumns[] = {
    {"theta_deg", &Answer::theta_deg},
    {"alpha_b", &Answer::alpha_b},
    {"alpha_t", &Answer::alpha_t},
    {"force_N", &Answer::force_N},
    {"moment_Nmm", &Answer::moment_Nmm},
    {"dM_dtheta_Nmm_per_deg", &Answer::slope},
    {"wall_s", &Answer::wall_s},
    {"biceps_force_N", &Answer::biceps_force_N},
    {"triceps_force_N", &Answer::triceps_force_N},
    {"error_estimate", &Answer::error_estimate},
    {"error_estimate_moment_Nmm", &Answer::error_estimate_moment_Nmm},
};
const DoubleColumn kLeverColumns[] = {  // lever_arms_mm.{biceps, triceps, force}
    {"biceps", &Answer::biceps_lever_mm},
    {"triceps", &Answer::triceps_lever_mm},
    {"force", &Answer::force_lever_mm},
};
const DoubleColumn kMuscleMomentColumns[] = {  // muscle_moments_Nmm.{biceps, triceps}
    {"biceps", &Answer::biceps_moment_Nmm},
    {"triceps", &Answer::triceps_moment_Nmm},
};
struct IntColumn {
  const char* key;
  int Answer::*field;
};
const IntColumn kIntColumns[] = {{"iterations", &Answer::iterations}, {"fe_solves", &Answer::fe_solves}};
struct BoolColumn {
  const char* key;
  bool Answer::*field;
};
const BoolColumn kBoolColumns[] = {{"converged", &Answer::converged}, {"trusted", &Answer::trusted}};
struct StringColumn {
  const char* key;
  std::string Answer::*field;
};
const StringColumn kStringColumns[] = {{"method", &Answer::method}, {"source", &Answer::source}};

// A string column as codes into its few distinct values (filled without the GIL).
struct CodedStrings {
  std::vector<std::string> values;
  std::vector<std::uint8_t> codes;
  void set(std::size_t i, const std::string& s) {
    std::size_t k = 0;
    while (k < values.size() && values[k] != s) ++k;
    if (k == values.size()) values.push_back(s);
    codes[i] = static_cast<std::uint8_t>(k);  // a handful of names: method, source
  }
  // One value (the usual case: a batch has one method and one source) is a read-only
  // broadcast view of it, which costs no memory per query.
  py::object to_numpy(const py::tuple& shape) const {
    py::module_ np = py::module_::import("numpy");
    if (values.size() <= 1) return np.attr("broadcast_to")(np.attr("array")(values.empty() ? "" : values[0]), shape);
    py::array_t<std::uint8_t> c(static_cast<py::ssize_t>(codes.size()), codes.data());
    return np.attr("array")(py::cast(values)).attr("__getitem__")(c).attr("reshape")(shape);
  }
};

// The row of a query that has no answer: its inputs, NaN for every solved quantity.
Answer no_answer(const std::string& method, double alpha_b, double alpha_t, double force_N) {
  Answer a;
  a.method = method;
  a.theta_deg = a.moment_Nmm = a.slope = a.biceps_force_N = a.triceps_force_N = NAN;
  a.error_estimate = a.error_estimate_moment_Nmm = a.wall_s = NAN;
  a.biceps_lever_mm = a.triceps_lever_mm = a.force_lever_mm = NAN;
  a.biceps_moment_Nmm = a.triceps_moment_Nmm = NAN;
  a.alpha_b = alpha_b, a.alpha_t = alpha_t, a.force_N = force_N;
  return a;
}

py::dict Engine::forward_batch(const py::object& alpha_b, const py::object& alpha_t, const py::object& force_N,
                               const py::kwargs& kw) const {
  SolveOptions o = parse_keywords(defaults_, kw, "forward_batch");
  if (o.history) throw InputError("forward_batch: history is per query; use forward(..., history=True)");
  const bool allow_untrusted = o.allow_untrusted;
  o.allow_untrusted = true;
  const Broadcast in = broadcast_real({{"alpha_b", alpha_b}, {"alpha_t", alpha_t}, {"force_N", force_N}});
  const std::size_t n = in.size;

  std::vector<py::array_t<double>> doubles, levers, moments;
  for (std::size_t c = 0; c < std::size(kDoubleColumns); ++c) doubles.push_back(empty_like_shape<double>(in.shape));
  for (std::size_t c = 0; c < std::size(kLeverColumns); ++c) levers.push_back(empty_like_shape<double>(in.shape));
  for (std::size_t c = 0; c < std::size(kMuscleMomentColumns); ++c) moments.push_back(empty_like_shape<double>(in.shape));
  std::vector<py::array_t<std::int32_t>> ints;
  for (std::size_t c = 0; c < std::size(kIntColumns); ++c) ints.push_back(empty_like_shape<std::int32_t>(in.shape));
  std::vector<py::array_t<bool>> bools;
  for (std::size_t c = 0; c < std::size(kBoolColumns); ++c) bools.push_back(empty_like_shape<bool>(in.shape));
  std::vector<CodedStrings> strings(std::size(kStringColumns), CodedStrings{{}, std::vector<std::uint8_t>(n)});
  std::vector<double*> dp, lp, mp;
  for (auto& a : doubles) dp.push_back(a.mutable_data());
  for (auto& a : levers) lp.push_back(a.mutable_data());
  for (auto& a : moments) mp.push_back(a.mutable_data());
  std::vector<std::int32_t*> ip;
  for (auto& a : ints) ip.push_back(a.mutable_data());
  std::vector<bool*> bp;
  for (auto& a : bools) bp.push_back(a.mutable_data());

  std::size_t bad_input = 0, failed = 0;
  std::string first_bad, first_failed;
  {
    py::gil_scoped_release release;
    const auto guard = lock();
    const double *ab = in.arrays[0].data(), *at = in.arrays[1].data(), *f = in.arrays[2].data();
    for (std::size_t i = 0; i < n; ++i) {
      Answer a;
      try {
        a = backend_.forward({ab[i], at[i], f[i]}, o);
        if ((!a.converged || (!a.trusted && !allow_untrusted)) && failed++ == 0)
          first_failed = "index " + std::to_string(i) + ": " +
                         (a.converged ? std::string("the answer relies on untrusted table data") : a.message);
      } catch (const InputError& e) {
        if (bad_input++ == 0) first_bad = "index " + std::to_string(i) + ": " + e.what();
        a = no_answer(eq::method_name(o.method), ab[i], at[i], f[i]);
      } catch (const NotConverged& e) {  // a live solve that failed
        if (failed++ == 0) first_failed = "index " + std::to_string(i) + ": " + e.what();
        a = no_answer(eq::method_name(o.method), ab[i], at[i], f[i]);
      }
      for (std::size_t c = 0; c < dp.size(); ++c) dp[c][i] = a.*kDoubleColumns[c].field;
      for (std::size_t c = 0; c < lp.size(); ++c) lp[c][i] = a.*kLeverColumns[c].field;
      for (std::size_t c = 0; c < mp.size(); ++c) mp[c][i] = a.*kMuscleMomentColumns[c].field;
      for (std::size_t c = 0; c < ip.size(); ++c) ip[c][i] = a.*kIntColumns[c].field;
      for (std::size_t c = 0; c < bp.size(); ++c) bp[c][i] = a.*kBoolColumns[c].field;
      for (std::size_t c = 0; c < strings.size(); ++c) strings[c].set(i, a.*kStringColumns[c].field);
    }
  }

  py::dict out;
  out["scenario"] = CodedStrings{{eq::scenario_name(eq::Scenario::forward)}, {}}.to_numpy(in.shape);
  for (std::size_t c = 0; c < doubles.size(); ++c) out[kDoubleColumns[c].key] = doubles[c];
  for (std::size_t c = 0; c < ints.size(); ++c) out[kIntColumns[c].key] = ints[c];
  for (std::size_t c = 0; c < bools.size(); ++c) out[kBoolColumns[c].key] = bools[c];
  for (std::size_t c = 0; c < strings.size(); ++c) out[kStringColumns[c].key] = strings[c].to_numpy(in.shape);
  py::dict lever;
  for (std::size_t c = 0; c < levers.size(); ++c) lever[kLeverColumns[c].key] = levers[c];
  out["lever_arms_mm"] = lever;
  py::dict muscle_moments;
  for (std::size_t c = 0; c < moments.size(); ++c) muscle_moments[kMuscleMomentColumns[c].key] = moments[c];
  out["muscle_moments_Nmm"] = muscle_moments;
  out["moment"] = CodedStrings{{eq::moment_mode_name(o.moment)}, {}}.to_numpy(in.shape);

  const std::string of = " of " + std::to_string(n) + " forward_batch queries";
  if (bad_input) throw InputError(std::to_string(bad_input) + of + " had bad input (first: " + first_bad + ")");
  if (failed)
    raise_not_converged(std::to_string(failed) + of + " did not converge or were untrusted (first: " + first_failed + ")",
                        out);
  return out;
}

// ---------------------------------------------------------------------------------------
// muscle_force

py::object muscle_force(const std::string& muscle, double theta_deg, double alpha, bool contact, const py::object& model) {
  const app::MuscleForceRequest request{muscle, theta_deg, alpha, contact, model.is_none() ? "" : path_string(model), ""};
  std::optional<app::MuscleForceResult> r;
  {
    py::gil_scoped_release release;
    r = app::solve_muscle_force(request);
  }
  py::dict fields = json_to_python(app::muscle_force_to_json(*r));
  const py::ssize_t n_points = 27;  // Gauss points per hex27 element (3 x 3 x 3)
  auto* stretch = new std::vector<float>(std::move(r->state.fibre_stretch));
  py::capsule owner(stretch, [](void* p) { delete static_cast<std::vector<float>*>(p); });
  fields["fibre_stretch"] =
      view(stretch->data(), {static_cast<py::ssize_t>(stretch->size()) / n_points, n_points}, owner);
  py::object result = make_result(fields);
  try {
    app::require_converged(*r);
  } catch (const NotConverged& e) {
    raise_not_converged(e.what(), result);
  }
  return result;
}

}  // namespace
}  // namespace elbow::python

namespace {

using namespace elbow;
using namespace elbow::python;

const char* kTableDoc = R"(A force table (docs/model.md §9, schema version 1 or 2): B(theta, alpha_B) and T(theta, alpha_T), N.

Open one with Table.open(path) or Table.default(). Arrays are read-only views of the
table in memory (no copy).)";

const char* kForcesDoc = R"(forces(theta_deg, alpha_b, alpha_t) -> (B, T)

The muscle forces B(theta, alpha_b) and T(theta, alpha_t), N, by the engine's C1 bicubic
interpolant. Inputs are scalars or arrays of real numbers (deg, activations in [0, 1]),
broadcast together; B and T are float64 arrays of the broadcast shape (0-d for scalars).
A value is NaN where it is not trusted: outside the grid or beside a non-converged node.
Raises ValueError for a non-finite input or shapes that do not broadcast, TypeError for a
non-real dtype.)";

const char* kEngineDoc = R"(Engine(table, model=None, live_fallback=True, live=False, beyond_grid=False)

The equilibrium engine of docs/model.md §7 on a force table: solves the elbow's moment balance
M(theta, alpha_B, alpha_T, F) = 0 for one of the four.

table: an elbow.Table. model: a model configuration (TOML; str or path), checked against
the table's model_sha256 and solved live where the table is untrusted; default: the
shipped model for the shipped table, else none. live_fallback=False: never solve FE
(untrusted data is an error). live=True: the whole equilibrium on live FE with the table's
answer as predictor (model required, the shipped one by default). beyond_grid=True: let a
solve leave the table's grid (needs a model).

Each solve returns an elbow.Result whose attributes are the keys of `elbow solve ... --json`.
An engine with a model solves one query at a time (it holds one FE state per muscle); a
table-only engine runs calls from several threads in parallel (the GIL is released).)";

std::string solve_doc(const char* head) { return std::string(head) + keywords_doc(); }

}  // namespace

PYBIND11_MODULE(_elbow, m) {
  m.doc() = "The compiled core of the elbow package (import elbow instead).";

  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      PyErr_SetString(PyExc_ValueError, e.what());
    } catch (const NotConverged& e) {
      py::object cls = result_module().attr("NotConverged");
      PyErr_SetObject(cls.ptr(), cls(e.what(), py::none()).ptr());
    }
  });

  py::class_<Table, std::shared_ptr<Table>>(m, "Table", kTableDoc)
      .def_static("open", &Table::open, py::arg("path"),
                  "open(path) -> Table: read a force table (HDF5, schema version 1 or 2). ValueError for a missing, unreadable "
                  "or malformed file.")
      .def_static("default", &Table::shipped,
                  "default() -> Table: the shipped table data/elbow_table.h5 (its engine uses the shipped model "
                  "data/upper_limb.toml for live fallback).")
      .def_property_readonly("path", [](const Table& t) { return t.setup.table_path; }, "the file, str")
      .def_property_readonly(
          "theta_deg",
          [](py::object self) {
            const auto& t = self.cast<const Table&>().setup.table;
            return view(t.theta_deg.data(), {static_cast<py::ssize_t>(t.theta_deg.size())}, self);
          },
          "the elbow-angle grid, deg: float64 [n_theta]")
      .def(
          "alpha",
          [](py::object self, const std::string& muscle) {
            const auto& a = self.cast<const Table&>().muscle(muscle).alpha;
            return view(a.data(), {static_cast<py::ssize_t>(a.size())}, self);
          },
          py::arg("muscle"), "alpha(muscle) -> the activation grid of 'biceps' or 'triceps': float64 [n_alpha]")
      .def(
          "force",
          [](py::object self, const std::string& muscle) {
            const auto& f = self.cast<const Table&>().muscle(muscle).force_N;
            return view(f.data(), {f.rows(), f.cols()}, self);
          },
          py::arg("muscle"), "force(muscle) -> the tabulated force, N: float64 [n_theta, n_alpha]")
      .def_property_readonly("model_sha256", [](const Table& t) { return t.setup.table.model_sha256; },
                             "SHA-256 of the model the table was made from, str")
      .def_property_readonly("attrs", &Table::attrs,
                             "the file's metadata: schema, schema_version, model_sha256, created_utc, generator, "
                             "model_config (the model's TOML text), lever_arms_source, forearm_length_mm")
      .def("forces", &Table::forces, py::arg("theta_deg"), py::arg("alpha_b"), py::arg("alpha_t"), kForcesDoc)
      .def("__repr__", [](const Table& t) {
        return "<elbow.Table " + t.setup.table_path + ": " + std::to_string(t.setup.table.theta_deg.size()) +
               " theta x (" + std::to_string(t.setup.table.biceps.alpha.size()) + ", " +
               std::to_string(t.setup.table.triceps.alpha.size()) + ") alpha>";
      });

  py::class_<python::Engine>(m, "Engine", kEngineDoc)
      .def(py::init<std::shared_ptr<Table>, py::object, bool, bool, bool>(), py::arg("table"),
           py::arg("model") = py::none(), py::arg("live_fallback") = true, py::arg("live") = false,
           py::arg("beyond_grid") = false)
      .def_property_readonly("table", &python::Engine::table, "the elbow.Table")
      .def_property_readonly("model_path", &python::Engine::model_path,
                             "the model (or hash) file checked against the table, or None")
      .def_property_readonly("live", &python::Engine::live, "True: every solve on live FE (predictor-corrector)")
      .def("forward", &python::Engine::forward, py::arg("alpha_b"), py::arg("alpha_t"), py::arg("force_N"),
           solve_doc("forward(alpha_b, alpha_t, force_N, **options) -> Result\n\nThe elbow angle theta_deg in "
                     "equilibrium for activations alpha_b, alpha_t in [0, 1] and an external force force_N (N).\n"
                     "ValueError for bad input; elbow.NotConverged (with .result) when the solve fails or its answer "
                     "is untrusted.\n")
               .c_str())
      .def("inverse", &python::Engine::inverse, py::arg("muscle"), py::arg("theta_deg"), py::arg("force_N"),
           py::arg("other_alpha"),
           solve_doc("inverse(muscle, theta_deg, force_N, other_alpha, **options) -> Result\n\nThe activation of "
                     "muscle ('biceps' or 'triceps', result key alpha) that holds theta_deg (deg) against force_N "
                     "(N), the other muscle at other_alpha.\n")
               .c_str())
      .def("state", &python::Engine::state, py::arg("theta_deg"), py::arg("alpha_b"), py::arg("alpha_t"),
           solve_doc("state(theta_deg, alpha_b, alpha_t, **options) -> Result\n\nThe external force force_N (N) "
                     "in equilibrium at theta_deg (deg), alpha_b, alpha_t (paper eq. 35).\n")
               .c_str())
      .def("series", &python::Engine::series, py::arg("rows"),
           solve_doc("series(rows, **options) -> list of Result\n\nA time series of forward solves, each "
                     "warm-started at the previous step's theta. rows: an iterable of dicts with keys t, alpha_b, "
                     "alpha_t, force_N or of sequences in that order (a [n, 4] array). Stops at the first failed "
                     "step: elbow.NotConverged whose .result is the list up to it.\n")
               .c_str())
      .def("forward_batch", &python::Engine::forward_batch, py::arg("alpha_b"), py::arg("alpha_t"), py::arg("force_N"),
           solve_doc("forward_batch(alpha_b, alpha_t, force_N, **options) -> dict of arrays\n\nforward() over "
                     "arrays (broadcast together): one NumPy array of the broadcast shape per key of forward()'s "
                     "result (lever_arms_mm a dict of three), solved without the GIL. history is not available; "
                     "interp's roots list is left out. ValueError if any query has bad input; elbow.NotConverged "
                     "with the dict as .result if any did not converge or is untrusted (those rows "
                     "converged == False or trusted == False, NaN where no answer exists).\n")
               .c_str());

  const std::string muscle_force_doc =
      "muscle_force(muscle, theta_deg, alpha, contact=True, model=None) -> Result\n\n"
      "One muscle ('biceps' or 'triceps') of the upper-limb FE model at elbow angle theta_deg\n"
      "(deg, " + elbow::theta_range_text() + ") and activation alpha ([0, 1]): the keys of `elbow muscle-force --json`\n" +
      R"((force_N in N, hinge_moment_Nmm in N*mm, reaction_N, contact_force_N, ...) and
fibre_stretch, the fibre stretch at every Gauss point: float32 [n_elements, 27].
contact=False switches muscle-humerus contact off (the paper's Fig. 10). model: a model
configuration (TOML), default the shipped data/upper_limb.toml. Runs without the GIL.
ValueError for bad input; elbow.NotConverged (with .result) when the FE solve fails.)";
  m.def("muscle_force", &muscle_force, py::arg("muscle"), py::arg("theta_deg"), py::arg("alpha"),
        py::arg("contact") = true, py::arg("model") = py::none(), muscle_force_doc.c_str());
}
