// Writes the coarse test model (tests/coarse_model_text.hpp: the shipped model on the CI-sized
// mesh) to argv[1], so that the Python tests solve the same fixture as the C++ ones.
#include <fstream>
#include <iostream>
#include <sstream>

#include "tests/coarse_model_text.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: elbow_write_coarse_model OUT.toml\n";
    return 2;
  }
  std::ifstream in(ELBOW_SOURCE_DIR "/data/upper_limb.toml");
  std::stringstream text;
  text << in.rdbuf();
  std::ofstream out(argv[1]);
  out << elbow::testing::coarse_model_text(text.str());
  return in && out ? 0 : 1;
}
