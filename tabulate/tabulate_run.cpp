#include "tabulate/tabulate_run.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>
#include <thread>

#include "equilibrium/output_file.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "tabulate/checkpoint.hpp"
#include "model/lever_arm_fit.hpp"
#include "tabulate/model_changes.hpp"
#include "tabulate/mpi_ranks.hpp"
#include "tabulate/progress.hpp"
#include "tabulate/tabulator.hpp"
#include "model/validate_model.hpp"

namespace elbow::model {
namespace {

TabulationJob make_job(const TabulateOptions& o) {
  TabulationJob job;
  job.model = load_model_config(o.model_path.empty() ? default_model_path() : o.model_path);
  job.theta_deg = parse_axis(o.theta, "--theta");
  job.alpha = parse_axis(o.alpha, "--alpha");
  try {
    for (double t : job.theta_deg) check_state_input(t, 0.0);
  } catch (const InputError& e) {
    throw InputError(std::string("--theta: ") + e.what());
  }
  try {
    for (double a : job.alpha) check_state_input(job.model.config.reference_angle_deg, a);
  } catch (const InputError& e) {
    throw InputError(std::string("--alpha: ") + e.what());
  }
  if (!o.muscles.empty()) {
    job.compute = {false, false};
    for (const std::string& m : o.muscles) job.compute[std::size_t(muscle_index(m))] = true;
  }
  job.fields = o.fields;
  job.no_contact = o.no_contact;
  job.no_contact_fields = o.no_contact_fields;
  return job;
}

bool same_axis(const std::vector<double>& a, const std::vector<double>& b) { return a == b; }

// True if m (on the job's grid) lacks a warm-start state that a full run would store: one at
// a node the job keeps a state of (ColumnOutputs::carries_warm_state) where m converged.
bool lacks_warm_states(const eq::MuscleTable& m, const ColumnOutputs& out) {
  std::vector<bool> has(std::size_t(m.converged.size()), false);
  for (Eigen::Index k = 0; k < m.warm_state_node.rows(); ++k)
    has[std::size_t(m.warm_state_node(k, 0) * m.converged.cols() + m.warm_state_node(k, 1))] = true;
  for (Eigen::Index i = 0; i < m.converged.rows(); ++i)
    for (Eigen::Index j = 0; j < m.converged.cols(); ++j)
      if (out.carries_warm_state(int(i), std::size_t(j)) && m.converged(i, j) == 1 &&
          !has[std::size_t(i * m.converged.cols() + j)])
        return true;
  return false;
}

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
    // Lines of action only give lever arms, which are recomputed from the new model anyway
    // (compare_models skips them): an old path that today's checks refuse must not block reuse.
    std::string old_text = old.model_config;
    for (const char* m : kMuscleNames) old_text = remove_line_of_action(old_text, m);
    old_model = parse_model_config(old_text, o.from_path + "@model_config");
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
    else if (job.no_contact_fields && om.fibre_stretch_no_contact.empty())
      why = "the old table has no no-contact fibre fields";
    else if (job.outputs().no_contact && om.force_no_contact_N.size() == 0)
      why = "the old table has no no-contact solves";
    else if ((om.converged.array() == 0).all())
      why = "the old table did not compute it";
    else if (lacks_warm_states(om, job.outputs()))  // else that muscle's live solves would start cold
      why = "the old table lacks warm-start states";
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
                  c.fields == job.fields && c.no_contact == job.outputs().no_contact &&
                  c.no_contact_fields == job.no_contact_fields;
  if (!ok) throw InputError(path + ": checkpoint record does not fit the job; delete the checkpoint");
}

std::size_t count_non_converged(const ColumnResult& c) {
  return std::size_t(std::count_if(c.points.begin(), c.points.end(), [](const PointResult& p) { return !p.converged; }));
}

std::size_t count_non_converged_no_contact(const ColumnResult& c) {
  if (!c.no_contact) return 0;
  return std::size_t(
      std::count_if(c.points.begin(), c.points.end(), [](const PointResult& p) { return !p.converged_no_contact; }));
}

std::string encode_ids(const std::vector<ColumnId>& ids) {
  std::string s;
  for (const ColumnId& id : ids) {
    const std::int32_t v[2] = {id.muscle, id.theta_index};
    s.append(reinterpret_cast<const char*>(v), sizeof v);
  }
  return s;
}

std::vector<ColumnId> decode_ids(const std::string& s) {
  std::vector<ColumnId> ids(s.size() / (2 * sizeof(std::int32_t)));
  for (std::size_t k = 0; k < ids.size(); ++k) {
    std::int32_t v[2];
    std::memcpy(v, s.data() + k * sizeof v, sizeof v);
    ids[k] = {v[0], v[1]};
  }
  return ids;
}

// What the root knows before any solve: the columns restored from the checkpoint of an
// interrupted run, the writer that appends to that checkpoint, and the columns still to do.
struct Restored {
  ColumnMap done;
  std::size_t non_converged = 0;
  std::optional<CheckpointWriter> writer;
  std::vector<ColumnId> todo;
};

Restored restore_or_start(const TabulationJob& job, const TabulateOptions& o, const std::string& ckpt) {
  Restored r;
  const std::string header = job.checkpoint_header();
  if (std::filesystem::exists(std::filesystem::symlink_status(ckpt))) {
    if (!o.resume)
      throw InputError(ckpt + ": a checkpoint of an interrupted run exists; pass --resume to continue it or delete it");
    const CheckpointContents contents = read_checkpoint(ckpt, header);
    for (const std::string& rec : contents.records) {
      ColumnResult c = decode_column(rec);
      check_restored(c, job, ckpt);
      r.non_converged += count_non_converged(c);
      r.done[ColumnId{c.muscle, c.theta_index}] = std::move(c);
    }
    if (contents.corrupt_records > 0 && !o.quiet)
      std::fprintf(stderr,
                   "tabulate: skipped %zu corrupt record(s) in the middle of %s (checksum mismatch); kept the %zu "
                   "intact ones, their columns are solved again\n",
                   contents.corrupt_records, ckpt.c_str(), contents.records.size());
    if (contents.dropped_torn_frame && !o.quiet)
      std::fprintf(stderr, "tabulate: dropped a torn record at the end of %s\n", ckpt.c_str());
    r.writer.emplace(CheckpointWriter::resume(ckpt, contents.valid_bytes));
  } else {
    r.writer.emplace(CheckpointWriter::create(ckpt, header));
  }
  for (const ColumnId& id : job_columns(job))
    if (!r.done.count(id)) r.todo.push_back(id);
  return r;
}

// The root: deals segments to its own threads and, one at a time, to the other ranks' idle
// threads; stores every finished column, its own or received, until all todo columns are in,
// then answers the other ranks' last requests so that each leaves only when told to.
void run_root(ColumnPool& pool, std::size_t n_plan, bool dealt, const Ranks& ranks, std::chrono::milliseconds poll,
              std::size_t n_todo, const TabulationJob& job, const std::function<void(ColumnResult)>& store,
              const std::size_t& n_stored, Progress& progress) {
  std::size_t next = 0;  // the next segment of the plan to deal out
  std::vector<bool> told_to_end(std::size_t(ranks.size()), false);
  const auto answer_requests = [&] {
    for (int r : ranks.work_requests()) {
      const bool more = next < n_plan;
      ranks.grant_work(r, more ? long(next++) : -1L);
      if (!more) told_to_end[std::size_t(r)] = true;
    }
  };
  while (n_stored < n_todo) {
    if (dealt) {
      while (next < n_plan && pool.wants_work()) pool.grant(next++);
      if (next == n_plan) pool.end_grants();
      answer_requests();
    }
    for (ColumnResult& c : pool.collect(poll)) store(std::move(c));
    for (const std::string& bytes : ranks.receive_at_root()) {
      ColumnResult c = decode_column(bytes);
      check_restored(c, job, "MPI message");
      store(std::move(c));
    }
    progress.tick();
  }
  if (!dealt) return;
  pool.end_grants();
  while (std::count(told_to_end.begin() + 1, told_to_end.end(), false) > 0) {
    answer_requests();
    std::this_thread::sleep_for(poll);
  }
}

// Any other rank: asks the root for a segment whenever a thread is idle, and sends every
// finished column to the root. Returns the number of columns sent.
std::size_t run_worker(ColumnPool& pool, bool dealt, const Ranks& ranks, std::chrono::milliseconds poll) {
  bool asked = false, ended = !dealt;
  std::size_t n_sent = 0;
  while (!ended || !pool.all_collected()) {
    if (!ended && !asked && pool.wants_work()) {
      ranks.request_work();
      asked = true;
    }
    long index = -1;
    if (asked && ranks.receive_grant(index)) {
      asked = false;
      if (index < 0) {
        ended = true;
        pool.end_grants();
      } else {
        pool.grant(std::size_t(index));
      }
    }
    for (const ColumnResult& c : pool.collect(poll)) {
      ranks.send_to_root(encode_column(c));
      ++n_sent;
    }
  }
  return n_sent;
}

// The root, once every column is in: the table (with the muscles --only-changed copies), the
// checkpoint removed, and the summary line.
void write_result(const TabulationJob& job, const TabulateOptions& o, const std::optional<eq::ForceTable>& old,
                  const ColumnMap& done, CheckpointWriter& writer, const Ranks& ranks, int threads, std::size_t n_points,
                  Progress& progress, TabulateSummary& summary) {
  std::array<const eq::MuscleTable*, 2> copied{};
  if (old)
    for (int m = 0; m < 2; ++m)
      if (const eq::MuscleTable& om = m == 0 ? old->biceps : old->triceps;
          !job.compute[std::size_t(m)] && same_axis(old->theta_deg, job.theta_deg) && same_axis(om.alpha, job.alpha)) {
        copied[std::size_t(m)] = &om;
        summary.copied_muscles.push_back(kMuscleNames[std::size_t(m)]);
      }
  eq::write_table(o.out_path, assemble_table(job, done, copied));
  writer.remove();
  summary.wrote_table = true;

  std::string note = std::to_string(ranks.size()) + (ranks.size() == 1 ? " rank" : " ranks") + " x " +
                     std::to_string(threads) + (threads == 1 ? " thread" : " threads");
  for (int m = 0; m < 2; ++m)
    if (!job.compute[std::size_t(m)])
      note += std::string("; ") + kMuscleNames[std::size_t(m)] +
              (copied[std::size_t(m)] ? " copied from " + o.from_path : " not computed (stored with converged = 0)");
  if (job.outputs().no_contact) {
    for (const auto& [id, c] : done) summary.non_converged_no_contact += count_non_converged_no_contact(c);
    note += "; without contact: " + std::to_string(summary.non_converged_no_contact) + " non-converged";
  }
  progress.finish(note);
  summary.points = n_points;
  summary.non_converged = progress.non_converged();
  summary.wall_s = progress.wall_s();
}

// Every rank builds the same job from the same options; the root alone owns the checkpoint
// and the table, deals out the segments still to do and collects the others' columns as
// they finish.
TabulateSummary run_on_ranks(TabulateOptions o, const Ranks& ranks) {
  if (o.out_path.empty()) throw InputError("--out is required");
  if (o.threads < 0) throw InputError("--threads must be >= 1");
  // Before any solve: a run of hours must not end on an output it may not replace.
  eq::check_output_path(o.out_path);
  eq::check_output_path(checkpoint_path(o.out_path));
  const bool root = ranks.is_root();
  if (!root) o.quiet = true;
  TabulationJob job = make_job(o);
  const std::optional<eq::ForceTable> old = plan_only_changed(job, o);
  Restored state = root ? restore_or_start(job, o, checkpoint_path(o.out_path)) : Restored{};
  std::string todo_bytes = encode_ids(state.todo);
  ranks.broadcast(todo_bytes);
  const std::vector<ColumnId> todo = decode_ids(todo_bytes);
  // Every rank plans the same segments from the same job and list, most expensive first.
  // One process: its threads take them in that order. Several ranks: the root deals them
  // out one at a time to whichever thread, on any rank, falls idle (a static split by the
  // cost estimate would leave one rank idle for the last sixth of a full tabulation).
  std::vector<SegmentWork> plan = plan_segments(job, todo);
  const std::size_t n_plan = plan.size(), n_columns = state.done.size() + todo.size();
  const bool dealt = ranks.size() > 1 && !plan.empty();

  TabulateSummary summary;
  summary.columns_restored = state.done.size();
  Progress progress(n_columns * job.points_per_column(), state.done.size() * job.points_per_column(),
                    state.non_converged, o.quiet);
  const int default_threads = ranks.size() > 1 ? 1 : int(std::max(1u, std::thread::hardware_concurrency()));
  const int threads = o.threads > 0 ? o.threads : default_threads;
  // The root polls MPI between local results, so it waits less when other ranks report.
  const auto poll = std::chrono::milliseconds(ranks.size() > 1 ? 20 : 200);
  {
    ColumnPool pool(job, std::move(plan), threads, dealt ? ColumnPool::Dealing::granted : ColumnPool::Dealing::all);
    if (!root) {
      summary.columns_solved = run_worker(pool, dealt, ranks, poll);
      return summary;
    }
    const auto store = [&](ColumnResult c) {
      state.writer->append(encode_column(c));
      progress.add(c.points.size(), count_non_converged(c));
      ++summary.columns_solved;
      state.done[ColumnId{c.muscle, c.theta_index}] = std::move(c);
    };
    run_root(pool, n_plan, dealt, ranks, poll, todo.size(), job, store, summary.columns_solved, progress);
  }
  write_result(job, o, old, state.done, *state.writer, ranks, threads, n_columns * job.points_per_column(), progress,
               summary);
  return summary;
}

}  // namespace

TabulateSummary run_tabulation(const TabulateOptions& o) {
  const Ranks& ranks = Ranks::world();
  if (ranks.size() == 1) return run_on_ranks(o, ranks);
  // One rank failing alone would leave the others waiting for it: end them all.
  try {
    return run_on_ranks(o, ranks);
  } catch (const InputError& e) {
    std::fprintf(stderr, "elbow: error (rank %d): %s\n", ranks.rank(), e.what());
    ranks.abort(2);
  } catch (const NotConverged& e) {
    std::fprintf(stderr, "elbow: not converged (rank %d): %s\n", ranks.rank(), e.what());
    ranks.abort(3);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "elbow: internal error (rank %d): %s\n", ranks.rank(), e.what());
    ranks.abort(1);
  }
}

}  // namespace elbow::model
