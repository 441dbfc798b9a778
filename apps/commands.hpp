#pragma once
// Each group of subcommands registers itself on the top-level CLI11 app.
// A command's callback throws elbow::InputError / elbow::NotConverged; main maps them to exit codes.
#include <CLI/CLI.hpp>

namespace elbow::app {

void register_material_command(CLI::App& app);     // cmd_material.cpp
void register_block_command(CLI::App& app);        // cmd_block.cpp
void register_equilibrium_commands(CLI::App& app); // cmd_solve.cpp: import-table, solve ...
void register_demo_command(CLI::App& app);         // cmd_demo.cpp
void register_muscle_commands(CLI::App& app);      // cmd_muscle.cpp: muscle-force, lever-arms
void register_calibrate_command(CLI::App& app);    // cmd_calibrate.cpp
void register_tabulate_command(CLI::App& app);     // cmd_tabulate.cpp
void register_compare_command(CLI::App& app);      // cmd_compare.cpp
void register_export_commands(CLI::App& app);      // cmd_export.cpp: export-table, export-fields
void register_serve_command(CLI::App& app);        // cmd_serve.cpp: the lookup service

}  // namespace elbow::app
