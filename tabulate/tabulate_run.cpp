#include "tabulate/tabulate_run.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <thread>

#include "fe_core/errors.hpp"
#include "tabulate/checkpoint.hpp"
#include "tabulate/model_changes.hpp"
#include "tabulate/progress.hpp"
#include "tabulate/tabulator.hpp"

namespace elbow::model {
namespace {

TabulationJob make_job(const TabulateOptions& o) {
  TabulationJob job;
  job.model = load_model_config(o.model_path.empty() ? default_model_path() : o.model_path);
  job.theta_deg = parse_axis(o.theta, "--theta");
  job.alpha = parse_axis(o.alpha, "--alpha");
  for (double t : job.theta_deg) check_state_input(t, 0.0);
  for (double a : job.alpha) check_state_input(job.model.config.reference_angle_deg, a);
  if (!o.muscles.empty()) {
    job.compute = {false, false};
    for (const std::string& m : o.muscles) job.compute[std::size_t(muscle_index(m))] = true;
  }
  job.fields = o.fields;
  return job;
}

bool same_axis(const std::vector<double>& a, const std::vector<double>& b) { return a == b; }

// --only-changed: narrows job.compute to what the model change requires and returns the old
// table whose other muscles are copied. Explains its decision on stderr.
std::optional<eq::ForceTable> plan_only_changed(TabulationJob& job, const TabulateOptions& o) {
  if (!o.only_changed) {
    if (!o.from_path.empty()) throw InputError("--from needs --only-changed");
    return std::nullopt;
  }
  if (o.from_path.empty()) throw InputError("--only-changed needs --from OLD.h5");
  eq::ForceTable old = eq::read_table(o.from_path);
  LoadedModel old_model;
  try {
    old_model = parse_model_config(old.model_config, o.from_path + "@model_config");
  } catch (const InputError& e) {
    throw InputError(o.from_path + ": its model_config cannot be compared (" + e.what() +
                     "); tabulate without --only-changed");
  }
  const ModelChanges ch = compare_models(old_model, job.model);
  auto say = [&](const std::string& s) {
    if (!o.quiet) std::fprintf(stderr, "tabulate: %s\n", s.c_str());
  };
  if (ch.shared) {
    say("shared model sections changed (" + ch.shared_sections + "): recomputing every muscle");
    return std::nullopt;
  }
  for (int m = 0; m < 2; ++m) {
    if (!job.compute[std::size_t(m)]) continue;
    const std::string name = kMuscleNames[std::size_t(m)];
    const eq::MuscleTable& om = m == 0 ? old.biceps : old.triceps;
    std::string why;
    if (ch.muscle[std::size_t(m)])
      why = "its material or geometry changed";
    else if (!same_axis(old.theta_deg, job.theta_deg) || !same_axis(om.alpha, job.alpha))
      why = "the old table has another grid";
    else if (job.fields && om.fibre_stretch.empty())
      why = "the old table has no fibre fields";
    else if ((om.converged.array() == 0).all())
      why = "the old table did not compute it";
    if (why.empty()) {
      job.compute[std::size_t(m)] = false;
      say(name + " unchanged: copied from " + o.from_path);
    } else {
      say(name + ": recomputing (" + why + ")");
    }
  }
  return old;
}

// A column from the checkpoint must belong to this job; anything else means a corrupt file.
void check_restored(const ColumnResult& c, const TabulationJob& job, const std::string& path) {
  const bool ok = c.muscle >= 0 && c.muscle < 2 && job.compute[std::size_t(c.muscle)] && c.theta_index >= 0 &&
                  std::size_t(c.theta_index) < job.theta_deg.size() && c.points.size() == job.alpha.size() &&
                  (c.n_elements > 0) == job.fields;
  if (!ok) throw InputError(path + ": checkpoint record does not fit the job; delete the checkpoint");
}

std::size_t count_non_converged(const ColumnResult& c) {
  return std::size_t(std::count_if(c.points.begin(), c.points.end(), [](const PointResult& p) { return !p.converged; }));
}

}  // namespace

TabulateSummary run_tabulation(const TabulateOptions& o) {
  if (o.out_path.empty()) throw InputError("--out is required");
  TabulationJob job = make_job(o);
  const std::optional<eq::ForceTable> old = plan_only_changed(job, o);
  const std::string ckpt = checkpoint_path(o.out_path);
  const std::string header = job.checkpoint_header();

  ColumnMap done;
  std::size_t restored_bad = 0;
  std::optional<CheckpointWriter> writer;
  if (std::filesystem::exists(ckpt)) {
    if (!o.resume)
      throw InputError(ckpt + ": a checkpoint of an interrupted run exists; pass --resume to continue it or delete it");
    const CheckpointContents contents = read_checkpoint(ckpt, header);
    for (const std::string& rec : contents.records) {
      ColumnResult c = decode_column(rec);
      check_restored(c, job, ckpt);
      restored_bad += count_non_converged(c);
      done[ColumnId{c.muscle, c.theta_index}] = std::move(c);
    }
    if (contents.dropped_torn_frame && !o.quiet)
      std::fprintf(stderr, "tabulate: dropped a torn record at the end of %s\n", ckpt.c_str());
    writer.emplace(CheckpointWriter::resume(ckpt, contents.valid_bytes));
  } else {
    writer.emplace(CheckpointWriter::create(ckpt, header));
  }

  std::vector<ColumnId> todo;
  for (const ColumnId& id : job_columns(job))
    if (!done.count(id)) todo.push_back(id);
  const std::size_t n_columns = done.size() + todo.size();

  TabulateSummary summary;
  summary.columns_restored = done.size();
  Progress progress(n_columns * job.points_per_column(), done.size() * job.points_per_column(), restored_bad, o.quiet);
  const int threads = o.threads > 0 ? o.threads : int(std::max(1u, std::thread::hardware_concurrency()));
  {
    ColumnPool pool(job, todo, threads);
    while (!pool.all_collected()) {
      for (ColumnResult& c : pool.collect(std::chrono::milliseconds(200))) {
        writer->append(encode_column(c));
        progress.add(c.points.size(), count_non_converged(c));
        ++summary.columns_solved;
        done[ColumnId{c.muscle, c.theta_index}] = std::move(c);
      }
      progress.tick();
    }
  }

  std::array<const eq::MuscleTable*, 2> copied{};
  if (old)
    for (int m = 0; m < 2; ++m)
      if (const eq::MuscleTable& om = m == 0 ? old->biceps : old->triceps;
          !job.compute[std::size_t(m)] && same_axis(old->theta_deg, job.theta_deg) && same_axis(om.alpha, job.alpha)) {
        copied[std::size_t(m)] = &om;
        summary.copied_muscles.push_back(kMuscleNames[std::size_t(m)]);
      }
  eq::write_table(o.out_path, assemble_table(job, done, copied));
  writer->remove();
  summary.wrote_table = true;

  std::string note;
  for (int m = 0; m < 2; ++m)
    if (!job.compute[std::size_t(m)])
      note += std::string(note.empty() ? "" : "; ") + kMuscleNames[std::size_t(m)] +
              (copied[std::size_t(m)] ? " copied from " + o.from_path : " not computed (stored with converged = 0)");
  progress.finish(note);
  summary.points = n_columns * job.points_per_column();
  summary.non_converged = progress.non_converged();
  summary.wall_s = progress.wall_s();
  return summary;
}

}  // namespace elbow::model
