// `elbow tabulate`: the model's force table over the (θ, α) grid (docs/model.md §5, §9).
#include <sstream>

#include "apps/commands.hpp"
#include "common/data_files.hpp"
#include "model/model_config.hpp"
#include "tabulate/tabulate_run.hpp"

namespace elbow::app {

void register_tabulate_command(CLI::App& app) {
  auto opt = std::make_shared<model::TabulateOptions>();
  auto muscles = std::make_shared<std::string>();
  opt->model_path = shipped_file_or_empty(kDefaultModelFile);  // empty: resolved (or refused) when run
  CLI::App* cmd = app.add_subcommand(
      "tabulate", "Solve the FE model over the (theta, alpha) grid and write a force table (resumable; runs under mpirun)");
  cmd->add_option("--model", opt->model_path, "model configuration (TOML)")->capture_default_str();
  cmd->add_option("--out", opt->out_path, "table to write (HDF5); its checkpoint is OUT.ckpt")->required();
  cmd->add_option("--muscles", *muscles, "comma list of muscles to compute (default biceps,triceps)");
  cmd->add_option("--theta", opt->theta, "elbow angles (deg): start:stop:step or a comma list")->capture_default_str();
  cmd->add_option("--alpha", opt->alpha, "activations: start:stop:step or a comma list")->capture_default_str();
  cmd->add_flag("--fields", opt->fields, "also store the fibre stretch at every Gauss point");
  cmd->add_flag("--no-contact", opt->no_contact,
                "also solve every point without contact: force_no_contact_N, converged_no_contact (paper Fig. 10)");
  cmd->add_flag("--no-contact-fields", opt->no_contact_fields,
                "also store the fibre stretch of the solves without contact (implies --no-contact)");
  cmd->add_option("--threads", opt->threads, "worker threads per process (default: one per core, 1 under MPI)")
      ->check(CLI::Range(1, 1024));
  cmd->add_flag("--resume", opt->resume, "continue from the checkpoint of an interrupted run");
  cmd->add_flag("--only-changed", opt->only_changed, "recompute only muscles whose parameters differ from --from");
  cmd->add_option("--from", opt->from_path, "old table for --only-changed");
  cmd->add_flag("--quiet", opt->quiet, "no progress or summary on stderr");
  cmd->callback([opt, muscles] {
    opt->muscles.clear();
    std::stringstream ss(*muscles);
    for (std::string m; std::getline(ss, m, ',');)
      if (!m.empty()) opt->muscles.push_back(m);
    model::run_tabulation(*opt);
  });
}

}  // namespace elbow::app
