#include "controller/cli/cli.hpp"

int main(int argc, char** argv) {
  return gaitcoach::cli::run(argc, argv);
}
