// `elbow material`: placeholder until the material law lands (same session).
#include "apps/commands.hpp"
namespace elbow::app {
void register_material_command(CLI::App&) {}
}  // namespace elbow::app
