#pragma once
// Checks of a parsed configuration that need the model's geometry rather than one key: each
// muscle's line of action must be a usable path at every θ the product accepts
// (model/line_of_action.hpp, check_path), not only where a table happens to be evaluated.
// parse_model_config and load_model_config are the entry points: read, then validate.
#include <string>

#include "model/model_config.hpp"

namespace elbow::model {

// Throws elbow::InputError naming the file (source), the table and the key.
void validate_model(const ModelConfig& config, const std::string& source);

// parse_model_text, then validate_model.
LoadedModel parse_model_config(const std::string& text, const std::string& source);
// read_model_file, then parse_model_config.
LoadedModel load_model_config(const std::string& path);

}  // namespace elbow::model
