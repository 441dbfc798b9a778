#include "tabulate/model_changes.hpp"

#include <map>
#include <set>
#include <sstream>

#include "tabulate/column_solver.hpp"

namespace elbow::model {
namespace {

// Keys of [model] that do not enter any FE solve.
const std::set<std::string> kLeverArmOnlyKeys{"forearm_length_mm", "lever_arm_source"};

// Canonical text ("[section]" lines, then "key = value" lines) split by section.
std::map<std::string, std::string> sections(const std::string& canonical) {
  std::map<std::string, std::string> out;
  std::istringstream in(canonical);
  std::string current;
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.front() == '[') {
      current = line.substr(1, line.find(']') - 1);
      out[current];
      continue;
    }
    if (current == "model" && kLeverArmOnlyKeys.count(line.substr(0, line.find(" =")))) continue;
    out[current] += line + "\n";
  }
  return out;
}

// The muscle a section belongs to ("biceps.material" → 0), or −1 for a shared section.
int owner(const std::string& section) {
  const std::string head = section.substr(0, section.find('.'));
  for (std::size_t m = 0; m < kMuscleNames.size(); ++m)
    if (head == kMuscleNames[m]) return int(m);
  return -1;
}

}  // namespace

ModelChanges compare_models(const LoadedModel& old_model, const LoadedModel& new_model) {
  const auto a = sections(old_model.canonical), b = sections(new_model.canonical);
  std::set<std::string> names;
  for (const auto& [k, v] : a) names.insert(k);
  for (const auto& [k, v] : b) names.insert(k);
  ModelChanges c;
  for (const std::string& name : names) {
    const auto ia = a.find(name), ib = b.find(name);
    const bool same = ia != a.end() && ib != b.end() && ia->second == ib->second;
    if (same) continue;
    // The line of action only gives lever arms, which every tabulation recomputes from the new model.
    if (name.size() > 15 && name.compare(name.size() - 15, 15, ".line_of_action") == 0) continue;
    const int m = owner(name);
    if (m >= 0) {
      c.muscle[std::size_t(m)] = true;
    } else {
      c.shared = true;
      c.shared_sections += (c.shared_sections.empty() ? "" : ", ") + name;
    }
  }
  return c;
}

}  // namespace elbow::model
