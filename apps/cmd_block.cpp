// `elbow block`: placeholder until the material law lands (same session).
#include "apps/commands.hpp"
namespace elbow::app {
void register_block_command(CLI::App&) {}
}  // namespace elbow::app
