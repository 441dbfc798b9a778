// A plain random-mutation fuzzer for the readers of user-supplied files: the TOML model
// parser, the paper-CSV importer, the batch CSV reader, the service's reader of solve bodies,
// the table reader and the checkpoint reader. Built with ASan + UBSan (tests/fuzz/CMakeLists.txt); ctest runs each target for a
// few seconds. A reader may accept an input or refuse it with elbow::InputError; anything
// else (another exception, a sanitizer report, a crash) fails the run, and the input that did
// it is saved as fuzz-failure-<target>.bin in the working directory.
//
// Usage: fuzz_inputs TARGET SECONDS [RNG_SEED]
//   TARGET: model | paper-csv | batch-csv | solve-body | table | checkpoint
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/csv_table.hpp"
#include "equilibrium/paper_import.hpp"
#include "equilibrium/table_file.hpp"
#include "common/errors.hpp"
#include "service/body_reader.hpp"
#include "service/query_fields.hpp"
#include "tabulate/checkpoint.hpp"
#include "model/model_config.hpp"
#include "model/validate_model.hpp"

namespace {

namespace fs = std::filesystem;
using Bytes = std::string;

Bytes slurp(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void spit(const fs::path& path, const Bytes& bytes) { std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes; }

// ---------------------------------------------------------------- mutations

class Mutator {
 public:
  explicit Mutator(unsigned seed) : rng_(seed) {}

  std::size_t below(std::size_t n) { return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng_); }

  Bytes mutate(Bytes b, const std::vector<Bytes>& seeds) {
    const std::size_t n = 1 + below(4);
    for (std::size_t k = 0; k < n; ++k) step(b, seeds);
    if (b.size() > (std::size_t(2) << 20)) b.resize(std::size_t(2) << 20);
    return b;
  }

 private:
  void step(Bytes& b, const std::vector<Bytes>& seeds) {
    static const char kInteresting[] = {'\0', '\xff', '\x7f', '\x80', '0', '9', '-', '.', ',', '\n', '[', ']', '=', '"'};
    static const char* kNumbers[] = {"1e308", "-1", "nan", "inf", "0", "-0", "99999999999999999999", "1e-320", "2147483648"};
    const std::size_t at = below(b.size() + 1);
    switch (below(7)) {
      case 0:  // flip one bit
        if (!b.empty()) b[below(b.size())] ^= char(1 << below(8));
        break;
      case 1:  // an interesting byte
        if (!b.empty()) b[below(b.size())] = kInteresting[below(sizeof kInteresting)];
        break;
      case 2:  // delete a range
        b.erase(std::min(at, b.size()), below(17));
        break;
      case 3: {  // duplicate a range elsewhere
        const std::size_t from = below(b.size() + 1);
        const Bytes piece = b.substr(from, below(65));
        b.insert(below(b.size() + 1), piece);
        break;
      }
      case 4: {  // random bytes
        Bytes r(1 + below(8), '\0');
        for (char& c : r) c = char(below(256));
        b.insert(at, r);
        break;
      }
      case 5: {  // replace the number at a random digit by an extreme one
        const std::size_t d = b.find_first_of("0123456789", below(b.size() + 1));
        if (d == Bytes::npos) break;
        std::size_t e = d;
        while (e < b.size() && (std::isdigit(static_cast<unsigned char>(b[e])) || b[e] == '.' || b[e] == 'e')) ++e;
        b.replace(d, e - d, kNumbers[below(std::size(kNumbers))]);
        break;
      }
      default: {  // splice with another seed
        const Bytes& other = seeds[below(seeds.size())];
        b = b.substr(0, at) + other.substr(std::min(below(other.size() + 1), other.size()));
        break;
      }
    }
  }

  std::mt19937 rng_;
};

// ---------------------------------------------------------------- targets

struct Target {
  std::vector<Bytes> seeds;
  std::function<void(const Bytes&, const fs::path&)> run;  // the input, and a scratch file to put it in
};

fs::path source_dir() { return ELBOW_SOURCE_DIR; }

std::vector<Bytes> files_in(const fs::path& dir) {
  std::vector<Bytes> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(slurp(e.path()));
  return out;
}

Target model_target() {
  Target t;
  t.seeds = files_in(source_dir() / "tests/fuzz/corpus/model");
  t.seeds.push_back(slurp(source_dir() / "data/upper_limb.toml"));
  t.run = [](const Bytes& b, const fs::path&) { elbow::model::parse_model_config(b, "fuzz.toml"); };
  return t;
}

Target paper_csv_target() {
  Target t;
  t.seeds = files_in(source_dir() / "tests/fuzz/corpus/paper_csv");
  t.seeds.push_back(slurp(source_dir() / "tests/data/paper_force_tables.csv"));
  t.run = [](const Bytes& b, const fs::path& file) {
    spit(file, b);
    const elbow::eq::ForceTable table = elbow::eq::import_paper_csv(file.string());
    elbow::eq::validate_table(table, file.string());
  };
  return t;
}

Target batch_csv_target() {
  Target t;
  t.seeds = files_in(source_dir() / "tests/fuzz/corpus/batch_csv");
  t.run = [](const Bytes& b, const fs::path& file) {
    spit(file, b);
    const elbow::CsvTable csv = elbow::CsvTable::read(file.string());
    for (const char* name : {"t", "theta_deg", "alpha_b", "alpha_t", "force_N"}) {
      try {
        const std::size_t c = csv.column(name);
        for (std::size_t r = 0; r < csv.size(); ++r) {
          try {
            csv.number(r, c);
          } catch (const elbow::InputError&) {
          }
        }
      } catch (const elbow::InputError&) {
      }
    }
  };
  return t;
}

// The service's streaming reader of solve bodies (service/body_reader.hpp). It may decline a
// body; whatever it takes, the DOM path (parse_solve_body) must take too, with as many queries.
Target solve_body_target() {
  Target t;
  t.seeds = {R"([{"alpha_b":0.8858,"alpha_t":0.29,"force_N":44},{"alpha_b":0.5,"alpha_t":0.3,"force_N":-1.5e1}])",
             R"({"alpha_b":0.5,"alpha_t":0.3,"force_N":10,"method":"secant","theta0":61,"max_iterations":20,"tol":1e-6})",
             R"( [ {"theta_deg":70,"alpha_b":0.5,"alpha_t":0.3,"allow_untrusted":true,"table":"paper"} ] )",
             R"({"muscle":"biceps","theta_deg":70.5,"alpha_t":0.3,"force_N":3,"alpha1":0.4,"moment":"continuum"})"};
  t.run = [](const Bytes& b, const fs::path&) {
    using elbow::eq::Scenario;
    for (const Scenario s : {Scenario::forward, Scenario::inverse, Scenario::state}) {
      bool fast_array = false, dom_array = false;
      const auto fast = elbow::service::read_flat_body(s, b, &fast_array);
      if (!fast) continue;
      const auto dom = elbow::service::parse_solve_body(s, b, &dom_array);  // a refusal here is a disagreement
      if (dom.size() != fast->size() || dom_array != fast_array)
        throw std::runtime_error("the streaming reader and the DOM path disagree");
    }
    bool was_array = false;
    elbow::service::parse_solve_body(Scenario::forward, b, &was_array);  // refusals are InputError
  };
  return t;
}

// Seeds written through the one writer: the paper's table in the v2 and the v1 layout.
Target table_target(const fs::path& dir) {
  Target t;
  const elbow::eq::ForceTable paper = elbow::eq::import_paper_csv((source_dir() / "tests/data/paper_force_tables.csv").string());
  elbow::eq::write_table((dir / "seed_v2.h5").string(), paper);
  elbow::eq::ForceTable v1 = paper;
  v1.schema_version = 1;
  elbow::eq::TableWriteOptions legacy;
  legacy.legacy_v1 = true;
  elbow::eq::write_table((dir / "seed_v1.h5").string(), v1, legacy);
  t.seeds = {slurp(dir / "seed_v2.h5"), slurp(dir / "seed_v1.h5")};
  t.run = [](const Bytes& b, const fs::path& file) {
    spit(file, b);
    elbow::eq::read_table(file.string());
  };
  return t;
}

const char* kCheckpointHeader = "model_sha256 = 0123\ntheta = 10,20\nalpha = 0,1\n";

Target checkpoint_target(const fs::path& dir) {
  Target t;
  const std::string seed = (dir / "seed.ckpt").string();
  fs::remove(seed);
  {
    auto w = elbow::model::CheckpointWriter::create(seed, kCheckpointHeader);
    for (const char* p : {"column 0", "column 1 with a longer payload", "column 2"}) w.append(p);
  }
  t.seeds = {slurp(seed)};
  t.run = [](const Bytes& b, const fs::path& file) {
    spit(file, b);
    elbow::model::read_checkpoint(file.string(), kCheckpointHeader);
  };
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: fuzz_inputs model|paper-csv|batch-csv|solve-body|table|checkpoint SECONDS [RNG_SEED]\n");
    return 2;
  }
  const std::string name = argv[1];
  const double seconds = std::atof(argv[2]);
  const unsigned rng_seed = argc > 3 ? unsigned(std::strtoul(argv[3], nullptr, 10)) : 20261217u;
  const fs::path dir = fs::temp_directory_path() / ("elbow_fuzz_" + name + "_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  Target target;
  if (name == "model") target = model_target();
  else if (name == "paper-csv") target = paper_csv_target();
  else if (name == "batch-csv") target = batch_csv_target();
  else if (name == "solve-body") target = solve_body_target();
  else if (name == "table") target = table_target(dir);
  else if (name == "checkpoint") target = checkpoint_target(dir);
  else {
    std::fprintf(stderr, "fuzz_inputs: unknown target %s\n", name.c_str());
    return 2;
  }
  Mutator mutator(rng_seed);
  const fs::path file = dir / "input";
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  long runs = 0, refused = 0;
  int failed = 0;
  while (std::chrono::steady_clock::now() < end && !failed) {
    const Bytes input = mutator.mutate(target.seeds[mutator.below(target.seeds.size())], target.seeds);
    // Saved before the run, so that a crash leaves the input that caused it.
    const fs::path failure = fs::path("fuzz-failure-" + name + ".bin");
    spit(failure, input);
    try {
      target.run(input, file);
    } catch (const elbow::InputError&) {
      ++refused;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "fuzz_inputs %s: run %ld threw %s; input kept in %s\n", name.c_str(), runs, e.what(),
                   fs::absolute(failure).c_str());
      failed = 1;
      break;
    }
    fs::remove(failure);
    ++runs;
  }
  fs::remove_all(dir);
  std::printf("fuzz_inputs %s: %ld runs, %ld refused, %s (rng seed %u)\n", name.c_str(), runs, refused,
              failed ? "FAILED" : "no failure", rng_seed);
  return failed;
}
