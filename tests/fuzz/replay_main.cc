// Replays every file of the given corpus folders (or single files) through one fuzz target's
// LLVMFuzzerTestOneInput, without libFuzzer: `make test` runs each committed corpus this way
// with the normal (GCC) build, so an input that once crashed a reader keeps being tried.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <string>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

int replay(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) {
    std::cerr << file.string() << ": cannot open\n";
    return 1;
  }
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                std::istreambuf_iterator<char>());
  LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  int files = 0;
  for (int i = 1; i < argc; ++i) {
    const std::filesystem::path given = argv[i];
    std::vector<std::filesystem::path> inputs;
    if (std::filesystem::is_directory(given)) {
      for (const auto& e : std::filesystem::directory_iterator(given)) {
        if (e.is_regular_file()) inputs.push_back(e.path());
      }
    } else {
      inputs.push_back(given);
    }
    for (const auto& f : inputs) {
      if (replay(f) != 0) return 1;
      ++files;
    }
  }
  if (files == 0) {
    std::cerr << "replay: no corpus file given\n";
    return 1;
  }
  std::cout << "replayed " << files << " corpus files\n";
  return 0;
}
