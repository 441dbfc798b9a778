// `elbow solve`: placeholder until the material law lands (same session).
#include "apps/commands.hpp"
namespace elbow::app {
void register_equilibrium_commands(CLI::App&) {}
}  // namespace elbow::app
