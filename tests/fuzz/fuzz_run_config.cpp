// The run configuration YAML (io::parse_run_config). A configuration that parses must write back
// to YAML that parses to the same text (the config.yaml of a run repeats it).
#include "fuzz_support.hpp"
#include "qdgrasp/io/run_config.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace qdgrasp;
  fuzz::expect_clear_errors([&] {
    const io::RunConfig rc = io::parse_run_config(std::string(fuzz::as_text(data, size)), "fuzz.yaml");
    const std::string yaml = io::run_config_yaml(rc);
    const std::string again = io::run_config_yaml(io::parse_run_config(yaml, "fuzz.yaml, written back"));
    if (again != yaml) {
      std::fprintf(stderr, "run config round trip differs:\n%s\n---\n%s\n", yaml.c_str(), again.c_str());
      std::abort();
    }
  });
  return 0;
}
